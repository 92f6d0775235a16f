# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Forecast metrics: MPJPE (world and pelvis-relative), NPSS and label frame accuracy.

All functions take numpy arrays of canonical joints ``[..., F, 17, 3]`` in metres and
return metres (multiply by 1000 for the millimetres of the reports). The horizons every
report names, and the frame at each, live here too.
"""

import numpy as np

from symlabel_ros import body
from symlabel_ros.resample import RATE_HZ
from symlabel_ros.skeleton import bone_lengths, JOINT_INDEX

FRAMES = ('world', 'local')
HORIZONS_MS = (80, 160, 320, 400, 560, 1000)
LONG_HORIZONS_MS = HORIZONS_MS + (2000, 3000, 4000)
_PELVIS = JOINT_INDEX['pelvis']


def horizon_index(horizon_ms: float) -> int:
    """Return the index into the future frames of the frame ``horizon_ms`` ahead (80 ms -> 3)."""
    return int(round(horizon_ms * RATE_HZ / 1000.0)) - 1


def pelvis_relative(joints: np.ndarray) -> np.ndarray:
    """Subtract each frame's pelvis from every joint of ``[..., 17, 3]`` joints."""
    joints = np.asarray(joints, dtype=float)
    return joints - joints[..., _PELVIS:_PELVIS + 1, :]


def in_frame(joints: np.ndarray, frame: str) -> np.ndarray:
    """Return joints as the metric sees them: world unchanged, local pelvis-relative."""
    if frame == 'world':
        return np.asarray(joints, dtype=float)
    if frame == 'local':
        return pelvis_relative(joints)
    raise ValueError(f'unknown frame {frame!r}; use one of {FRAMES}')


def mpjpe(prediction: np.ndarray, truth: np.ndarray, frame: str = 'world') -> np.ndarray:
    """
    Compute the mean per-joint position error of every frame, ``[..., F, J, 3]`` -> ``[..., F]``.

    The mean over joints of the Euclidean distance between predicted and true joints;
    ``frame='local'`` first subtracts each frame's own pelvis from prediction and truth,
    so it measures the body pose without the global translation.
    """
    prediction = np.asarray(prediction, dtype=float)
    truth = np.asarray(truth, dtype=float)
    if prediction.shape != truth.shape:
        raise ValueError(f'prediction {prediction.shape} and truth {truth.shape} differ')
    diff = in_frame(prediction, frame) - in_frame(truth, frame)
    return np.linalg.norm(diff, axis=-1).mean(axis=-1)


def power_spectrum(sequences: np.ndarray) -> np.ndarray:
    """Compute the power |FFT|^2 over time (axis 1) of [N, T, ...] sequences, [N, T, D]."""
    sequences = np.asarray(sequences, dtype=float)
    flat = sequences.reshape(sequences.shape[0], sequences.shape[1], -1)
    return np.abs(np.fft.fft(flat, axis=1)) ** 2


def npss(prediction: np.ndarray, truth: np.ndarray) -> float:
    """
    Compute the Normalized Power Spectrum Similarity (Gopalakrishnan et al., 2019).

    ``prediction`` and ``truth`` are ``[N, T, ...]``: N sequences of T frames; every
    trailing entry (a joint coordinate) is one dimension. For each sequence and
    dimension: the power spectrum over the T frames (the full FFT, negative
    frequencies included, as in the authors' code), normalised to sum 1,
    its cumulative sum, and the earth mover's distance sum_f |cdf_truth - cdf_pred|.
    The result is the average of these distances weighted by the total ground-truth
    power of each dimension. 0 means identical normalised spectra; lower is better.
    A dimension without power (a constant zero, such as the pelvis of pelvis-relative
    joints) has weight 0; a silent predicted dimension counts as an all-zero cdf.
    """
    if np.shape(prediction) != np.shape(truth):
        raise ValueError(f'prediction {np.shape(prediction)} and truth {np.shape(truth)} '
                         'differ')
    gt_power = power_spectrum(truth)
    gt_total = gt_power.sum(axis=1)
    if gt_total.sum() <= 0.0:
        raise ValueError('NPSS needs a ground truth with some power')
    pred_power = power_spectrum(prediction)
    pred_total = pred_power.sum(axis=1)
    gt_cdf = np.cumsum(_normalise(gt_power, gt_total), axis=1)
    pred_cdf = np.cumsum(_normalise(pred_power, pred_total), axis=1)
    emd = np.abs(gt_cdf - pred_cdf).sum(axis=1)
    return float(np.average(emd, weights=gt_total))


def _normalise(power: np.ndarray, total: np.ndarray) -> np.ndarray:
    safe = np.where(total > 0.0, total, 1.0)
    return np.where(total[:, None] > 0.0, power / safe[:, None], 0.0)


