# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""MPJPE, NPSS and label accuracy against values computed by hand."""

import numpy as np
import pytest

from symlabel_ros import metrics


def test_mpjpe_is_the_mean_over_joints_of_the_distance():
    truth = np.zeros((2, 3, 3))                      # 2 frames, 3 joints
    pred = truth.copy()
    pred[0, 0] = (3.0, 4.0, 0.0)                     # 5 m off
    pred[0, 1] = (0.0, 0.0, 1.0)                     # 1 m off
    pred[1, 2] = (0.0, 2.0, 0.0)                     # 2 m off
    np.testing.assert_allclose(metrics.mpjpe(pred, truth), [2.0, 2.0 / 3.0])


def test_mpjpe_keeps_leading_axes():
    rng = np.random.default_rng(0)
    pred, truth = rng.normal(size=(2, 4, 5, 17, 3))
    err = metrics.mpjpe(pred, truth, 'local')
    assert err.shape == (4, 5)
    np.testing.assert_allclose(err[1, 2], metrics.mpjpe(pred[1, 2:3], truth[1, 2:3],
                                                        'local')[0])


def test_local_removes_the_global_translation_only():
    rng = np.random.default_rng(1)
    truth = rng.normal(size=(6, 17, 3))
    shift = np.array([0.3, -0.4, 0.0])               # 0.5 m, every frame and joint
    pred = truth + shift
    np.testing.assert_allclose(metrics.mpjpe(pred, truth, 'world'), 0.5)
    np.testing.assert_allclose(metrics.mpjpe(pred, truth, 'local'), 0.0, atol=1e-12)
    # A pose error that moves the pelvis too: local compares the pelvis-relative poses.
    bent = truth.copy()
    bent[:, 0] += (0.0, 0.0, 0.17)                   # pelvis up by 17 cm
    local = metrics.mpjpe(bent, truth, 'local')
    np.testing.assert_allclose(local, 16 * 0.17 / 17)
    np.testing.assert_allclose(metrics.pelvis_relative(truth)[:, 0], 0.0)
    with pytest.raises(ValueError, match='unknown frame'):
        metrics.mpjpe(pred, truth, 'pelvis')
    with pytest.raises(ValueError, match='differ'):
        metrics.mpjpe(pred[:3], truth)


def test_npss_of_identical_signals_is_zero():
    rng = np.random.default_rng(2)
    truth = rng.normal(size=(3, 20, 17, 3))
    assert metrics.npss(truth, truth) == pytest.approx(0.0, abs=1e-12)
    # Only the normalised spectrum counts: a scaled copy has the same one.
    assert metrics.npss(2.5 * truth, truth) == pytest.approx(0.0, abs=1e-12)


def test_npss_of_a_known_shifted_spectrum():
    # truth [1, -1, 1, -1]: FFT [0, 0, 4, 0] -> power [0, 0, 16, 0] -> cdf [0, 0, 1, 1]
    # pred  [1, 0, -1, 0]:  FFT [0, 2, 0, 2] -> power [0, 4, 0, 4]  -> cdf [0, .5, .5, 1]
    # EMD = 0 + .5 + .5 + 0 = 1.
    truth = np.array([1.0, -1.0, 1.0, -1.0])[None, :, None]
    pred = np.array([1.0, 0.0, -1.0, 0.0])[None, :, None]
    assert metrics.npss(pred, truth) == pytest.approx(1.0)
    # A second dimension, matched exactly (EMD 0) but with power 64 against 16:
    # the power-weighted mean is (16 * 1 + 64 * 0) / 80 = 0.2.
    truth2 = np.concatenate([truth, np.full((1, 4, 1), 2.0)], axis=2)
    pred2 = np.concatenate([pred, np.full((1, 4, 1), 3.0)], axis=2)
    assert metrics.npss(pred2, truth2) == pytest.approx(0.2)


def test_npss_weights_dimensions_by_ground_truth_power_only():
    # A silent true dimension (the pelvis of local joints) has weight 0.
    truth = np.zeros((1, 4, 2))
    truth[0, :, 0] = (1.0, -1.0, 1.0, -1.0)
    pred = np.zeros((1, 4, 2))
    pred[0, :, 0] = (1.0, 0.0, -1.0, 0.0)
    pred[0, :, 1] = (5.0, 1.0, 2.0, 3.0)
    assert metrics.npss(pred, truth) == pytest.approx(1.0)
    # A silent prediction against power: cdf 0 everywhere, EMD = sum of the true cdf.
    assert metrics.npss(np.zeros_like(truth), truth) == pytest.approx(2.0)
    with pytest.raises(ValueError, match='some power'):
        metrics.npss(truth, np.zeros_like(truth))


def test_label_accuracy_skips_unknown_frames():
    assert metrics.label_accuracy([1, 2, 3, 4], [1, 2, 0, -1]) == pytest.approx(2 / 3)
    assert np.isnan(metrics.label_accuracy([1, 2], [-1, -1]))
    with pytest.raises(ValueError):
        metrics.label_accuracy([1, 2], [1])


def test_label_transitions_score_announced_changes():
    now = np.array([0, 0, 0, 1])
    truth = np.array([[0, 0, 2, 2], [0, 0, 0, 0], [0, 1, 1, 1], [1, 1, 1, 1]])
    # Window 0: change announced one frame late; 1: a false alarm; 2: missed; 3: right.
    predicted = np.array([[0, 0, 0, 2], [0, 3, 3, 3], [0, 0, 0, 0], [1, 1, 1, 1]])
    out = metrics.label_transitions(predicted, now, truth, now, rate_hz=50.0)
    assert out['windows_changing'] == 0.5
    assert out['recall'] == 0.5 and out['precision'] == 0.5
    assert out['false_alarms'] == 0.5     # window 1 of the two that stay (1 and 3)
    assert out['timing_error_s'] == 0.02
    # Edit distances of collapsed sequences: 0, 1 ([0] vs [0, 3]), 1, 0.
    assert out['edit_distance'] == 0.5


def test_label_transitions_without_any_change():
    same = np.zeros((3, 5), dtype=int)
    out = metrics.label_transitions(same, same[:, 0], same, same[:, 0], rate_hz=50.0)
    assert out['windows_changing'] == 0.0
    assert out['recall'] is None and out['precision'] is None
    assert out['false_alarms'] == 0.0
    assert out['edit_distance'] == 0.0


def test_horizon_index_is_the_frame_at_the_horizon():
    assert [metrics.horizon_index(h) for h in metrics.HORIZONS_MS] == \
        [3, 7, 15, 19, 27, 49]
    assert metrics.horizon_index(4000) == 199
