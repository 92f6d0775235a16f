# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The streaming seam: a person's 50 Hz history in, future joints and labels out.

The node, the rosbag analysis, the benchmarks and the evaluation all forecast through
``Predictor``. It moves each person into the person frame (``body.PersonFrame``: the
person's floor and heading, the reference body), runs the network end to end, and moves
the forecast back into the caller's frame, on the person's own bones. The network and
its model file live in ``symlabel_ros.model``.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Optional
import weakref

import numpy as np
from threadpoolctl import threadpool_limits
import torch

from symlabel_ros.body import denoised, forecast_to_world, PersonFrame, stillness_gate, \
    velocity_trust
from symlabel_ros.engines.numpy_net import NumpyNet, softmax
from symlabel_ros.engines.process import InferenceProcess
from symlabel_ros.model.model_file import BUNDLED_MODEL, from_storable, load_network, \
    ModelFileError, stored_label_scheme
from symlabel_ros.model.network import SymLabelNet
from symlabel_ros.resample import DT
from symlabel_ros.skeleton import NUM_JOINTS


# People the stillness gate holds (body.stillness_gate at or below this share of the
# network's motion kept) keep their current label over the forecast: the poses say they
# stay where they are, so the labels must not announce that they set off.
HOLD_LABELS_AT_GATE = 0.0

# CPU inference: a numpy copy of the weights (in this process, or in a child process of
# its own beside a busy Python thread such as a ROS executor), or the torch modules.
ENGINES = ('numpy', 'process', 'torch')


@dataclass
class Forecast:
    """Future poses [P, H, 17, 3] in the caller's frame, labels [P, H] and more."""

    poses: np.ndarray
    labels: np.ndarray
    label_probs: np.ndarray
    observed_labels: np.ndarray
    observed_label_probs: np.ndarray
    times: np.ndarray

    def rows(self, index) -> 'Forecast':
        """Return the forecast of some persons only (a slice or index array of rows)."""
        return Forecast(self.poses[index], self.labels[index], self.label_probs[index],
                        self.observed_labels[index], self.observed_label_probs[index],
                        self.times)


def held_labels(future_probs: np.ndarray, observed_probs: np.ndarray,
                gate: np.ndarray) -> np.ndarray:
    """Give the persons the stillness gate holds f_L's current distribution over the forecast."""
    held = gate <= HOLD_LABELS_AT_GATE
    if not held.any():
        return future_probs
    out = future_probs.copy()
    out[held] = observed_probs[held, -1:]
    return out


class Predictor:
    """Forecasts future joints and labels for a batch of persons."""

    def __init__(self, net: SymLabelNet, meta: dict, device: str = 'cpu',
                 engine: str = 'numpy', threads: int = 1, compiled_loops: bool = True):
        if engine not in ENGINES:
            raise ValueError(f'engine must be one of {ENGINES}, got {engine!r}')
        self.net = net.to(device).eval()
        self.device = device
        # On the CPU the numpy copy forecasts (several times faster than torch's ops).
        self.engine = engine if device == 'cpu' else 'torch'
        # compiled_loops=False keeps the numpy engine's GRU loops in numpy (the reference
        # of the compiled ones); they are compiled wherever gru_loops.c was built.
        self._numpy_net = (NumpyNet(self.net, compiled_loops) if self.engine != 'torch'
                           else None)
        self.compiled_loops = bool(self._numpy_net and self._numpy_net.compiled)
        self._process = None
        if self.engine == 'process':
            self._process = InferenceProcess(self._numpy_net, threads)
            weakref.finalize(self, self._process.close)
        self.meta = meta
        self.history_frames = int(meta['history_frames'])
        self.default_warmup = int(meta['default_warmup'])
        self.label_names = tuple(meta['label_names'])
        self.label_scheme = stored_label_scheme(meta)

    @classmethod
    def load(cls, path: Optional[str] = None, device: str = 'cpu',
             threads: Optional[int] = None, engine: str = 'numpy') -> 'Predictor':
        """
        Load a model file; None or '' loads the bundled weights.

        ``engine`` 'numpy' (the default) forecasts on the CPU with numpy copies of the
        weights, 'process' does the same in a child process (for callers with busy
        Python threads of their own, such as the node), 'torch' with the torch modules
        (always so on a GPU).

        ``threads`` sets the CPU threads of torch and of numpy's BLAS (process-wide);
        one, the default for BLAS, is fastest: the matrices of a forecast are small, and
        more threads only contend with each other and with a ROS executor.
        """
        if threads is not None:
            torch.set_num_threads(int(threads))
        threadpool_limits(int(threads or 1), user_api='blas')
        net, data = load_network(Path(path) if path else BUNDLED_MODEL)
        if device != 'cpu' and not torch.cuda.is_available():
            raise ModelFileError(f'device {device!r} requested but CUDA is not available')
        return cls(net, data, device, engine, threads or 1)

    def close(self):
        """Stop the child process of the 'process' engine (also done at garbage collection)."""
        if self._process is not None:
            self._process.close()

    def kill(self) -> bool:
        """Kill a hung 'process' engine's child from any thread; False for other engines."""
        return self._process is not None and self._process.kill()

    @property
    def restarts(self) -> int:
        """How often the 'process' engine had to start a new child."""
        return self._process.restarts if self._process is not None else 0

    @property
    def training_info(self) -> dict:
        return from_storable(self.meta.get('training', {}))

    def check_history(self, history: np.ndarray) -> np.ndarray:
        """Check a [P, F, 17, 3] history and return its latest history_frames."""
        history = np.asarray(history, dtype=float)
        if history.ndim != 4 or history.shape[2:] != (NUM_JOINTS, 3):
            raise ValueError(f'history must be [persons, frames, {NUM_JOINTS}, 3], '
                             f'got shape {history.shape}')
        if history.shape[1] < self.history_frames:
            raise ValueError(f'history too short: the model needs {self.history_frames} '
                             f'frames ({self.history_frames * DT:.2f} s at 50 Hz), '
                             f'got {history.shape[1]}')
        history = history[:, -self.history_frames:]
        if not np.isfinite(history).all():
            raise ValueError('history contains NaN or infinite joints')
        return history

    def forecast(self, history: np.ndarray, horizon_frames: int,
                 warmup: Optional[int] = None,
                 future_labels: Optional[np.ndarray] = None) -> Forecast:
        """
        Forecast horizon_frames 50 Hz frames after the last observed one.

        ``future_labels`` [P, horizon_frames] (label ids) replace f_F's forecast as f_G's
        future labels: the labels oracle of the evaluation (the torch engine runs it).
        """
        history = self.check_history(history)
        warmup = self.default_warmup if warmup is None else int(warmup)
        if not 0 <= warmup < self.history_frames:
            raise ValueError(f'warmup must be in 0..{self.history_frames - 1}, got {warmup}')
        if horizon_frames < 1:
            raise ValueError(f'horizon_frames must be at least 1, got {horizon_frames}')
        persons = len(history)
        # The network sees the history smoothed where the tracker is noisy; its forecast
        # goes back onto the history as observed.
        trust = velocity_trust(history)
        frame, local = PersonFrame.observe(denoised(history, trust))
        poses = local.reshape(persons, self.history_frames, -1).astype(np.float32)
        if future_labels is not None:
            future_labels = self._check_labels(future_labels, persons, horizon_frames)
        future, observed_logits, future_logits = self._run(poses, horizon_frames, warmup,
                                                           future_labels)
        future = future.astype(float).reshape(persons, horizon_frames, NUM_JOINTS, 3)
        observed_probs, future_probs = softmax(observed_logits), softmax(future_logits)
        gate = stillness_gate(history)
        future_probs = held_labels(future_probs, observed_probs, gate)
        return Forecast(poses=forecast_to_world(frame, history, local, future, trust, gate),
                        labels=future_probs.argmax(-1),
                        label_probs=future_probs,
                        observed_labels=observed_probs.argmax(-1),
                        observed_label_probs=observed_probs,
                        times=np.arange(1, horizon_frames + 1) * DT)

    def _check_labels(self, labels, persons: int, horizon_frames: int) -> np.ndarray:
        labels = np.asarray(labels)
        if labels.shape != (persons, horizon_frames) or labels.dtype.kind not in 'iu':
            raise ValueError(f'future_labels must be label ids [{persons}, {horizon_frames}],'
                             f' got {labels.dtype} {labels.shape}')
        if labels.size and not 0 <= labels.min() <= labels.max() < len(self.label_names):
            raise ValueError(f'future_labels must be in 0..{len(self.label_names) - 1}')
        return labels

    def _run(self, poses: np.ndarray, future: int, warmup: int,
             future_labels: Optional[np.ndarray] = None):
        """Run the network: numpy poses, observed and future label logits."""
        if future_labels is None and self.engine == 'process':
            return self._process.forecast(poses, future, warmup)
        if future_labels is None and self.engine == 'numpy':
            return self._numpy_net.forecast(poses, future, warmup)
        # The torch modules (the GPU, the torch engine, the labels oracle).
        labels = (None if future_labels is None
                  else torch.from_numpy(future_labels.astype(np.int64)).to(self.device))
        outputs = self.net.forecast(torch.from_numpy(poses).to(self.device), future, warmup,
                                    labels)
        return tuple(x.cpu().numpy() for x in outputs)
