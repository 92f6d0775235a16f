# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Kinematic labels: readable fine-grained labels from the canonical skeleton by rules."""

from typing import Dict, List, Tuple

import numpy as np

from symlabel_ros.resample import RATE_HZ
from symlabel_ros.skeleton import JOINT_INDEX


KINEMATIC_LABELS = (
    'standing', 'walking', 'steps', 'running', 'jumping', 'squatting', 'leaning down',
    'kneeling', 'sitting', 'sitting down', 'standing up', 'turning', 'gesturing',
)
KINEMATIC_INDEX = {name: i for i, name in enumerate(KINEMATIC_LABELS)}
# The kinematic labels with the gait phase: walking and running split by the foot ahead
# (along the heading), which swaps every step. A label that says when the legs move
# next, where 'walking' alone says nothing of the next half second.
GAITS = ('walking', 'running')
FEET = ('left foot ahead', 'right foot ahead')
# And with the manner of a jump besides: whether its flight carries the body along (a
# broad jump travels a metre, a hop in place a few centimetres; one label for both).
JUMPS = ('in place', 'travelling')
_GAIT_SPLITS = {name: FEET for name in GAITS}
_GAIT_JUMP_SPLITS = {**_GAIT_SPLITS, 'jumping': JUMPS}


def _split_names(splits: Dict[str, Tuple[str, ...]]) -> Tuple[str, ...]:
    return tuple(label for name in KINEMATIC_LABELS
                 for label in ([f'{name}, {part}' for part in splits[name]]
                               if name in splits else [name]))


def _first_ids(splits: Dict[str, Tuple[str, ...]], names: Tuple[str, ...]) -> np.ndarray:
    """Each kinematic label's id among the split labels (a split label: its first part's)."""
    return np.array([names.index(f'{name}, {splits[name][0]}' if name in splits else name)
                     for name in KINEMATIC_LABELS])


GAIT_LABELS = _split_names(_GAIT_SPLITS)
GAIT_JUMP_LABELS = _split_names(_GAIT_JUMP_SPLITS)
_GAIT_ID = _first_ids(_GAIT_SPLITS, GAIT_LABELS)
_GAIT_JUMP_ID = _first_ids(_GAIT_JUMP_SPLITS, GAIT_JUMP_LABELS)

_J = JOINT_INDEX
_PELVIS, _THORAX = _J['pelvis'], _J['thorax']
_HIPS = (_J['r_hip'], _J['l_hip'])
_KNEES = (_J['r_knee'], _J['l_knee'])
_ANKLES = (_J['r_ankle'], _J['l_ankle'])
_SHOULDERS = (_J['r_shoulder'], _J['l_shoulder'])
_WRISTS = (_J['r_wrist'], _J['l_wrist'])

