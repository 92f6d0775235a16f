# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``symlabel_eval``: the evaluation protocols, the baselines and the reports.

Protocols (50 Hz, 50 observed frames):

- ``strided`` (default): 50 future frames, every window at stride 10 over every test
  file long enough (363 windows over 5 actions on CMU-Mocap);
- ``8`` / ``256``: 8 or 256 random windows of 50 + 50 frames per action, seed 0;
- ``long``: 200 future frames (4 s) at stride 10, NPSS at 0-1, 1-2 and 2-4 s;
- ``robust``: the strided windows under one change at a time (other floors, frames,
  bodies, trackers, noise, idle people; ``symlabel_ros.robustness``), each row beside
  the unchanged split;
- ``collision``: the test clips streamed past robot spheres on and beside each path:
  the guard's warning lead times and false alarms (``symlabel_ros.collision_eval``).

Every protocol also reports whether the forecasts are valid bodies: the bone-length
error against the observed person, ankles below the observed lowest ankle, NaN.

Every method forecasts through the Predictor contract (``forecast(history,
horizon_frames)`` returning an object with ``.poses``): the model, its ablation without
labels, and the zero- and constant-velocity baselines defined here. MPJPE is the error
AT a horizon's frame (index horizon / 20 ms - 1), in millimetres, in the world frame and
pelvis-relative ('local'), averaged per action and then over actions.
"""

import argparse
import dataclasses
from dataclasses import dataclass, field
import json
from pathlib import Path
import sys
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros import collision_eval, dataset, metrics, robustness
from symlabel_ros.collision import GuardLimits
from symlabel_ros.figures import draw_side_view
from symlabel_ros.metrics import horizon_index, HORIZONS_MS, LONG_HORIZONS_MS
from symlabel_ros.model_frame import ModelFrame
from symlabel_ros.resample import RATE_HZ
from symlabel_ros.skeleton import JOINT_INDEX
from symlabel_ros.tables import markdown_table

OBSERVED_FRAMES = 50
MODEL_METHOD = 'symlabel'
ABLATION_METHOD = 'symlabel_no_labels'
BASELINE_METHODS = ('zero_velocity', 'constant_velocity')
ALL_METHODS = (MODEL_METHOD, ABLATION_METHOD) + BASELINE_METHODS
MODELS_DIR = Path(__file__).resolve().parent / 'models'
ABLATION_FILE = MODELS_DIR / 'no_labels.pt'
SCALE_NOTE = ("CMU-Mocap at 1 ASF unit = 0.0254/0.45 m (not the literature's 70 mm "
              'scale), global translation kept')


# --------------------------------------------------------------------------- protocols

@dataclass(frozen=True)
class Protocol:
    """How windows are drawn from the test sequences and what is reported."""

    name: str
    future_frames: int
    horizons_ms: Tuple[int, ...]
    npss_ranges_s: Tuple[Tuple[float, float], ...]
    stride: int = 10
    per_action: Optional[int] = None
    seed: int = 0
    observed_frames: int = OBSERVED_FRAMES

    @property
    def length(self) -> int:
        return self.observed_frames + self.future_frames

    @property
    def description(self) -> str:
        seconds = self.future_frames / RATE_HZ
        if self.per_action is None:
            how = f'every window at stride {self.stride}'
        else:
            how = f'{self.per_action} random windows per action (seed {self.seed})'
        return (f'{self.observed_frames} observed + {self.future_frames} future frames '
                f'({seconds:g} s) at {RATE_HZ:g} Hz, {how}')


PROTOCOLS = {
    'strided': Protocol('strided', 50, HORIZONS_MS, ((0.0, 1.0),)),
    '8': Protocol('8', 50, HORIZONS_MS, ((0.0, 1.0),), per_action=8),
    '256': Protocol('256', 50, HORIZONS_MS, ((0.0, 1.0),), per_action=256),
    'long': Protocol('long', 200, LONG_HORIZONS_MS, ((0.0, 1.0), (1.0, 2.0), (2.0, 4.0))),
    'robust': Protocol('robust', 50, HORIZONS_MS, ((0.0, 1.0),)),
    'collision': Protocol('collision', 50, (1000,), ()),
}


def protocol_windows(sequences: Sequence[dataset.Sequence50],
                     protocol: Protocol) -> List[dataset.Window]:
    """Return the windows of a protocol over the sequences."""
    if protocol.per_action is None:
        return dataset.strided_windows(sequences, protocol.length, protocol.stride)
    return dataset.random_windows(sequences, protocol.length, protocol.per_action,
                                  seed=protocol.seed)


# --------------------------------------------------------------------------- baselines

@dataclass
class BaselineForecast:
    """What a baseline returns: poses [P, H, 17, 3] and their times ahead [H] (s)."""

    poses: np.ndarray
    times: np.ndarray


def _check_history(history, needed: int) -> np.ndarray:
    history = np.asarray(history, dtype=float)
    if history.ndim != 4 or history.shape[-1] != 3:
        raise ValueError(f'history must be [P, F, J, 3], got shape {history.shape}')
    if history.shape[1] < needed:
        raise ValueError(f'history has {history.shape[1]} frames; {needed} are needed')
    return history


def _times(horizon_frames: int) -> np.ndarray:
    return np.arange(1, horizon_frames + 1) / RATE_HZ


class ZeroVelocity:
    """Baseline: the last observed pose, held for every future frame."""

    history_frames = 1
    label_names = ()
    default_warmup = 0

    def forecast(self, history, horizon_frames: int, warmup=None) -> BaselineForecast:
        history = _check_history(history, self.history_frames)
        poses = np.repeat(history[:, -1:], horizon_frames, axis=1)
        return BaselineForecast(poses, _times(horizon_frames))


class ConstantVelocity:
    """
    Baseline: the last observed velocity, extrapolated linearly.

    The velocity is the mean frame-to-frame displacement over the last
    ``velocity_frames`` steps, (x_t - x_{t-n}) / n; the future frame k (k = 1, 2, ...)
    is x_t + k v. ``velocity_frames=1`` is the plain last-step difference x_t - x_{t-1};
    the default 5 (100 ms) is the one the project's reference numbers use.
    """

    label_names = ()
    default_warmup = 0

    def __init__(self, velocity_frames: int = 5):
        if velocity_frames < 1:
            raise ValueError('velocity_frames must be at least 1')
        self.velocity_frames = int(velocity_frames)

    @property
    def history_frames(self) -> int:
        return self.velocity_frames + 1

    def forecast(self, history, horizon_frames: int, warmup=None) -> BaselineForecast:
        history = _check_history(history, self.history_frames)
        n = self.velocity_frames
        velocity = (history[:, -1] - history[:, -1 - n]) / n
        steps = np.arange(1, horizon_frames + 1)[None, :, None, None]
        poses = history[:, -1:] + steps * velocity[:, None]
        return BaselineForecast(poses, _times(horizon_frames))


# --------------------------------------------------------------------------- methods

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
            raise ValueError(f'unknown method {name!r}; known: {", ".join(ALL_METHODS)}')
        if name in skipped and warn is not None:
            warn(f'{name}: skipped ({skipped[name]})')
    return methods, skipped


def forecast_batched(method, observed: np.ndarray, horizon_frames: int, batch: int = 64,
                     warmup=None) -> Dict[str, np.ndarray]:
    """Forecast windows [N, t, 17, 3] in batches; poses and, where given, labels."""
    needed = int(getattr(method, 'history_frames', 1))
    if needed > observed.shape[1]:
        raise ValueError(f'the method needs {needed} observed frames; the protocol '
                         f'observes {observed.shape[1]}')
    parts: Dict[str, List[np.ndarray]] = {}
    for start in range(0, len(observed), batch):
        kwargs = {} if warmup is None else {'warmup': warmup}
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


# --------------------------------------------------------------------------- scoring

@dataclass
class TestSet:
    """The windows of a protocol as arrays, with each window's action."""

    protocol: Protocol
    sequences: Sequence[dataset.Sequence50]
    windows: List[dataset.Window]
    observed: np.ndarray
    future: np.ndarray
    actions: np.ndarray

    @classmethod
    def build(cls, sequences, protocol: Protocol) -> 'TestSet':
        windows = protocol_windows(sequences, protocol)
        if not windows:
            raise ValueError(f'no sequence is long enough for {protocol.length}-frame '
                             'windows')
        joints = dataset.window_array(sequences, windows, protocol.length)
        actions = np.array([sequences[w.sequence].action for w in windows])
        t = protocol.observed_frames
        return cls(protocol, sequences, windows, joints[:, :t], joints[:, t:], actions)

    @property
    def action_names(self) -> List[str]:
        return sorted(set(self.actions.tolist()))