def label_accuracy(predicted: np.ndarray, truth: np.ndarray) -> float:
    """
    Return the share of frames whose predicted label id equals the true one.

    Frames with a negative true label (unknown) are left out; NaN if none is left.
    """
    predicted = np.asarray(predicted)
    truth = np.asarray(truth)
    if predicted.shape != truth.shape:
        raise ValueError(f'predicted {predicted.shape} and true {truth.shape} labels differ')
    known = truth >= 0
    if not known.any():
        return float('nan')
    return float(np.mean(predicted[known] == truth[known]))


def label_forecast_scores(predicted: np.ndarray, current: np.ndarray, truth: np.ndarray,
                          truth_now: np.ndarray, rate_hz: float) -> dict:
    """
    Score forecast labels [N, H] against the true ones beside repeating ``current`` [N].

    ``current`` is the method's label of the last observed frame, ``truth_now`` the true
    one. Returns the frame accuracy of the forecast and of repeating the current label
    (``label_accuracy``: unknown truth left out) and the changes (``label_transitions``).
    """
    repeated = np.repeat(np.asarray(current)[:, None], np.shape(truth)[1], axis=1)
    return {'accuracy': label_accuracy(predicted, truth),
            'repeat_last_accuracy': label_accuracy(repeated, truth),
            **label_transitions(predicted, current, truth, truth_now, rate_hz)}


def bone_length_error(prediction: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """
    Mean relative bone-length error [N, F] of forecasts [N, F, 17, 3].

    Against the observed person's own bones: their median over the observed frames
    [N, T, 17, 3]. 0.02 is 2 %.
    """
    own = body.person_bones(np.asarray(observed, dtype=float))[:, None]
    lengths = bone_lengths(np.asarray(prediction, dtype=float))
    return (np.abs(lengths - own) / own).mean(-1)


def below_floor(prediction: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """How far (m, >= 0) [N, F] the forecast ankles go below the observed lowest ankle."""
    lowest = body.lowest_ankle(np.asarray(observed, dtype=float))[:, None]
    ankles = np.asarray(prediction)[..., body.ANKLES, 2].min(-1)
    return np.maximum(lowest - ankles, 0.0)


def _first_change(labels: np.ndarray, current: np.ndarray) -> np.ndarray:
    """Index [N] of the first future frame whose label differs from ``current``; -1: none."""
    changed = labels != current[:, None]
    return np.where(changed.any(1), changed.argmax(1), -1)


def _segments(labels) -> list:
    """Collapse runs of a label sequence: [1, 1, 4, 4, 1] -> [1, 4, 1]."""
    labels = list(labels)
    return [x for i, x in enumerate(labels) if i == 0 or x != labels[i - 1]]


def _edit_distance(a: list, b: list) -> int:
    row = list(range(len(b) + 1))
    for i, x in enumerate(a, start=1):
        previous, row[0] = row[0], i
        for j, y in enumerate(b, start=1):
            previous, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, previous + (x != y))
    return row[-1]


def label_transitions(predicted: np.ndarray, predicted_now: np.ndarray, truth: np.ndarray,
                      truth_now: np.ndarray, rate_hz: float) -> dict:
    """
    How well forecast labels [N, H] announce changes of what the person does.

    ``predicted_now`` [N] is the method's label of the last observed frame, ``truth_now``
    the true one; ``truth`` [N, H] the true future labels. A window changes when its true
    future leaves the true current label; the forecast announces a change when it leaves
    its own current label. Returns recall and precision of announced changes, the share
    of the windows without a change that announce one (false alarms: a person standing
    still told to set off), the median timing error (s) of the first change where both
    change, and the mean edit distance between the collapsed label sequences (current
    label, then the future). Windows with an unknown (negative) true label are left out.
    """
    known = (np.asarray(truth) >= 0).all(1) & (np.asarray(truth_now) >= 0)
    predicted, predicted_now = np.asarray(predicted)[known], np.asarray(predicted_now)[known]
    truth, truth_now = np.asarray(truth)[known], np.asarray(truth_now)[known]
    if not known.any():
        return {'windows_changing': None, 'recall': None, 'precision': None,
                'false_alarms': None, 'timing_error_s': None, 'edit_distance': None}
    true_change = _first_change(truth, truth_now)
    said_change = _first_change(predicted, predicted_now)
    changes, said = true_change >= 0, said_change >= 0
    both = changes & said
    timing = np.abs(said_change[both] - true_change[both]) / rate_hz
    edits = [_edit_distance(_segments([pn, *p]), _segments([tn, *t]))
             for p, pn, t, tn in zip(predicted, predicted_now, truth, truth_now)]
    return {
        'windows_changing': round(float(changes.mean()), 4),
        'recall': round(float(both.sum() / changes.sum()), 4) if changes.any() else None,
        'precision': round(float(both.sum() / said.sum()), 4) if said.any() else None,
        'false_alarms': (round(float(said[~changes].mean()), 4) if not changes.all()
                         else None),
        'timing_error_s': round(float(np.median(timing)), 3) if both.any() else None,
        'edit_distance': round(float(np.mean(edits)), 4),
    }
