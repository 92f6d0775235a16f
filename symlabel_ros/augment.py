# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Transforms of motion windows that real users bring and CMU does not hold.

Other bodies (overall scale, bone lengths, the joint placement of other trackers and
rigs), other frames (floor height, position, heading, a small tilt), tracker noise,
other input rates, and people standing idle. Training draws them at random
(``augment_windows``); the robustness protocol of ``symlabel_eval`` applies each one
alone to the CMU test split (``symlabel_ros.evaluation.robustness``).

Every function takes world windows [N, F, 17, 3] (metres, z up) and returns new ones.
"""

import numpy as np

from symlabel_ros import body
from symlabel_ros.model_frame import ModelFrame
from symlabel_ros.resample import RATE_HZ, resample
from symlabel_ros.skeleton import BONES, JOINT_INDEX

# Joints whose placement differs most between trackers and rigs (hip, shoulder, spine,
# neck and head points); limbs differ mainly in length (``scale_bones``).
PLACED_JOINTS = tuple(JOINT_INDEX[n] for n in ('r_hip', 'l_hip', 'spine', 'thorax', 'neck',
                                               'head', 'l_shoulder', 'r_shoulder'))


def anchor(windows: np.ndarray, frame: int) -> np.ndarray:
    """Points [N, 3] to scale and turn about: under the pelvis of ``frame``, on the floor."""
    point = windows[:, frame, JOINT_INDEX['pelvis']].copy()
    point[:, 2] = body.floor_height(windows[:, :frame + 1])
    return point


def scale_body(windows: np.ndarray, factor, about: np.ndarray) -> np.ndarray:
    """Scale whole windows (bodies and paths) by ``factor`` [N] about points [N, 3]."""
    factor = np.broadcast_to(np.asarray(factor, dtype=float), (len(windows),))
    about = about[:, None, None]
    return about + factor[:, None, None, None] * (windows - about)


def scale_bones(windows: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """Scale each bone by ``factors`` [N, 16]: bone directions and pelvis path kept."""
    lengths = body.person_bones(windows) * factors
    return body.with_bones(windows, lengths[:, None])


def offset_joints(windows: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """
    Move joints by offsets [N, 17, 3] fixed in each frame's heading-aligned torso frame.

    This is how another tracker or rig places its hip, shoulder or head points: the
    same body, the points a few centimetres elsewhere on it.
    """
    n, f = windows.shape[:2]
    frame = ModelFrame.from_pose(windows.reshape(n * f, 17, 3))
    turned = frame.to_world(np.repeat(offsets, f, axis=0)) - frame.origin[:, None]
    return windows + turned.reshape(windows.shape)


def jitter(windows: np.ndarray, sigma, rng: np.random.Generator) -> np.ndarray:
    """Add white noise of standard deviation ``sigma`` [N] (m) to every coordinate."""
    sigma = np.broadcast_to(np.asarray(sigma, dtype=float), (len(windows),))
    return windows + rng.normal(size=windows.shape) * sigma[:, None, None, None]


def drift(windows: np.ndarray, sigma_m: float, tau_s: float,
          rng: np.random.Generator) -> np.ndarray:
    """
    Add slowly varying tracker error of ``sigma_m`` (m) per coordinate, smooth over ``tau_s``.

    Each coordinate of each joint wanders as white noise through two first-order low-pass
    filters of time constant ``tau_s``, as the temporal filters of markerless trackers
    leave their error: smooth from frame to frame, so that it hardly bends a joint's path
    (where ``body.tracker_noise`` looks), yet centimetres over a second.
    """
    keep = np.exp(-1.0 / (tau_s * RATE_HZ))
    settle = int(np.ceil(10 * tau_s * RATE_HZ))        # start the filters in their steady state
    white = rng.normal(size=(windows.shape[0], settle + windows.shape[1]) + windows.shape[2:])
    for _ in range(2):
        for i in range(1, white.shape[1]):
            white[:, i] = keep * white[:, i - 1] + (1.0 - keep) * white[:, i]
    steady_sd = np.sqrt((1.0 - keep) ** 4 * (1.0 + keep ** 2) / (1.0 - keep ** 2) ** 3)
    return windows + sigma_m / steady_sd * white[:, settle:]


def start_moving(windows: np.ndarray, observed: int, moving_s: float) -> np.ndarray:
    """
    People who stood still until ``moving_s`` before the last observed frame, then moved.

    Each window's first pose is held, and its own motion from the first frame on starts
    ``moving_s`` before now: a sudden start, the hardest case for a stillness test.
    """
    start = observed - int(round(moving_s * RATE_HZ))
    out = np.repeat(windows[:, :1], windows.shape[1], axis=1)
    out[:, start:] = windows[:, :windows.shape[1] - start]
    return out


def turn_about_z(points: np.ndarray, yaw: float, shift=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Turn points [..., 3] by ``yaw`` (rad) about the z axis through the origin, then shift."""
    c, s = np.cos(yaw), np.sin(yaw)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.asarray(points) @ turn.T + np.asarray(shift, dtype=float)


def rotate(windows: np.ndarray, axes: np.ndarray, angles: np.ndarray,
           about: np.ndarray) -> np.ndarray:
    """Turn windows by ``angles`` [N] (rad) about unit ``axes`` [N, 3] through ``about``."""
    k = axes / np.linalg.norm(axes, axis=-1, keepdims=True)
    cross = np.zeros((len(k), 3, 3))
    cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    cross -= cross.transpose(0, 2, 1)
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    rot = np.eye(3) + s * cross + (1 - c) * cross @ cross       # Rodrigues
    shifted = (windows - about[:, None, None]).reshape(len(windows), -1, 3)
    return (shifted @ rot.transpose(0, 2, 1)).reshape(windows.shape) + about[:, None, None]


