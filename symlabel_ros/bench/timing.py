# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Timings of the ROS-free parts: ``Predictor.forecast`` on every path, the guard's assessment.

The predictor section times 1, 4 and 8 persons at horizons 1 s and 4 s after warm-up,
for the bundled model and networks of other sizes (random weights), on the shipped numpy
engine with its compiled GRU loops ('after'), the same engine with the loops in numpy
('numpy'), the torch engine ('torch') and ``reference.reference_forecast``, the eager
path the optimisation started from ('before'): interleaved call by call, so that all
see the same machine. Also model load time, parameters, memory.
"""

from pathlib import Path
import resource
import tempfile
import time
from typing import Dict, List, Optional, Sequence

import numpy as np
from threadpoolctl import threadpool_limits
import torch

from symlabel_ros.bench.proc import rss_mb
from symlabel_ros.model.model_file import BUNDLED_MODEL, save_model
from symlabel_ros.model.reference import numpy_loops_predictor, PAPER_SIZES, \
    random_predictor, reference_predictor, SMALL_SIZES, torch_predictor
from symlabel_ros.predictor import Predictor
from symlabel_ros.progress import Progress
from symlabel_ros.resample import RATE_HZ

TARGETS_MS = {1: 5.0, 4: 10.0}  # predictor p99 targets at horizon 1 s (the issue)
PATHS = ('before', 'torch', 'numpy', 'after')


def percentiles(values_ms: Sequence[float]) -> Dict[str, float]:
    """Median, p99, mean, max (ms) and count of a list of milliseconds."""
    values = np.asarray(values_ms, dtype=float)
    return {'median_ms': round(float(np.median(values)), 3),
            'p99_ms': round(float(np.percentile(values, 99)), 3),
            'mean_ms': round(float(values.mean()), 3),
            'max_ms': round(float(values.max()), 3),
            'n': int(len(values))}


def find_row(rows, **keys):
    """Return the first row whose items include ``keys``; None if there is none."""
    for row in rows:
        if all(row.get(k) == v for k, v in keys.items()):
            return row
    return None


def _random_predictor(template: Optional[Predictor], sizes: Dict, seed: int = 0):
    """Make a Predictor of random weights and load it from a file (load time too)."""
    random = random_predictor(sizes, seed=seed, template=template)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / 'random.pt'
        save_model(path, random.net, random.label_scheme, random.history_frames,
                   random.default_warmup, {'note': 'random weights'})
        return _timed_load(path)


def _timed_load(path):
    start = time.perf_counter()
    predictor = Predictor.load(str(path))
    return predictor, (time.perf_counter() - start) * 1000.0


def benchmark_models(names: Sequence[str], model_path=None) -> Dict[str, Dict]:
    """Load the models to benchmark: the bundled (or given) one and the paper-sized one."""
    models = {}
    path = Path(model_path) if model_path else BUNDLED_MODEL
    trained = None
    if path.is_file():
        trained, load_ms = _timed_load(path)
        _, load_again_ms = _timed_load(path)
        models_default = {'predictor': trained, 'weights': str(path),
                          'load_ms': round(load_ms, 1), 'load_again_ms': round(load_again_ms, 1)}
    else:
        predictor, load_ms = _random_predictor(None, {})
        models_default = {'predictor': predictor, 'load_ms': round(load_ms, 1),
                          'weights': f'random ({path} not found)'}
    for name in names:
        if name == 'default':
            models['default'] = models_default
        elif name in ('paper', 'small'):
            sizes = PAPER_SIZES if name == 'paper' else SMALL_SIZES
            predictor, load_ms = _random_predictor(trained, sizes)
            models[name] = {'predictor': predictor, 'weights': f'random ({name} sizes)',
                            'load_ms': round(load_ms, 1)}
        else:
            raise ValueError(f'unknown model {name!r}: default, paper or small')
    for entry in models.values():
        net = entry['predictor'].net
        entry['config'] = net.cfg.to_dict()
        entry['compiled_loops'] = entry['predictor'].compiled_loops
        entry['parameters'] = int(sum(p.numel() for p in net.parameters()))
        entry['parameter_mb'] = round(sum(p.numel() * p.element_size()
                                          for p in net.parameters()) / 2 ** 20, 2)
    return models


def time_forecasts(methods: Dict[str, object], history: np.ndarray, horizon_frames: int,
                   repeats: Dict[str, int], warmup_runs: int = 5,
                   max_seconds: float = 20.0) -> Dict[str, List[float]]:
    """
    Wall milliseconds of forecast calls of each method, interleaved call by call.

    Interleaving puts the methods under the same conditions on a shared machine. Each
    method runs ``warmup_runs`` untimed calls first and ``repeats[name]`` timed ones,
    fewer (at least 10) once ``max_seconds`` have passed.
    """
    for method in methods.values():
        for _ in range(warmup_runs):
            method.forecast(history, horizon_frames)
    times = {name: [] for name in methods}
    deadline = time.perf_counter() + max_seconds
    for i in range(max(repeats.values())):
        for name, method in methods.items():
            if i >= repeats[name] or (time.perf_counter() > deadline and i >= 10):
                continue
            start = time.perf_counter()
            method.forecast(history, horizon_frames)
            times[name].append((time.perf_counter() - start) * 1000.0)
        if time.perf_counter() > deadline and i >= 10:
            break
    return times


def predictor_section(models: Dict[str, Dict], motion: np.ndarray, persons: Sequence[int],
                      horizons_s: Sequence[float], threads: Sequence[int], repeats: int,
                      reference_repeats: int, max_seconds: float, log) -> Dict:
    """
    Time every (model, path, threads, persons, horizon); the 'before' path too.

    Every thread count is timed for the default model, the first one for the others.
    """
    rows = []
    initial_threads = torch.get_num_threads()
    cases = len(persons) * len(horizons_s) * sum(
        len(threads) if name == 'default' else 1 for name in models)
    progress, done = Progress(cases, 'predictor section', 'cases'), 0
    for model_name, entry in models.items():
        predictor = entry['predictor']
        t = predictor.history_frames
        paths = {'after': predictor, 'numpy': numpy_loops_predictor(predictor),
                 'torch': torch_predictor(predictor), 'before': reference_predictor(predictor)}
        for n_threads in (threads if model_name == 'default' else threads[:1]):
            set_threads(n_threads)
            for count in persons:
                history = motion[:count, :t]
                for horizon in horizons_s:
                    frames = int(round(horizon * RATE_HZ))
                    times = time_forecasts(paths, history, frames,
                                           {'after': repeats, 'numpy': repeats,
                                            'torch': reference_repeats,
                                            'before': reference_repeats},
                                           max_seconds=max_seconds)
                    for path_name, values in times.items():
                        row = {'model': model_name, 'path': path_name, 'threads': n_threads,
                               'persons': count, 'horizon_s': horizon, **percentiles(values)}
                        rows.append(row)
                        log(f'predictor {model_name} {path_name} threads={n_threads} '
                            f'persons={count} horizon={horizon:g}s: median '
                            f'{row["median_ms"]:.2f} ms, p99 {row["p99_ms"]:.2f} ms')
                    done += 1
                    log(progress.line(done))
    set_threads(initial_threads)
    # Same function: the largest pose difference between the paths on these histories.
    differences = {}
    for model_name, entry in models.items():
        predictor = entry['predictor']
        history = motion[:max(persons), :predictor.history_frames]
        frames = int(round(max(horizons_s) * RATE_HZ))
        after = predictor.forecast(history, frames)
        before = reference_predictor(predictor).forecast(history, frames)
        differences[model_name] = {
            'max_abs_pose_difference_m': float(np.abs(after.poses - before.poses).max()),
            'labels_equal': bool(np.array_equal(after.labels, before.labels))}
    memory = rss_mb()
    memory['max_rss_mb'] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    return {'rows': rows, 'same_function': differences, 'memory': memory,
            'models': {name: {k: v for k, v in entry.items() if k != 'predictor'}
                       for name, entry in models.items()}}


def set_threads(count: int):
    """CPU threads of torch and of numpy's BLAS."""
    torch.set_num_threads(count)
    threadpool_limits(count, user_api='blas')


