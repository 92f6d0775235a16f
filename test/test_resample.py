# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Resampling to 50 Hz: known signals at several rates, holes and gaps."""

import numpy as np
import pytest

from symlabel_ros.resample import fill_short_holes, resample


def _signal(t):
    """Return a smooth known motion: every coordinate a different slow sine."""
    phase = np.arange(17 * 3).reshape(17, 3) * 0.1
    return np.sin(2 * np.pi * 0.5 * t[:, None, None] + phase)


@pytest.mark.parametrize('rate', [30.0, 120.0])
def test_regular_rates_resample_to_50hz(rate):
    t = np.arange(0, 3, 1 / rate)
    (segment,) = resample(t, _signal(t))
    assert np.allclose(np.diff(segment.times), 0.02)
    assert segment.times[0] == 0.0 and segment.times[-1] <= t[-1]
    # Linear interpolation of a 0.5 Hz sine sampled at >= 30 Hz is within 3 mm per metre.
    assert np.abs(segment.joints - _signal(segment.times)).max() < 3e-3


def test_irregular_stamps():
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.01, 0.05, 200))
    (segment,) = resample(t, _signal(t))
    assert np.allclose(np.diff(segment.times), 0.02)
    assert np.abs(segment.joints - _signal(segment.times)).max() < 5e-3


def test_short_nan_holes_are_interpolated():
    t = np.arange(0, 1, 1 / 30)
    x = _signal(t)
    x[10:13, 5] = np.nan
    filled = fill_short_holes(t, x, max_gap=0.2)
    assert np.isfinite(filled).all()
    # Linear interpolation over a 0.13 s span of a 0.5 Hz sine: error under 2.5 cm.
    assert np.abs(filled - _signal(t)).max() < 0.025
    assert np.array_equal(filled[:10], x[:10])


def test_long_gap_splits_and_long_hole_drops_frames():
    t = np.concatenate([np.arange(0, 1, 0.02), np.arange(3, 4, 0.02)])
    segments = resample(t, _signal(t), max_gap=0.2)
    assert len(segments) == 2
    assert segments[1].times[0] == pytest.approx(3.0)
    t = np.arange(0, 2, 0.02)
    x = _signal(t)
    x[20:40, 0] = np.nan  # 0.4 s hole: too long to invent, the frames are dropped
    segments = resample(t, x, max_gap=0.2)
    assert len(segments) == 2 and all(np.isfinite(s.joints).all() for s in segments)


def test_stamps_must_increase():
    with pytest.raises(ValueError, match='increase'):
        resample([0.0, 0.1, 0.05], np.zeros((3, 17, 3)))