# Thresholds of the kinematic rules. Lengths are in units of the leg length L (thigh +
# shin, so that any body size works), heights are above the floor estimate, speeds in
# m/s, windows in seconds (all windows are centred on the frame they label).
THRESHOLDS = {
    'floor_window_s': 1.0,        # floor = lowest ankle within +-0.5 s
    'leg_window_s': 2.0,          # L = median thigh + shin within +-1 s
    'speed_window_s': 0.6,        # net horizontal speed of the hip centre over 0.6 s
    'vertical_window_s': 0.3,     # vertical hip velocity over 0.3 s
    'heading_window_s': 0.5,      # heading change rate over 0.5 s
    'pose_smooth_s': 0.2,         # moving average of heights, angles and pitch
    'walk_speed': 0.5,            # m/s, net speed at or above (with steps): walking
    'walk_step_window_s': 1.0,    # walking needs a stepping ankle within +-0.5 s
    'run_speed': 2.0,             # m/s, at or above: running
    'run_flight_speed': 1.3,      # m/s, at or above with a flight phase nearby: running
    'flight_height': 0.12,        # L, both ankles at least this high: airborne
    'flight_min_s': 0.06,         # airborne this long (3 frames) makes a flight phase
    'jump_hip_height': 1.12,      # L, hip centre this high above the floor: airborne
    'jump_vertical_speed': 0.6,   # m/s, |vertical hip velocity| a jump reaches
    'jump_before_s': 0.5,         # jumping starts this long before the flight
    'jump_after_s': 0.3,          # and ends this long after it (crouch and landing)
    'jump_posture_max_s': 1.0,    # a crouch / recovery up to this long touching a jump: jumping
    'jump_travel': 0.35,          # L, horizontal hip travel over a flight from: travelling
    'run_flight_window_s': 0.8,   # a flight phase within +-0.4 s supports running
    'kneel_knee_height': 0.18,    # L, a knee this close to the floor: kneeling
    'low_hip_height': 0.75,       # L, hip centre below: a low posture
    'floor_sit_hip_height': 0.2,  # L, hip centre below: sitting (on the floor)
    'sit_back_offset': 0.3,       # L, hip centre behind the ankles by more: sitting
    'transition_hip_height': 0.88,  # L, below and moving vertically: a transition
    'transition_speed': 0.25,     # m/s, vertical hip speed of sitting down / standing up
    'transition_knee_deg': 20.0,  # deg, knee flexion (0 = straight) a transition needs
    'lean_pitch_deg': 40.0,       # torso pitch (pelvis->thorax vs vertical) above: lean
    'turn_rate_deg': 60.0,        # deg/s heading change above (when not walking): turn
    'step_ankle_speed': 0.8,      # m/s, a lifted ankle this fast within +-0.3 s: steps
    'step_lift': 0.04,            # L, an ankle this high above the floor is lifted
    'step_window_s': 0.6,         # steps: within +-0.3 s of a stepping ankle
    'gesture_wrist_speed': 0.6,   # m/s, wrist speed relative to the thorax: gesturing
    'gesture_window_s': 0.6,      # moving average of the wrist speed
    'gesture_raise': 0.1,         # L, a wrist this far above its shoulder: gesturing
    'mode_window_s': 0.3,         # final mode filter (15 frames)
    'min_segment_s': 0.2,         # segments shorter than this join a neighbour
    'feet_smooth_s': 0.1,         # moving average of which foot is ahead (gait labels)
}


def _frames(seconds: float) -> int:
    return max(1, int(round(seconds * RATE_HZ)))


def _half(seconds: float) -> int:
    return max(1, int(round(seconds * RATE_HZ / 2.0)))


def _moving_average(x: np.ndarray, half: int) -> np.ndarray:
    """Centred moving average over 2*half+1 frames along axis 0, edges repeated."""
    if half <= 0 or len(x) == 0:
        return x
    pad = np.concatenate([np.repeat(x[:1], half, 0), x, np.repeat(x[-1:], half, 0)])
    csum = np.cumsum(pad, axis=0)
    csum = np.concatenate([np.zeros_like(csum[:1]), csum])
    width = 2 * half + 1
    return (csum[width:] - csum[:-width]) / width


def _rolling(x: np.ndarray, half: int, func) -> np.ndarray:
    """Centred rolling reduction (min, max, median) of a 1-D array, edges repeated."""
    pad = np.concatenate([np.repeat(x[:1], half), x, np.repeat(x[-1:], half)])
    windows = np.lib.stride_tricks.sliding_window_view(pad, 2 * half + 1)
    return func(windows, axis=-1)


def _rate(x: np.ndarray, half: int) -> np.ndarray:
    """Centred difference (x[t+h] - x[t-h]) / (2h dt), indices clipped at the edges."""
    n = len(x)
    idx = np.arange(n)
    hi, lo = np.minimum(idx + half, n - 1), np.maximum(idx - half, 0)
    span = np.maximum(hi - lo, 1)[(...,) + (None,) * (x.ndim - 1)]
    return (x[hi] - x[lo]) * RATE_HZ / span


def _dilate_span(mask: np.ndarray, before: int, after: int) -> np.ndarray:
    """Dilate ``mask``: true where it is true up to ``before`` later or ``after`` earlier."""
    m = mask.astype(np.int8)
    pad = np.concatenate([np.zeros(after, np.int8), m, np.zeros(before, np.int8)])
    windows = np.lib.stride_tricks.sliding_window_view(pad, before + after + 1)
    return windows.max(axis=-1).astype(bool)


def _dilate(mask: np.ndarray, half: int) -> np.ndarray:
    return _rolling(mask.astype(np.int8), half, np.max).astype(bool)