def tilt(windows: np.ndarray, degrees, rng: np.random.Generator,
         about: np.ndarray) -> np.ndarray:
    """Tilt windows by ``degrees`` [N] about a random horizontal axis (a tilted sensor)."""
    heading = rng.uniform(-np.pi, np.pi, len(windows))
    axes = np.stack([np.cos(heading), np.sin(heading), np.zeros_like(heading)], -1)
    angles = np.radians(np.broadcast_to(np.asarray(degrees, dtype=float), (len(windows),)))
    return rotate(windows, axes, angles, about)


def hold_still(windows: np.ndarray, frame: int, sway_m: float,
               rng: np.random.Generator) -> np.ndarray:
    """
    People standing idle: the pose of ``frame`` held over each window, swaying slowly.

    The sway is a smooth random drift of the whole body (a few millimetres over seconds),
    which is how a person standing still moves.
    """
    n, f = windows.shape[:2]
    held = np.repeat(windows[:, frame:frame + 1], f, axis=1)
    times = np.arange(f) / RATE_HZ
    periods = rng.uniform(2.0, 6.0, (n, 1, 3))
    phases = rng.uniform(0, 2 * np.pi, (n, 1, 3))
    drift = sway_m * np.sin(2 * np.pi * times[None, :, None] / periods + phases)
    drift[..., 2] *= 0.2                   # people sway sideways more than up and down
    return held + drift[:, :, None, :]


def resampled_input(windows: np.ndarray, observed: int, rate_hz: float,
                    stamp_jitter_s: float, rng: np.random.Generator,
                    drop_share: float = 0.0) -> np.ndarray:
    """
    Observed frames as a tracker at ``rate_hz`` with jittered stamps would deliver them.

    The motion is sampled at the tracker's stamps, each frame but the last lost with
    probability ``drop_share``, then resampled back to 50 Hz by timestamp interpolation
    as the node does; the last observed frame stays at its time.
    """
    out = windows.copy()
    times = np.arange(observed) / RATE_HZ
    for i, window in enumerate(windows):
        stamps = np.arange(times[-1], -1.0 / rate_hz, -1.0 / rate_hz)[::-1]
        stamps[:-1] += rng.uniform(-stamp_jitter_s, stamp_jitter_s, len(stamps) - 1)
        if drop_share > 0:
            stamps = stamps[np.append(rng.random(len(stamps) - 1) >= drop_share, True)]
        stamps = np.unique(np.clip(stamps, 0.0, times[-1]))
        flat = window[:observed].reshape(observed, -1)
        sampled = np.stack([np.interp(stamps, times, flat[:, d])
                            for d in range(flat.shape[1])], -1)
        segment = resample(stamps, sampled.reshape(-1, 17, 3), RATE_HZ, max_gap=np.inf,
                           start=0.0)[-1]
        got = segment.joints[-observed:]
        out[i, observed - len(got):observed] = got
    return out


def augment_windows(windows: np.ndarray, observed: int, cfg, rng: np.random.Generator):
    """
    Random body, frame and stillness changes of training windows [N, F, 17, 3].

    Returns (clean, still): the changed windows and a mask [N] of those turned into
    idle people. ``cfg`` is a ``training.TrainConfig`` (its augmentation fields).
    """
    n = len(windows)
    about = anchor(windows, observed - 1)
    still = rng.random(n) < cfg.idle_share
    if still.any():
        windows = windows.copy()
        frames = rng.integers(0, windows.shape[1], still.sum())
        windows[still] = np.concatenate([
            hold_still(windows[i:i + 1], k, cfg.idle_sway_m, rng)
            for i, k in zip(np.flatnonzero(still), frames)])
    factors = 1.0 + rng.uniform(-cfg.bone_scale, cfg.bone_scale, (n, len(BONES)))
    windows = scale_bones(windows, factors)
    if cfg.joint_offset_m > 0:
        windows = misplace(windows, cfg.joint_offset_m, rng)
    low, high = cfg.body_scale_range
    windows = scale_body(windows, rng.uniform(low, high, n), about)
    if cfg.tilt_max_deg > 0:
        windows = tilt(windows, rng.uniform(0, cfg.tilt_max_deg, n), rng, about)
    return windows, still


def noisy_history(windows: np.ndarray, observed: int, cfg,
                  rng: np.random.Generator) -> np.ndarray:
    """Tracker jitter on the observed frames of a share of the windows (the input only)."""
    sigma = np.where(rng.random(len(windows)) < cfg.jitter_share,
                     rng.uniform(0, cfg.jitter_max_m, len(windows)), 0.0)
    return jitter_observed(windows, observed, sigma, rng)


def jitter_observed(windows: np.ndarray, observed: int, sigma_m,
                    rng: np.random.Generator) -> np.ndarray:
    """Tracker jitter (``sigma_m``: scalar or one per window) on the first observed frames."""
    out = windows.copy()
    out[:, :observed] = jitter(windows[:, :observed], sigma_m, rng)
    return out


def misplace(windows: np.ndarray, sigma_m: float, rng: np.random.Generator) -> np.ndarray:
    """Move the PLACED_JOINTS of each window as another tracker or rig places them."""
    offsets = np.zeros((len(windows), 17, 3))
    offsets[:, PLACED_JOINTS] = rng.normal(size=(len(windows), len(PLACED_JOINTS), 3)) * sigma_m
    return offset_joints(windows, offsets)