@dataclass
class Evaluation:
    """A finished evaluation: the JSON report plus what the pictures need."""

    report: Dict
    test_set: TestSet
    predictions: Dict[str, np.ndarray] = field(default_factory=dict)
    curves: Dict[str, Dict[str, np.ndarray]] = field(default_factory=dict)


def _round(values, digits: int = 4) -> List[float]:
    return [round(float(v), digits) for v in np.atleast_1d(values)]


def score(poses: np.ndarray, test_set: TestSet) -> Tuple[Dict, Dict[str, np.ndarray]]:
    """Score one method's forecasts and its per-frame error curves (mm)."""
    protocol = test_set.protocol
    index = [horizon_index(h) for h in protocol.horizons_ms]
    entry: Dict = {'per_action': {a: {} for a in test_set.action_names}}
    curves = {}
    for frame in metrics.FRAMES:
        errors = metrics.mpjpe(poses, test_set.future, frame) * 1000.0   # [N, H] mm
        per_action = {a: errors[test_set.actions == a].mean(axis=0)
                      for a in test_set.action_names}
        curve = np.mean(list(per_action.values()), axis=0)
        curves[frame] = curve
        entry[frame] = _round(curve[index])
        for action, values in per_action.items():
            entry['per_action'][action][frame] = _round(values[index])
    entry['npss'] = {}
    for frame in metrics.FRAMES:
        pred, truth = metrics.in_frame(poses, frame), metrics.in_frame(test_set.future, frame)
        per_action = {}
        for action in test_set.action_names:
            mask = test_set.actions == action
            per_action[action] = [_npss_range(pred[mask], truth[mask], r)
                                  for r in protocol.npss_ranges_s]
        entry['npss'][frame] = _round(np.mean(list(per_action.values()), axis=0))
        for action, values in per_action.items():
            entry['per_action'][action].setdefault('npss', {})[frame] = _round(values)
    entry['body'] = body_validity(poses, test_set.observed, index)
    return entry, curves