def _erode(mask: np.ndarray, half: int) -> np.ndarray:
    return _rolling(mask.astype(np.int8), half, np.min).astype(bool)


def kinematic_features(joints: np.ndarray) -> Dict[str, np.ndarray]:
    """Per-frame features [F] the kinematic rules use (see ``kinematic_labels``)."""
    j = np.asarray(joints, dtype=float)
    if j.ndim != 3 or j.shape[1:] != (17, 3):
        raise ValueError(f'expected joints [F, 17, 3], got shape {j.shape}')
    t = THRESHOLDS
    smooth = _half(t['pose_smooth_s'])
    hip = 0.5 * (j[:, _HIPS[0]] + j[:, _HIPS[1]])
    thigh = np.linalg.norm(j[:, _HIPS, :] - j[:, _KNEES, :], axis=-1)
    shin = np.linalg.norm(j[:, _KNEES, :] - j[:, _ANKLES, :], axis=-1)
    leg = _rolling((thigh + shin).mean(axis=1), _half(t['leg_window_s']), np.median)
    leg = np.maximum(leg, 1e-3)
    ankle_z = j[:, _ANKLES, 2]
    floor = _rolling(ankle_z.min(axis=1), _half(t['floor_window_s']), np.min)

    hip_height = _moving_average((hip[:, 2] - floor) / leg, smooth)
    ankle_height = _moving_average((ankle_z - floor[:, None]) / leg[:, None], 1)
    knee_height = _moving_average(
        ((j[:, _KNEES, 2] - floor[:, None]) / leg[:, None]).min(axis=1), smooth)

    speed = np.linalg.norm(_rate(hip[:, :2], _half(t['speed_window_s'])), axis=-1)
    vertical = _rate(hip[:, 2], _half(t['vertical_window_s']))

    left = (j[:, _HIPS[1]] - j[:, _HIPS[0]] + j[:, _SHOULDERS[1]] - j[:, _SHOULDERS[0]])
    yaw = np.unwrap(np.arctan2(-left[:, 0], left[:, 1]))
    turn_rate = np.degrees(np.abs(_rate(yaw, _half(t['heading_window_s']))))
    facing = np.stack([np.cos(yaw), np.sin(yaw)], axis=-1)
    # How far the left ankle is ahead of the right along the heading, in L.
    left_ahead = _moving_average(np.sum(
        (j[:, _ANKLES[1], :2] - j[:, _ANKLES[0], :2]) * facing, axis=-1) / leg,
        _half(t['feet_smooth_s']))

    torso = j[:, _THORAX] - j[:, _PELVIS]
    pitch = np.degrees(np.arccos(np.clip(
        torso[:, 2] / np.maximum(np.linalg.norm(torso, axis=-1), 1e-9), -1.0, 1.0)))
    pitch = _moving_average(pitch, smooth)

    ankle_mid = j[:, _ANKLES, :2].mean(axis=1)
    back_offset = _moving_average(
        -np.sum((hip[:, :2] - ankle_mid) * facing, axis=-1) / leg, smooth)

    a = j[:, _HIPS] - j[:, _KNEES]
    b = j[:, _ANKLES] - j[:, _KNEES]
    cos_knee = np.sum(a * b, -1) / np.maximum(
        np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1), 1e-9)
    knee_flexion = _moving_average(
        180.0 - np.degrees(np.arccos(np.clip(cos_knee, -1.0, 1.0))), smooth).max(axis=1)

    # Horizontal speed of each ankle that is lifted off the floor (0 when on it).
    ankle_speed = np.linalg.norm(_rate(j[:, _ANKLES, :2], 2), axis=-1)
    lifted = ankle_height > t['step_lift']
    ankle_speed = np.where(lifted, ankle_speed, 0.0).max(axis=1)
    wrist_rel = j[:, _WRISTS] - j[:, _THORAX][:, None]
    wrist_speed = _moving_average(
        np.linalg.norm(_rate(wrist_rel, 2), axis=-1).max(axis=1),
        _half(t['gesture_window_s']))
    raise_height = ((j[:, _WRISTS, 2] - j[:, _SHOULDERS, 2]) / leg[:, None]).max(axis=1)

    return {
        'leg': leg, 'floor': floor, 'hip_xy': hip[:, :2], 'hip_height': hip_height,
        'ankle_height_r': ankle_height[:, 0], 'ankle_height_l': ankle_height[:, 1],
        'knee_height': knee_height, 'speed': speed, 'vertical': vertical,
        'turn_rate': turn_rate, 'pitch': pitch, 'back_offset': back_offset,
        'knee_flexion': knee_flexion, 'ankle_speed': ankle_speed,
        'wrist_speed': wrist_speed, 'raise_height': raise_height, 'left_ahead': left_ahead,
    }


