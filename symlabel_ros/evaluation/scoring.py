# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Scoring forecasts: MPJPE at the horizons per action, NPSS, valid bodies, labels."""

import dataclasses
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros import dataset, metrics
from symlabel_ros.evaluation import robustness
from symlabel_ros.evaluation.methods import ABLATION_METHOD, forecast_batched, \
    ground_truth_labels, MODEL_METHOD, ORACLE_METHOD
from symlabel_ros.evaluation.protocols import Protocol, protocol_windows, PROTOCOLS, SCALE_NOTE
from symlabel_ros.metrics import horizon_index
from symlabel_ros.resample import RATE_HZ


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


def label_scores(outputs: Dict[str, np.ndarray], truth_labels, test_set: TestSet,
                 per_action: bool = False):
    """
    Return observed and 1 s forecast label frame accuracy (None without labels).

    ``per_action`` adds the same scores over each action's windows ('per_action').
    """
    truth = window_truth(truth_labels, test_set)
    if truth is None or not _has_labels(outputs):
        return None
    observed = test_set.protocol.observed_frames
    scores = window_label_scores(outputs, truth, observed)
    if per_action:
        scores['per_action'] = {}
        for action in test_set.action_names:
            mine = test_set.actions == action
            scores['per_action'][action] = window_label_scores(
                {k: v[mine] for k, v in outputs.items()}, truth[mine], observed)
    return scores


def window_truth(truth_labels, test_set: TestSet) -> Optional[np.ndarray]:
    """Each window's true label ids [N, observed + future] from per-sequence ids, or None."""
    if truth_labels is None:
        return None
    return np.stack([truth_labels[w.sequence][w.start:w.start + test_set.protocol.length]
                     for w in test_set.windows])


def _has_labels(outputs: Dict[str, np.ndarray]) -> bool:
    return 'labels' in outputs and 'observed_labels' in outputs


def window_label_scores(outputs: Dict[str, np.ndarray], truth: np.ndarray, observed: int):
    """Score a method's labels against true label ids [N, F] of its windows (``observed`` seen)."""
    seen = outputs['observed_labels']
    ahead = min(int(RATE_HZ), outputs['labels'].shape[1])
    true_seen, true_ahead = truth[:, observed - seen.shape[1]:observed], \
        truth[:, observed:observed + ahead]
    # "Nothing changes": f_L's label of the last observed frame, repeated.
    scores = metrics.label_forecast_scores(outputs['labels'][:, :ahead], seen[:, -1],
                                           true_ahead, true_seen[:, -1], RATE_HZ)
    return {
        'observed_accuracy': round(metrics.label_accuracy(seen, true_seen), 4),
        'forecast_accuracy_1s': round(scores.pop('accuracy'), 4),
        'repeat_last_accuracy_1s': round(scores.pop('repeat_last_accuracy'), 4),
        'transitions_1s': scores,
    }


def changed_truth(method, windows: np.ndarray) -> Optional[np.ndarray]:
    """
    Return true label ids [N, F] where a change altered the motion (idle, onset), or None.

    What the method's scheme reads in each changed window [N, F, 17, 3] alone (schemes
    that label joints): close to labelling the whole recording, less so over a window's
    last frames, where the rules lack the frames after.
    """
    scheme = getattr(method, 'label_scheme', None)
    if not getattr(scheme, 'from_joints', False):
        return None
    return np.stack([scheme.label(window) for window in windows])


def true_future_labels(method, sequences, test_set: TestSet) -> np.ndarray:
    """Each window's future label ids [N, future] under the method's own scheme."""
    truth = ground_truth_labels(method, sequences)
    t, future = test_set.protocol.observed_frames, test_set.protocol.future_frames
    if truth is None:
        raise ValueError('the labels oracle needs a label scheme that labels this data')
    labels = np.stack([truth[w.sequence][w.start + t:w.start + t + future]
                       for w in test_set.windows])
    if (labels < 0).any():
        raise ValueError('the label scheme cannot label every test sequence')
    return labels


def evaluate(sequences: Sequence[dataset.Sequence50], protocol: Protocol,
             methods: Dict[str, object], batch: int = 64, warmup=None,
             skipped: Optional[Dict[str, str]] = None, log=None,
             scale: str = SCALE_NOTE) -> Evaluation:
    """Forecast every window with every method and score the forecasts (``scale``: units)."""
    test_set = TestSet.build(sequences, protocol)
    report: Dict = {
        'protocol': protocol.name,
        'description': protocol.description,
        'scale': scale,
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
        warm = warmup if name in (MODEL_METHOD, ABLATION_METHOD, ORACLE_METHOD) else None
        true_labels = (true_future_labels(method, sequences, test_set)
                       if getattr(method, 'needs_future_labels', False) else None)
        outputs = forecast_batched(method, test_set.observed, protocol.future_frames,
                                   batch, warm, true_labels)
        entry, curves = score(outputs['poses'], test_set)
        # The oracle's labels are the truth: nothing to score.
        labels = None if true_labels is not None else label_scores(
            outputs, ground_truth_labels(method, sequences), test_set, per_action=True)
        if labels is not None:
            entry['labels'] = labels
            if name == MODEL_METHOD:
                report['labels'] = labels
        report['methods'][name] = entry
        result.predictions[name] = outputs['poses']
        result.curves[name] = curves
    return result


def evaluate_robust(sequences: Sequence[dataset.Sequence50], methods: Dict[str, object],
                    batch: int = 64, h36m_skeleton=None, skipped=None, log=None,
                    draw: int = robustness.SEED, scale: str = SCALE_NOTE) -> Dict:
    """Run the robust protocol: the strided windows under each change of robustness.py."""
    protocol = PROTOCOLS['robust']
    test_set = TestSet.build(sequences, dataclasses.replace(protocol, name='strided'))

    def forecast(method, observed, horizon):
        return forecast_batched(method, observed, horizon, batch)
    # What the person did, per method's scheme: once, for every change that keeps it.
    truths = {name: window_truth(ground_truth_labels(method, sequences), test_set)
              for name, method in methods.items()}

    def labels(name, outputs, change, windows):
        truth = truths[name] if change.keeps_motion else changed_truth(methods[name], windows)
        if truth is None or not _has_labels(outputs):
            return None
        return window_label_scores(outputs, truth, protocol.observed_frames)
    rows = robustness.run(test_set, methods, forecast, score, h36m_skeleton, log, draw,
                          labels)
    report = {
        'protocol': 'robust',
        'description': (PROTOCOLS['strided'].description
                        + ', one change at a time, then a whole rig at once'),
        'scale': scale, 'units': 'mm', 'rate_hz': RATE_HZ,
        'horizons_ms': list(protocol.horizons_ms), 'windows': len(test_set.windows),
        'draw': draw,
        'windows_per_action': {a: int(np.sum(test_set.actions == a))
                               for a in test_set.action_names},
        'changes': rows,
        'ratios_1s': {name: {frame: robustness.ratios(rows, name, frame)
                             for frame in metrics.FRAMES} for name in methods},
    }
    if skipped:
        report['skipped'] = dict(skipped)
    return report