def body_validity(poses: np.ndarray, observed: np.ndarray, index: Sequence[int]) -> Dict:
    """Bone-length error (%) at the horizons, the deepest ankle below the floor, NaN."""
    finite = bool(np.isfinite(poses).all())
    bones = metrics.bone_length_error(poses, observed) * 100.0
    below = metrics.below_floor(poses, observed) * 1000.0
    return {'bone_length_error_pct': _round(np.nanmean(bones, axis=0)[index], 3),
            'below_floor_max_mm': round(float(np.nanmax(below)), 2),
            'finite': finite}


def _npss_range(pred: np.ndarray, truth: np.ndarray, seconds: Tuple[float, float]) -> float:
    lo, hi = (int(round(s * RATE_HZ)) for s in seconds)
    return metrics.npss(pred[:, lo:hi], truth[:, lo:hi])


def label_scores(outputs: Dict[str, np.ndarray], truth_labels, test_set: TestSet):
    """Return observed and 1 s forecast label frame accuracy (None without labels)."""
    if truth_labels is None or 'labels' not in outputs or 'observed_labels' not in outputs:
        return None
    t = test_set.protocol.observed_frames
    seen = outputs['observed_labels']
    ahead = min(int(RATE_HZ), outputs['labels'].shape[1])
    true_seen = np.stack([truth_labels[w.sequence][w.start + t - seen.shape[1]:w.start + t]
                          for w in test_set.windows])
    true_ahead = np.stack([truth_labels[w.sequence][w.start + t:w.start + t + ahead]
                           for w in test_set.windows])
    forecast = outputs['labels'][:, :ahead]
    # "Nothing changes": f_L's label of the last observed frame, repeated.
    repeated = np.repeat(seen[:, -1:], ahead, axis=1)
    return {
        'observed_accuracy': round(metrics.label_accuracy(seen, true_seen), 4),
        'forecast_accuracy_1s': round(metrics.label_accuracy(forecast, true_ahead), 4),
        'repeat_last_accuracy_1s': round(metrics.label_accuracy(repeated, true_ahead), 4),
        'transitions_1s': metrics.label_transitions(forecast, seen[:, -1], true_ahead,
                                                    true_seen[:, -1], RATE_HZ),
    }