def guard_section(motion: np.ndarray, persons: Sequence[int], repeats: int) -> Dict:
    """
    Milliseconds the guard's assessment adds per forecast cloud (``collision.assess``).

    Real walking as the forecaster publishes it (the current pose and 1 s of frames per
    person), against 10 robot parts (5 spheres and 5 capsules) 1-2 m from the people.
    """
    from symlabel_ros.collision import assess, GuardLimits, RobotGeometry
    rng = np.random.default_rng(0)
    spheres = np.concatenate([rng.uniform(-1, 1, (5, 3)) + [1.5, 0, 1], np.full((5, 1), 0.1)],
                             1)
    ends = rng.uniform(-1, 1, (5, 6)) + [1.5, 0, 1, 1.5, 0, 1]
    robot = RobotGeometry.from_flat(spheres.ravel(), np.concatenate(
        [ends, np.full((5, 1), 0.05)], 1).ravel())
    limits, times = GuardLimits(), np.arange(51) / RATE_HZ
    rows = []
    for count in persons:
        poses = motion[:count, :51]                          # [P, 51, 17, 3]
        points = poses.reshape(-1, 3)
        persons_of = np.repeat(np.arange(count), 51 * 17)
        args = (points, np.tile(np.repeat(times, 17), count), persons_of,
                np.tile(np.arange(17), count * 51), robot, limits)
        for _ in range(5):
            assess(*args)
        elapsed = []
        for _ in range(repeats):
            start = time.perf_counter()
            assess(*args)
            elapsed.append((time.perf_counter() - start) * 1000.0)
        rows.append({'persons': count, 'robot_parts': robot.parts, **percentiles(elapsed)})
    return {'rows': rows}