def _flights(f: Dict[str, np.ndarray]) -> Tuple[np.ndarray, np.ndarray]:
    """Flight phases [F] and fast vertical hip motion nearby [F] (take-off or landing)."""
    t = THRESHOLDS
    airborne = ((np.minimum(f['ankle_height_r'], f['ankle_height_l']) > t['flight_height'])
                | (f['hip_height'] > t['jump_hip_height']))
    # A flight phase: airborne for at least flight_min_s (opening removes 1-2 frame blips).
    k = max(0, _frames(t['flight_min_s']) // 2)
    flight = _dilate(_erode(airborne, k), k) if k else airborne
    lift = _dilate(np.abs(f['vertical']) > t['jump_vertical_speed'],
                   _half(t['jump_before_s']))
    return flight, lift


def _raw_kinematic(f: Dict[str, np.ndarray], flights: Tuple[np.ndarray, np.ndarray]
                   ) -> np.ndarray:
    t = THRESHOLDS
    n = len(f['speed'])
    # A jump: a flight phase with a fast vertical hip motion (take-off or landing) near;
    # other flight phases (running has little vertical hip motion) support running.
    flight, lift = flights
    speed = f['speed']
    run_flight = _dilate(flight & ~lift, _half(t['run_flight_window_s']))
    running = (speed >= t['run_speed']) | (run_flight & (speed >= t['run_flight_speed']))
    jumping = _dilate_span(flight & lift, _frames(t['jump_before_s']),
                           _frames(t['jump_after_s'])) & ~running
    stepping = f['ankle_speed'] > t['step_ankle_speed']
    walking = (speed >= t['walk_speed']) & _dilate(stepping, _half(t['walk_step_window_s']))
    low = f['hip_height'] < t['low_hip_height']
    sitting = (f['hip_height'] < t['floor_sit_hip_height']) | (
        f['back_offset'] > t['sit_back_offset'])
    transition = ((f['hip_height'] < t['transition_hip_height'])
                  & (f['knee_flexion'] > t['transition_knee_deg']) & ~walking)
    feet_moving = _dilate(stepping, _half(t['step_window_s']))
    gesture = (f['wrist_speed'] > t['gesture_wrist_speed']) | (
        f['raise_height'] > t['gesture_raise'])

    labels = np.full(n, KINEMATIC_INDEX['standing'], dtype=np.int64)
    # Rules from the lowest precedence to the highest; later ones overwrite.
    rules: List[Tuple[str, np.ndarray]] = [
        ('gesturing', gesture),
        ('steps', feet_moving),
        ('turning', f['turn_rate'] > t['turn_rate_deg']),
        ('walking', walking),
        ('leaning down', (f['pitch'] > t['lean_pitch_deg']) & ~low & ~walking),
        ('squatting', low & ~sitting),
        ('sitting', low & sitting),
        ('sitting down', transition & (f['vertical'] < -t['transition_speed'])),
        ('standing up', transition & (f['vertical'] > t['transition_speed'])),
        ('kneeling', (f['knee_height'] < t['kneel_knee_height'])
         & (f['hip_height'] >= t['floor_sit_hip_height'])),
        ('running', running),
        ('jumping', jumping),
    ]
    for name, mask in rules:
        labels[mask] = KINEMATIC_INDEX[name]
    return labels


# The postures a jump passes through: the crouch before the take-off (the hip going down,
# low, the torso pitched forward) and the recovery after the landing (the hip going up).
_JUMP_POSTURES = [KINEMATIC_INDEX[name] for name in
                  ('sitting down', 'standing up', 'squatting', 'leaning down')]


def _jump_postures(labels: np.ndarray) -> np.ndarray:
    """Label jumping each posture stretch (at most ``jump_posture_max_s``) touching a jump."""
    jumping = KINEMATIC_INDEX['jumping']
    posture = np.isin(labels, _JUMP_POSTURES)
    longest = _frames(THRESHOLDS['jump_posture_max_s'])
    out = labels.copy()
    for start, end in zip(*segment_bounds(posture)):
        touches = ((start > 0 and labels[start - 1] == jumping)
                   or (end < len(labels) and labels[end] == jumping))
        if posture[start] and end - start <= longest and touches:
            out[start:end] = jumping
    return out


def mode_filter(labels: np.ndarray, half: int, num_labels: int) -> np.ndarray:
    """Centred mode filter over 2*half+1 frames; ties keep the frame's own label."""
    labels = np.asarray(labels, dtype=np.int64)
    if len(labels) == 0 or half <= 0:
        return labels
    onehot = np.zeros((len(labels), num_labels))
    onehot[np.arange(len(labels)), labels] = 1.0
    counts = _moving_average(onehot, half) * (2 * half + 1)
    counts[np.arange(len(labels)), labels] += 0.5
    return counts.argmax(axis=1)


def segment_bounds(labels: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of each run of equal labels."""
    starts = np.flatnonzero(np.r_[True, labels[1:] != labels[:-1]])
    ends = np.r_[starts[1:], len(labels)]
    return starts, ends


def merge_short_segments(labels: np.ndarray, min_frames: int, passes: int = 2) -> np.ndarray:
    """
    Give segments shorter than ``min_frames`` the label of their longer neighbour.

    A fixed number of passes, so the result at a frame depends on a bounded window.
    """
    out = np.asarray(labels, dtype=np.int64).copy()
    for _ in range(passes):
        starts, ends = segment_bounds(out)
        if len(starts) < 2:
            break
        lengths = ends - starts
        values = out[starts]
        new = values.copy()
        for i in np.flatnonzero(lengths < min_frames):
            prev_len = lengths[i - 1] if i > 0 else -1
            next_len = lengths[i + 1] if i + 1 < len(starts) else -1
            new[i] = values[i - 1] if prev_len >= next_len else values[i + 1]
        out = np.repeat(new, lengths)
    return out


def kinematic_labels(joints: np.ndarray) -> np.ndarray:
    """
    Frame-wise label ids [F] (into ``KINEMATIC_LABELS``) of 50 Hz joints [F, 17, 3].

    Joints are canonical, metres, z up (REP 103); the floor may sit at any height and
    the person may be of any size. Every window is centred and bounded: a frame's
    label depends only on frames within 3.5 s of it (feature and rule windows 1.6 s,
    mode filter 0.15 s, segment merging 2 x 0.4 s, a jump's postures 1 s), so online a
    label is final once 3.5 s of later frames have arrived.

    Features (L = leg length = thigh + shin, median within +-1 s; floor = lowest ankle
    within +-0.5 s; hip = the mid-hip point; heights are above the floor, in L; poses
    smoothed over 0.2 s): hip height; net horizontal hip speed over 0.6 s; vertical hip
    velocity over 0.3 s; heading change rate over 0.5 s (hips + shoulders); torso pitch
    (pelvis -> thorax vs vertical); how far the hip is behind the ankles along the
    heading; lowest knee height; largest knee flexion (0 deg = straight); ankle heights
    and horizontal speeds; wrist speed relative to the thorax.

    Rules, highest precedence first:

    - jumping: a flight phase (both ankles > 0.12 L above the floor, or the hip
      > 1.12 L, for >= 3 frames) with a vertical hip speed > 0.6 m/s within +-0.25 s,
      from 0.5 s before it (the crouch) to 0.3 s after it (the landing), not running;
      after the smoothing below, a stretch of sitting down, standing up, squatting or
      leaning down of at most 1 s that touches a jump joins it (a deep crouch before
      the take-off, the rise after the landing);
    - running: speed >= 2.0 m/s, or >= 1.3 m/s with a flight phase without fast
      vertical hip motion within +-0.4 s;
    - kneeling: a knee < 0.18 L above the floor and the hip >= 0.2 L;
    - standing up / sitting down: hip < 0.88 L, knee flexion > 20 deg, not walking,
      and vertical hip velocity > +0.25 m/s / < -0.25 m/s;
    - sitting: hip < 0.75 L and (hip < 0.2 L, on the floor, or hip > 0.3 L behind
      the ankles, on a seat);
    - squatting: hip < 0.75 L otherwise;
    - leaning down: torso pitch > 40 deg, hip >= 0.75 L, not walking;
    - walking: speed >= 0.5 m/s and a stepping ankle (see steps) within +-0.5 s;
    - turning: heading changes faster than 60 deg/s;
    - steps: a lifted ankle (> 0.04 L above the floor) moves horizontally faster than
      0.8 m/s within +-0.3 s;
    - gesturing: wrist speed relative to the thorax > 0.6 m/s (mean over 0.6 s), or a
      wrist > 0.1 L above its shoulder;
    - standing: everything else.

    The raw labels then pass a 0.3 s (15-frame) centred mode filter, and segments
    shorter than 0.2 s (10 frames) take the label of their longer neighbour (two
    passes). All thresholds live in ``THRESHOLDS``.
    """
    features = kinematic_features(joints)
    return _smoothed(_raw_kinematic(features, _flights(features)))


def _smoothed(raw: np.ndarray) -> np.ndarray:
    """Apply the mode filter, the merging of short segments and the jump's postures."""
    t = THRESHOLDS
    smoothed = mode_filter(raw, _half(t['mode_window_s']), len(KINEMATIC_LABELS))
    return _jump_postures(merge_short_segments(smoothed, _frames(t['min_segment_s'])))


def _travelling(f: Dict[str, np.ndarray], flights: Tuple[np.ndarray, np.ndarray],
                frames: np.ndarray) -> np.ndarray:
    """Whether the jump flight nearest each of ``frames`` carries the hip >= jump_travel L."""
    flight, lift = flights
    starts, ends = segment_bounds(flight & lift)
    jumps = (flight & lift)[starts]
    starts, ends = starts[jumps], ends[jumps] - 1
    if len(starts) == 0:
        return np.zeros(len(frames), dtype=bool)
    travel = np.linalg.norm(f['hip_xy'][ends] - f['hip_xy'][starts], axis=-1) / f['leg'][starts]
    gap = (np.maximum(starts[None] - frames[:, None], 0)
           + np.maximum(frames[:, None] - ends[None], 0))
    return travel[gap.argmin(axis=1)] >= THRESHOLDS['jump_travel']


def gait_labels(joints: np.ndarray) -> np.ndarray:
    """
    Frame-wise label ids [F] into ``GAIT_LABELS`` of 50 Hz joints [F, 17, 3].

    ``kinematic_labels``, with each walking and running frame labelled by the foot that
    is ahead along the heading (the left ankle's lead over the right, averaged over
    0.1 s). Within each walking or running segment, a foot's stretch shorter than 0.2 s
    joins its longer neighbour, so the segments of ``kinematic_labels`` stay as they are
    and a label still depends on frames within 3.5 s only.
    """
    return _split_labels(joints, jumps=False)


def gait_jump_labels(joints: np.ndarray) -> np.ndarray:
    """
    Frame-wise label ids [F] into ``GAIT_JUMP_LABELS`` of 50 Hz joints [F, 17, 3].

    ``gait_labels``, with each jumping frame labelled by its nearest flight besides:
    travelling where the hip moves at least 0.35 L horizontally from take-off to
    landing, in place otherwise.
    """
    return _split_labels(joints, jumps=True)


def _split_labels(joints: np.ndarray, jumps: bool) -> np.ndarray:
    features = kinematic_features(joints)
    flights = _flights(features)
    labels = _smoothed(_raw_kinematic(features, flights))
    out = (_GAIT_JUMP_ID if jumps else _GAIT_ID)[labels]
    right = (features['left_ahead'] < 0.0).astype(np.int64)
    shortest = _frames(THRESHOLDS['min_segment_s'])
    for start, end in zip(*segment_bounds(labels)):
        if KINEMATIC_LABELS[labels[start]] in GAITS:   # the left foot's id, + 1 for the right
            out[start:end] += merge_short_segments(right[start:end], shortest)
    if jumps:
        jumping = np.flatnonzero(labels == KINEMATIC_INDEX['jumping'])
        # in place's id, + 1 for travelling
        out[jumping] += _travelling(features, flights, jumping)
    return out