def evaluate(sequences: Sequence[dataset.Sequence50], protocol: Protocol,
             methods: Dict[str, object], batch: int = 64, warmup=None,
             skipped: Optional[Dict[str, str]] = None, log=None) -> Evaluation:
    """Forecast every window with every method and score the forecasts."""
    test_set = TestSet.build(sequences, protocol)
    report: Dict = {
        'protocol': protocol.name,
        'description': protocol.description,
        'scale': SCALE_NOTE,
        'units': 'mm',
        'rate_hz': RATE_HZ,
        'observed_frames': protocol.observed_frames,
        'future_frames': protocol.future_frames,
        'horizons_ms': list(protocol.horizons_ms),
        'npss_ranges_s': [list(r) for r in protocol.npss_ranges_s],
        'windows': len(test_set.windows),
        'windows_per_action': {a: int(np.sum(test_set.actions == a))
                               for a in test_set.action_names},
        'methods': {},
    }
    if skipped:
        report['skipped'] = dict(skipped)
    result = Evaluation(report, test_set)
    for name, method in methods.items():
        if log is not None:
            log(f'{name}: forecasting {len(test_set.windows)} windows')
        warm = warmup if name in (MODEL_METHOD, ABLATION_METHOD) else None
        outputs = forecast_batched(method, test_set.observed, protocol.future_frames,
                                   batch, warm)
        entry, curves = score(outputs['poses'], test_set)
        labels = label_scores(outputs, ground_truth_labels(method, sequences), test_set)
        if labels is not None:
            entry['labels'] = labels
            if name == MODEL_METHOD:
                report['labels'] = labels
        report['methods'][name] = entry
        result.predictions[name] = outputs['poses']
        result.curves[name] = curves
    return result


def evaluate_robust(sequences: Sequence[dataset.Sequence50], methods: Dict[str, object],
                    batch: int = 64, h36m_skeleton=None, skipped=None, log=None) -> Dict:
    """Run the robust protocol: the strided windows under each change of robustness.py."""
    protocol = PROTOCOLS['robust']
    test_set = TestSet.build(sequences, dataclasses.replace(protocol, name='strided'))

    def forecast(method, observed, horizon):
        return forecast_batched(method, observed, horizon, batch)['poses']
    rows = robustness.run(test_set, methods, forecast, score, h36m_skeleton, log)
    report = {
        'protocol': 'robust',
        'description': PROTOCOLS['strided'].description + ', one change at a time',
        'scale': SCALE_NOTE, 'units': 'mm', 'rate_hz': RATE_HZ,
        'horizons_ms': list(protocol.horizons_ms), 'windows': len(test_set.windows),
        'windows_per_action': {a: int(np.sum(test_set.actions == a))
                               for a in test_set.action_names},
        'changes': rows,
        'ratios_1s': {name: {frame: robustness.ratios(rows, name, frame)
                             for frame in metrics.FRAMES} for name in methods},
    }
    if skipped:
        report['skipped'] = dict(skipped)
    return report


