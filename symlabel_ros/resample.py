# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Resampling of timestamped joints of any rate to the internal 50 Hz.

Short holes (NaN joints, missing frames) are interpolated; a gap longer than
``max_gap`` seconds splits the sequence, since interpolating across it would invent
motion.
"""

from dataclasses import dataclass
from typing import List

import numpy as np

RATE_HZ = 50.0
DT = 1.0 / RATE_HZ


@dataclass
class Segment:
    """A gap-free stretch of joints [F, J, 3] on a regular grid starting at times[0]."""

    times: np.ndarray
    joints: np.ndarray


def fill_short_holes(times: np.ndarray, joints: np.ndarray, max_gap: float) -> np.ndarray:
    """
    Interpolate NaN joints over time where the hole is at most max_gap seconds.

    Holes that are longer, or at either end, stay NaN.
    """
    out = np.array(joints, dtype=float)
    flat = out.reshape(len(times), -1)
    for column in range(flat.shape[1]):
        values = flat[:, column]
        good = np.isfinite(values)
        if good.all() or good.sum() < 2:
            continue
        known_t = times[good]
        missing = np.flatnonzero(~good)
        after = np.searchsorted(known_t, times[missing])
        inside = (after > 0) & (after < len(known_t))
        missing, after = missing[inside], after[inside]
        span = known_t[after] - known_t[after - 1]
        missing = missing[span <= max_gap]
        values[missing] = np.interp(times[missing], known_t, values[good])
    return out


def resample(times, joints, rate: float = RATE_HZ, max_gap: float = 0.2,
             start: float = None) -> List[Segment]:
    """
    Resample [N, J, 3] joints stamped with times [N] onto a grid at ``rate``.

    Frames with a joint still missing after hole filling are dropped; consecutive
    frames further apart than max_gap start a new segment. The grid starts at
    ``start`` (default: the first stamp) and keeps its phase across segments.
    """
    times = np.asarray(times, dtype=float)
    joints = np.asarray(joints, dtype=float)
    if times.ndim != 1 or len(times) != len(joints):
        raise ValueError(f'need one stamp a frame: {times.shape} stamps, '
                         f'{joints.shape} joints')
    if np.any(np.diff(times) <= 0):
        raise ValueError('stamps must increase strictly')
    filled = fill_short_holes(times, joints, max_gap)
    complete = np.isfinite(filled).all(axis=(1, 2))
    times, filled = times[complete], filled[complete]
    origin = times[0] if start is None and len(times) else start
    segments = []
    breaks = np.flatnonzero(np.diff(times) > max_gap) + 1
    for t, x in zip(np.split(times, breaks), np.split(filled, breaks)):
        first = np.ceil((t[0] - origin) * rate - 1e-9)
        last = np.floor((t[-1] - origin) * rate + 1e-9)
        if last < first:
            continue
        grid = origin + np.arange(first, last + 1) / rate
        flat = x.reshape(len(t), -1)
        values = np.stack([np.interp(grid, t, flat[:, c]) for c in range(flat.shape[1])], -1)
        segments.append(Segment(grid, values.reshape((len(grid),) + x.shape[1:])))
    return segments
