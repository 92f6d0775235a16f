# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The methods an evaluation compares (model, ablation, baselines), built by name."""

from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np

from symlabel_ros import dataset
from symlabel_ros.evaluation.baselines import ConstantVelocity, ZeroVelocity

MODEL_METHOD = 'symlabel'
ABLATION_METHOD = 'symlabel_no_labels'
BASELINE_METHODS = ('zero_velocity', 'constant_velocity')
ALL_METHODS = (MODEL_METHOD, ABLATION_METHOD) + BASELINE_METHODS
# The model with f_G fed the true future labels (``TrueFutureLabels``): not a forecaster
# (it reads the future), so only named, never among the defaults.
ORACLE_METHOD = 'symlabel_true_labels'
KNOWN_METHODS = ALL_METHODS + (ORACLE_METHOD,)
MODELS_DIR = Path(__file__).resolve().parents[1] / 'models'
ABLATION_FILE = MODELS_DIR / 'no_labels.pt'


class MethodUnavailable(RuntimeError):
    """A method that cannot be evaluated (no predictor module, no model file)."""


def load_model(path, device: str = 'cpu'):
    """``Predictor.load(path, device)``; a missing module or file is MethodUnavailable."""
    try:
        from symlabel_ros.predictor import Predictor
    except ImportError as error:
        raise MethodUnavailable(f'symlabel_ros.predictor cannot be imported: {error}') \
            from error
    try:
        return Predictor.load(None if path is None else str(path), device=device)
    except (OSError, ValueError, RuntimeError) as error:
        # ModelFileError is expected to derive from one of these.
        where = 'the bundled weights' if path is None else str(path)
        raise MethodUnavailable(f'cannot load {where}: {error}') from error


class TrueFutureLabels:
    """
    The labels oracle: the model with f_G fed the true future labels of its own scheme.

    How far better label forecasts alone could take the poses (f_L still labels the
    history). The evaluation hands it each window's future labels (``future_labels``).
    """

    needs_future_labels = True

    def __init__(self, predictor):
        self.predictor = predictor
        self.history_frames = predictor.history_frames
        self.label_scheme = predictor.label_scheme
        self.label_names = predictor.label_names

    def forecast(self, history, horizon_frames: int, warmup=None, future_labels=None):
        if future_labels is None:
            raise ValueError(f'{ORACLE_METHOD} needs the true future labels of each window')
        return self.predictor.forecast(history, horizon_frames, warmup, future_labels)


def build_methods(names: Sequence[str], model=None, ablation=None, device: str = 'cpu',
                  velocity_frames: int = 5, warn=None) -> Tuple[Dict[str, object],
                                                                Dict[str, str]]:
    """
    Return the requested methods and, for those that cannot run, the reason.

    ``model`` None means the bundled weights; ``ablation`` None means the bundled
    ``models/no_labels.pt`` if it exists. A model or ablation named explicitly that
    fails to load raises MethodUnavailable; implicit ones are skipped with a reason.
    """
    methods: Dict[str, object] = {}
    skipped: Dict[str, str] = {}
    for name in names:
        if name == 'zero_velocity':
            methods[name] = ZeroVelocity()
        elif name == 'constant_velocity':
            methods[name] = ConstantVelocity(velocity_frames)
        elif name == ORACLE_METHOD:
            methods[name] = TrueFutureLabels(load_model(model, device))
        elif name in (MODEL_METHOD, ABLATION_METHOD):
            path = model if name == MODEL_METHOD else ablation
            if name == ABLATION_METHOD and path is None:
                path = ABLATION_FILE if ABLATION_FILE.exists() else None
                if path is None:
                    skipped[name] = f'no ablation file ({ABLATION_FILE.name} not bundled)'
            if name not in skipped:
                try:
                    methods[name] = load_model(path, device)
                except MethodUnavailable as error:
                    explicit = (model if name == MODEL_METHOD else ablation) is not None
                    if explicit:
                        raise
                    skipped[name] = str(error)
        else:
            raise ValueError(f'unknown method {name!r}; known: {", ".join(KNOWN_METHODS)}')
        if name in skipped and warn is not None:
            warn(f'{name}: skipped ({skipped[name]})')
    return methods, skipped


def forecast_batched(method, observed: np.ndarray, horizon_frames: int, batch: int = 64,
                     warmup=None, future_labels=None) -> Dict[str, np.ndarray]:
    """
    Forecast windows [N, t, 17, 3] in batches; poses and, where given, labels.

    ``future_labels`` [N, horizon_frames]: the true ones, for the labels oracle.
    """
    needed = int(getattr(method, 'history_frames', 1))
    if needed > observed.shape[1]:
        raise ValueError(f'the method needs {needed} observed frames; the protocol '
                         f'observes {observed.shape[1]}')
    parts: Dict[str, List[np.ndarray]] = {}
    for start in range(0, len(observed), batch):
        kwargs = {} if warmup is None else {'warmup': warmup}
        if future_labels is not None:
            kwargs['future_labels'] = future_labels[start:start + batch]
        result = method.forecast(observed[start:start + batch], horizon_frames, **kwargs)
        for key in ('poses', 'labels', 'observed_labels'):
            value = getattr(result, key, None)
            if value is not None:
                parts.setdefault(key, []).append(_numpy(value))
    out = {key: np.concatenate(value) for key, value in parts.items()}
    if out['poses'].shape != (len(observed), horizon_frames) + observed.shape[2:]:
        raise ValueError(f'forecast poses have shape {out["poses"].shape}')
    return out


def _numpy(value) -> np.ndarray:
    if hasattr(value, 'detach'):
        value = value.detach().cpu().numpy()
    return np.asarray(value)


def ground_truth_labels(method, sequences: Sequence[dataset.Sequence50]):
    """
    Return per-sequence true label ids from the method's own label scheme, or None.

    The Predictor carries the scheme that labelled its training data as
    ``label_scheme`` (``labels.LabelScheme``: ``label_sequence(seq)``, or ``label(joints)``
    for schemes that label joints alone). A sequence the scheme cannot label (an action
    outside its vocabulary, no frame-wise labels) gets -1 (unknown) everywhere; a
    method without a scheme, or one that labels nothing here, gives None.
    """
    scheme = getattr(method, 'label_scheme', None)
    if scheme is None or not getattr(method, 'label_names', ()):
        return None
    out = []
    for seq in sequences:
        try:
            if hasattr(scheme, 'label_sequence'):
                ids = scheme.label_sequence(seq)
            else:
                ids = scheme.label(seq.joints)
            ids = np.asarray(_numpy(ids)).reshape(-1).astype(int)
        except (ValueError, KeyError, IndexError):
            ids = None
        if ids is None or len(ids) != len(seq.joints):
            ids = np.full(len(seq.joints), -1)
        out.append(ids)
    if all((ids < 0).all() for ids in out):
        return None
    return out