def robust_markdown(report: Dict) -> str:
    """Render the robust report: a summary at 1 s, then every horizon of every change."""
    horizons = [f'{h} ms' for h in report['horizons_ms']]
    rows = report['changes']
    names = list(rows['none']['methods'])
    out = [f'# symlabel_eval: protocol robust, {report["windows"]} windows per change', '',
           f'{report["description"]}; {report["scale"]}. Errors of scaled bodies are '
           'scaled back. MPJPE in mm, mean over actions.', '',
           '## At 1 s: error and its ratio to the unchanged split', '']
    heads = ['change', 'kind'] + [f'{n} {f}' for n in names for f in metrics.FRAMES]
    table = []
    for change, row in rows.items():
        cells = [change, row['kind']]
        for name in names:
            for frame in metrics.FRAMES:
                value = row['methods'][name][frame][-1]
                ratio = report['ratios_1s'][name][frame].get(change)
                cells.append(f'{value:.1f}' + ('' if ratio is None else f' ({ratio:.3f})'))
        table.append(cells)
    out += markdown_table(heads, table, 'll' + 'r' * (len(heads) - 2)) + ['']
    titles = {'world': 'World frame', 'local': 'Pelvis-relative (local)'}
    for frame in metrics.FRAMES:
        out += [f'## Every horizon, {titles[frame]}', '']
        out += _table([((change, name), row['methods'][name][frame])
                       for change, row in rows.items() for name in names],
                      ['change', 'method'], horizons)
        out.append('')
    out += ['## Valid bodies under each change (bone-length error % at 1 s, deepest '
            'ankle below the floor in mm)', '']
    out += _table([((change, name), [row['methods'][name]['body']['bone_length_error_pct'][-1],
                                     row['methods'][name]['body']['below_floor_max_mm']])
                   for change, row in rows.items() for name in names],
                  ['change', 'method'], ['bones % at 1 s', 'below floor mm'], digits=2)
    out.append('')
    if report.get('skipped'):
        out += ['Skipped: ' + '; '.join(f'{n} ({why})'
                                        for n, why in report['skipped'].items()), '']
    return '\n'.join(out)


# --------------------------------------------------------------------------- reports

def _table(rows: Sequence[Tuple[Sequence[str], Sequence[float]]], heads: Sequence[str],
           columns: Sequence[str], digits: int = 1) -> List[str]:
    return markdown_table(list(heads) + list(columns),
                          [list(keys) + [f'{v:.{digits}f}' for v in values]
                           for keys, values in rows],
                          'l' * len(heads) + 'r' * len(columns))


def _or_nan(value) -> float:
    return float('nan') if value is None else value


def markdown(report: Dict) -> str:
    """Render the report as markdown tables (methods as rows, horizons as columns)."""
    horizons = [f'{h} ms' for h in report['horizons_ms']]
    methods = report['methods']
    out = [f'# symlabel_eval: protocol {report["protocol"]}, {report["windows"]} windows',
           '', f'{report["description"]}; {report["scale"]}.',
           "MPJPE in mm at the horizon's frame, the mean over actions of the per-action "
           'means (' + ', '.join(f'{a} {n}' for a, n in report['windows_per_action'].items())
           + ').', '']
    titles = {'world': 'World frame (global translation included)',
              'local': 'Pelvis-relative (local)'}
    for frame in metrics.FRAMES:
        out += [f'## MPJPE, {titles[frame]}', '']
        out += _table([((name,), entry[frame]) for name, entry in methods.items()],
                      ['method'], horizons)
        out.append('')
    for frame in metrics.FRAMES:
        out += [f'## MPJPE per action, {titles[frame]}', '']
        rows = [((action, name), entry['per_action'][action][frame])
                for action in report['windows_per_action']
                for name, entry in methods.items()]
        out += _table(rows, ['action', 'method'], horizons)
        out.append('')
    ranges = [f'{lo:g}-{hi:g} s' for lo, hi in report['npss_ranges_s']]
    out += ['## NPSS (lower is better)', '']
    out += _table([((name, frame), entry['npss'][frame])
                   for name, entry in methods.items() for frame in metrics.FRAMES],
                  ['method', 'joints'], ranges, digits=4)
    out.append('')
    out += ['## Valid bodies', '',
            'Mean bone-length error (%) against the observed person at each horizon; '
            'the deepest ankle below the lowest observed ankle (mm); every value finite.',
            '']
    out += _table([((name, f'{entry["body"]["below_floor_max_mm"]:.1f}',
                     'yes' if entry['body']['finite'] else 'NO'),
                    entry['body']['bone_length_error_pct'])
                   for name, entry in methods.items()],
                  ['method', 'below floor (mm)', 'finite'], horizons, digits=2)
    out.append('')
    labelled = {n: e['labels'] for n, e in methods.items() if 'labels' in e}
    if labelled:
        out += ['## Labels', '',
                'Frame accuracy of the observed labels and of the forecast over 0-1 s, '
                "beside repeating the method's last observed label; changes of the true "
                'label within 1 s: how many windows change, recall and precision of the '
                'changes the forecast announces, the median timing error of the first '
                'change and the edit distance of the collapsed label sequences.', '']
        rows = []
        for name, v in labelled.items():
            change = v['transitions_1s']
            rows.append(((name,), [v['observed_accuracy'], v['forecast_accuracy_1s'],
                                   v['repeat_last_accuracy_1s'],
                                   _or_nan(change['windows_changing']),
                                   _or_nan(change['recall']), _or_nan(change['precision']),
                                   _or_nan(change['timing_error_s']),
                                   _or_nan(change['edit_distance'])]))
        out += _table(rows, ['method'], ['observed', 'forecast 0-1 s', 'repeat last',
                                         'windows changing', 'recall', 'precision',
                                         'timing error (s)', 'edit distance'], digits=3)
        out.append('')
    if report.get('skipped'):
        out += ['Skipped: ' + '; '.join(f'{n} ({why})'
                                        for n, why in report['skipped'].items()), '']
    return '\n'.join(out)


COLORS = {MODEL_METHOD: 'tab:green', ABLATION_METHOD: 'tab:olive',
          'zero_velocity': 'tab:purple', 'constant_velocity': 'tab:orange'}


def _color(name: str) -> str:
    return COLORS.get(name, 'tab:red')


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def plot_errors(evaluation: Evaluation, path) -> None:
    """Plot MPJPE against horizon for every method, world and local."""
    plt = _pyplot()
    report = evaluation.report
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ms = 1000.0 * np.arange(1, report['future_frames'] + 1) / RATE_HZ
    index = [horizon_index(h) for h in report['horizons_ms']]
    for ax, frame in zip(axes, metrics.FRAMES):
        for name, curves in evaluation.curves.items():
            color = _color(name)
            ax.plot(ms, curves[frame], color=color, label=name)
            ax.plot(ms[index], curves[frame][index], 'o', color=color, ms=4)
        ax.set_title(f'MPJPE, {frame}')
        ax.set_xlabel('horizon (ms)')
        ax.set_ylabel('mm')
        ax.grid(alpha=0.3)
        ax.set_xlim(0, ms[-1])
        ax.set_ylim(bottom=0)
    axes[0].legend(loc='upper left', fontsize=8)
    fig.suptitle(f'protocol {report["protocol"]}: {report["windows"]} windows, '
                 'mean over actions', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def example_windows(test_set: TestSet, count: int = 5) -> List[int]:
    """Pick a few windows to draw: the middle window of each action, up to ``count``."""
    picks = []
    for action in test_set.action_names[:count]:
        where = np.flatnonzero(test_set.actions == action)
        picks.append(int(where[len(where) // 2]))
    return picks


def plot_examples(evaluation: Evaluation, path, count: int = 5,
                  methods: Optional[Sequence[str]] = None) -> None:
    """
    Draw forecasts against the truth: side-view stick figures in the model frame.

    One row per example window; the first column shows the observed poses (0.8 and
    0.4 s before, and the last one), the others the truth (black) and each method's
    forecast at a few horizons. Side view: x forward along the person's heading at the
    last observation, z up.
    """
    plt = _pyplot()
    test_set = evaluation.test_set
    names = list(methods or evaluation.predictions)
    picks = example_windows(test_set, count)
    future_ms = 1000.0 * test_set.protocol.future_frames / RATE_HZ
    horizons = [h for h in (160, 400, 1000, 2000, 4000) if h <= future_ms]
    fig, axes = plt.subplots(len(picks), len(horizons) + 1, squeeze=False,
                             figsize=(2.6 * (len(horizons) + 1), 2.8 * len(picks)))
    pelvis = JOINT_INDEX['pelvis']
    for row, n in enumerate(picks):
        frame = ModelFrame.from_pose(test_set.observed[n:n + 1, -1])

        def local(joints):
            return frame.to_model(joints[None])[0]
        observed = local(test_set.observed[n])
        ax = axes[row, 0]
        for back, alpha in ((40, 0.3), (20, 0.6), (1, 1.0)):
            if back <= len(observed):
                draw_side_view(ax, observed[-back], 'tab:blue', alpha=alpha)
        _frame_axes(ax, observed[-1, pelvis, 0])
        w = test_set.windows[n]
        ax.set_title(f'{test_set.sequences[w.sequence].name} @{w.start}: observed',
                     fontsize=8)
        truth = local(test_set.future[n])
        forecasts = {name: local(evaluation.predictions[name][n]) for name in names}
        for col, h in enumerate(horizons, start=1):
            ax = axes[row, col]
            k = horizon_index(h)
            draw_side_view(ax, truth[k], 'black', width=3.5, alpha=0.3)
            for name, poses in forecasts.items():
                draw_side_view(ax, poses[k], _color(name))
            _frame_axes(ax, truth[k, pelvis, 0])
            ax.set_title(f'+{h} ms', fontsize=8)
    from matplotlib.lines import Line2D
    keys = [('observed', 'tab:blue', 1.5, 1.0), ('truth', 'black', 3.5, 0.3)]
    keys += [(name, _color(name), 1.5, 1.0) for name in names]
    handles = [Line2D([], [], color=c, lw=w, alpha=a) for _, c, w, a in keys]
    fig.legend(handles, [k[0] for k in keys], loc='lower center', ncol=len(keys),
               fontsize=8)
    fig.subplots_adjust(left=0.05, right=0.98, top=0.95, bottom=0.08, wspace=0.25,
                        hspace=0.3)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _frame_axes(ax, centre_x: float) -> None:
    ax.set_xlim(centre_x - 1.0, centre_x + 1.0)
    ax.set_ylim(-0.1, 2.1)
    ax.set_aspect('equal')
    ax.set_xticks(np.round(centre_x, 1) + np.array([-0.5, 0.0, 0.5]))
    ax.set_yticks([0.0, 1.0, 2.0])
    ax.tick_params(labelsize=6)
    ax.grid(alpha=0.2)


# --------------------------------------------------------------------------- CLI

def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='symlabel_eval',
        description='Evaluate the forecaster and the baselines on a test split: MPJPE '
                    '(world and pelvis-relative) at 80-1000 ms, NPSS, label accuracy.')
    parser.add_argument('--data', required=True, help='CMU-Mocap folder (train/, test/)')
    parser.add_argument('--split', default='test', choices=dataset.SPLITS)
    parser.add_argument('--protocol', default='strided', choices=sorted(PROTOCOLS),
                        help='strided (default): every window at stride 10; 8/256: '
                             'random windows per action; long: 4 s future; robust: '
                             'the strided windows under other floors, frames, bodies, '
                             'trackers, noise and idle people; collision: the warnings '
                             'of the guard on the clips streamed past robot spheres')
    parser.add_argument('--h36m-skeleton', default=None,
                        help="Human3.6M skeleton.json for the robust protocol's second "
                             'body (default: h36m_format/skeleton.json beside --data)')
    parser.add_argument('--stride', type=int, default=None,
                        help='window stride of the strided and long protocols (10)')
    parser.add_argument('--model', default=None,
                        help='model file (default: the bundled weights)')
    parser.add_argument('--ablation', default=None,
                        help='model file trained without labels (default: bundled '
                             'models/no_labels.pt if present)')
    parser.add_argument('--methods', default=','.join(ALL_METHODS),
                        help=f'comma-separated subset of {",".join(ALL_METHODS)}')
    parser.add_argument('--velocity-frames', type=int, default=5,
                        help='steps averaged for the constant-velocity baseline (5)')
    parser.add_argument('--warmup', type=int, default=None,
                        help='warm-up frames w of the model (default: its own)')
    parser.add_argument('--device', default='cpu')
    parser.add_argument('--batch', type=int, default=64, help='windows per forecast call')
    parser.add_argument('--json', default=None, help='write the report as JSON here')
    parser.add_argument('--markdown', default=None, help='write markdown tables here')
    parser.add_argument('--plot', default=None, help='PNG of error against horizon')
    parser.add_argument('--examples', default=None,
                        help='PNG of forecasts against the truth for a few windows')
    return parser


def main(argv=None) -> int:
    """Console entry point ``symlabel_eval``."""
    parser = _parser()
    args = parser.parse_args(argv)

    def log(text):
        print(f'symlabel_eval: {text}', file=sys.stderr)
    names = [n.strip() for n in args.methods.split(',') if n.strip()]
    unknown = [n for n in names if n not in ALL_METHODS]
    if unknown or not names:
        parser.error(f'unknown method(s) {", ".join(unknown)}; '
                     f'known: {", ".join(ALL_METHODS)}')
    folder = Path(args.data) / ('test' if args.split == 'test' else 'train')
    if not folder.is_dir():
        parser.error(f'{args.data} is not a CMU-Mocap folder: {folder} is missing')
    protocol = PROTOCOLS[args.protocol]
    if args.stride is not None:
        if args.stride < 1:
            parser.error('--stride must be at least 1')
        protocol = dataclasses.replace(protocol, stride=args.stride)
    try:
        methods, skipped = build_methods(names, args.model, args.ablation, args.device,
                                         args.velocity_frames, warn=log)
    except MethodUnavailable as error:
        log(str(error))
        return 2
    if not methods:
        log('no method left to evaluate')
        return 2
    if args.protocol == 'robust':
        return _main_robust(args, methods, skipped, log)
    if args.protocol == 'collision':
        return _main_collision(args, methods, log)
    try:
        sequences = dataset.load_cmu(args.data, args.split)
        evaluation = evaluate(sequences, protocol, methods, args.batch, args.warmup,
                              skipped, log)
    except (OSError, ValueError) as error:
        log(f'error: {error}')
        return 2
    evaluation.report['data'] = str(args.data)
    evaluation.report['split'] = args.split
    text = markdown(evaluation.report)
    print(text)
    if args.json:
        _write(args.json, json.dumps(evaluation.report, indent=2) + '\n')
    if args.markdown:
        _write(args.markdown, text + '\n')
    if args.plot:
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        plot_errors(evaluation, args.plot)
    if args.examples:
        Path(args.examples).parent.mkdir(parents=True, exist_ok=True)
        plot_examples(evaluation, args.examples)
    return 0


def _main_robust(args, methods, skipped, log) -> int:
    """``--protocol robust``: the report as markdown (stdout, --markdown) and JSON."""
    h36m = args.h36m_skeleton
    if h36m is None:
        beside = Path(args.data).parent / 'h36m_format' / 'skeleton.json'
        h36m = str(beside) if beside.is_file() else None
    try:
        sequences = dataset.load_cmu(args.data, args.split)
        report = evaluate_robust(sequences, methods, args.batch, h36m, skipped, log)
    except (OSError, ValueError) as error:
        log(f'error: {error}')
        return 2
    report['data'], report['split'] = str(args.data), args.split
    text = robust_markdown(report)
    print(text)
    if args.json:
        _write(args.json, json.dumps(report, indent=2) + '\n')
    if args.markdown:
        _write(args.markdown, text + '\n')
    return 0


def _main_collision(args, methods, log) -> int:
    """``--protocol collision``: the guard fed by each method, and by the true future."""
    streams = {name: collision_eval.forecasting(m) for name, m in methods.items()}
    streams['true_future'] = collision_eval.true_future
    try:
        sequences = dataset.load_cmu(args.data, args.split)
        report = collision_eval.evaluate(sequences, streams, GuardLimits())
    except (OSError, ValueError) as error:
        log(f'error: {error}')
        return 2
    report['data'], report['split'] = str(args.data), args.split
    text = collision_eval.markdown(report)
    print(text)
    if args.json:
        _write(args.json, json.dumps(report, indent=2) + '\n')
    if args.markdown:
        _write(args.markdown, text)
    return 0


def _write(path, text: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


if __name__ == '__main__':
    sys.exit(main())
