# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Frame-wise symbolic labels: kinematic rules, unsupervised clusters, per-file actions.

Three sources of the paper's symbolic labels, all as per-frame int ids at 50 Hz:

- ``kinematic_labels``: readable fine-grained labels (standing, walking, sitting
  down, ...) derived from the canonical skeleton alone by documented rules;
- ``ClusterLabeler``: the paper's unsupervised labels (pose + next 10 poses in the model
  frame, PCA to 32 dimensions, k-means);
- ``action_labels`` / ``h36m_frame_labels``: per-file action names and the authors'
  frame-wise Human3.6M labels.

``LabelScheme`` wraps each source behind one interface (name, label names, ``label``,
state to save and restore) so that training picks a scheme by name and the predictor
stores it in the model file. ``python -m symlabel_ros.labels --data DIR --split train``
prints the share of each kinematic label per action folder.
"""

import argparse
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros import mocap
from symlabel_ros.model_frame import ModelFrame
from symlabel_ros.resample import RATE_HZ
from symlabel_ros.skeleton import JOINT_INDEX
from symlabel_ros.tables import markdown_table


KINEMATIC_LABELS = (
    'standing', 'walking', 'steps', 'running', 'jumping', 'squatting', 'leaning down',
    'kneeling', 'sitting', 'sitting down', 'standing up', 'turning', 'gesturing',
)
KINEMATIC_INDEX = {name: i for i, name in enumerate(KINEMATIC_LABELS)}
# The authors' 11 frame-wise Human3.6M labels, in file order (skeleton.json 'labels11').
H36M_LABELS11 = (
    'kneeling', 'kneeling down', 'leaning down', 'sitting on chair', 'sitting down',
    'sitting on floor', 'squatting', 'standing', 'standing up', 'steps', 'walking',
)
SCHEMES = ('kinematic', 'clusters', 'actions', 'h36m11')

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
        'leg': leg, 'floor': floor, 'hip_height': hip_height,
        'ankle_height_r': ankle_height[:, 0], 'ankle_height_l': ankle_height[:, 1],
        'knee_height': knee_height, 'speed': speed, 'vertical': vertical,
        'turn_rate': turn_rate, 'pitch': pitch, 'back_offset': back_offset,
        'knee_flexion': knee_flexion, 'ankle_speed': ankle_speed,
        'wrist_speed': wrist_speed, 'raise_height': raise_height,
    }


def _raw_kinematic(f: Dict[str, np.ndarray]) -> np.ndarray:
    t = THRESHOLDS
    n = len(f['speed'])
    airborne = ((np.minimum(f['ankle_height_r'], f['ankle_height_l']) > t['flight_height'])
                | (f['hip_height'] > t['jump_hip_height']))
    # A flight phase: airborne for at least flight_min_s (opening removes 1-2 frame blips).
    k = max(0, _frames(t['flight_min_s']) // 2)
    flight = _dilate(_erode(airborne, k), k) if k else airborne
    # A jump: a flight phase with a fast vertical hip motion (take-off or landing) near;
    # other flight phases (running has little vertical hip motion) support running.
    lift = _dilate(np.abs(f['vertical']) > t['jump_vertical_speed'],
                   _half(t['jump_before_s']))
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


def _segments(labels: np.ndarray):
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
        starts, ends = _segments(out)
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
    label depends only on frames within 2.5 s of it (feature and rule windows 1.6 s,
    mode filter 0.15 s, segment merging 2 x 0.4 s), so online a label is final once
    2.5 s of later frames have arrived.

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
    raw = _raw_kinematic(features)
    t = THRESHOLDS
    smoothed = mode_filter(raw, _half(t['mode_window_s']), len(KINEMATIC_LABELS))
    return merge_short_segments(smoothed, _frames(t['min_segment_s']))


# --- Unsupervised labels: PCA + k-means (the paper's second label source) -----------

def _cluster_features(joints: np.ndarray, future: int) -> np.ndarray:
    """
    Per-frame features [F, (future + 1) * 51]: pose and next poses in its model frame.

    Frame i's window is poses i..i+future (the last pose repeated past the end), in the
    heading-aligned frame of pose i (``ModelFrame``: pelvis ground point, facing +x).
    """
    j = np.asarray(joints, dtype=float)
    if j.ndim != 3 or j.shape[1:] != (17, 3) or len(j) == 0:
        raise ValueError(f'expected joints [F, 17, 3] with F >= 1, got shape {j.shape}')
    idx = np.minimum(np.arange(len(j))[:, None] + np.arange(future + 1)[None], len(j) - 1)
    windows = j[idx]                                   # [F, future + 1, 17, 3]
    frame = ModelFrame.from_pose(j)
    return frame.to_model(windows).reshape(len(j), -1)


def _kmeans_pp(x: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    centres = [x[rng.integers(len(x))]]
    dist = np.sum((x - centres[0]) ** 2, axis=1)
    for _ in range(1, k):
        total = dist.sum()
        if total <= 0.0:
            pick = rng.integers(len(x))
        else:
            pick = int(np.searchsorted(np.cumsum(dist), rng.random() * total))
            pick = min(pick, len(x) - 1)
        centres.append(x[pick])
        dist = np.minimum(dist, np.sum((x - x[pick]) ** 2, axis=1))
    return np.array(centres)


def _nearest(x: np.ndarray, centres: np.ndarray) -> np.ndarray:
    d = (np.sum(x ** 2, axis=1)[:, None] - 2.0 * x @ centres.T
         + np.sum(centres ** 2, axis=1)[None])
    return d.argmin(axis=1)


class ClusterLabeler:
    """
    The paper's unsupervised labels: pose + next ``future`` poses, PCA, k-means.

    Each frame's feature is the pose and its next ``future`` poses (the last pose
    repeated at the end of a sequence) in the frame's own heading-aligned model frame,
    flattened; PCA (eigenvectors of the training features' covariance) keeps ``pca_dims``
    dimensions; k-means with k-means++ initialisation and a fixed seed clusters them.
    ``predict`` gives every frame its nearest centre. Fit it on training data only.
    """

    def __init__(self, k: int, pca_dims: int = 32, future: int = 10, seed: int = 0,
                 iterations: int = 100, max_fit_frames: int = 50000):
        if k < 1 or pca_dims < 1 or future < 0:
            raise ValueError('k and pca_dims must be >= 1 and future >= 0')
        self.k, self.pca_dims, self.future, self.seed = int(k), int(pca_dims), int(future), \
            int(seed)
        self.iterations, self.max_fit_frames = int(iterations), int(max_fit_frames)
        self.mean: Optional[np.ndarray] = None
        self.components: Optional[np.ndarray] = None
        self.centres: Optional[np.ndarray] = None

    @property
    def label_names(self) -> Tuple[str, ...]:
        return tuple(f'cluster {i}' for i in range(self.k))

    def _project(self, features: np.ndarray) -> np.ndarray:
        return (features - self.mean) @ self.components.T

    def fit(self, sequences: Sequence[np.ndarray]) -> 'ClusterLabeler':
        """Fit PCA and k-means on the frames of ``sequences`` ([F, 17, 3] each)."""
        feats = np.concatenate([_cluster_features(s, self.future) for s in sequences])
        rng = np.random.default_rng(self.seed)
        if len(feats) > self.max_fit_frames:
            feats = feats[np.sort(rng.choice(len(feats), self.max_fit_frames, False))]
        if len(feats) < self.k:
            raise ValueError(f'{len(feats)} frames cannot make {self.k} clusters')
        self.mean = feats.mean(axis=0)
        # PCA from the covariance's eigenvectors (the right singular vectors of the
        # centred features, far cheaper than their SVD for many frames).
        centred = feats - self.mean
        values, vectors = np.linalg.eigh(centred.T @ centred / len(centred))
        vt = vectors[:, np.argsort(-values, kind='stable')[:self.pca_dims]].T
        # Fix the sign of each component so the fit is deterministic across LAPACKs.
        signs = np.sign(vt[np.arange(len(vt)), np.abs(vt).argmax(axis=1)])
        self.components = vt * signs[:, None]
        x = self._project(feats)
        centres = _kmeans_pp(x, self.k, rng)
        for _ in range(self.iterations):
            assign = _nearest(x, centres)
            onehot = np.zeros((len(x), self.k))
            onehot[np.arange(len(x)), assign] = 1.0
            counts, sums = onehot.sum(axis=0), onehot.T @ x
            new = np.where(counts[:, None] > 0, sums / np.maximum(counts, 1)[:, None],
                           centres)
            if np.allclose(new, centres, atol=1e-10, rtol=0.0):
                centres = new
                break
            centres = new
        self.centres = centres
        return self

    def predict(self, joints: np.ndarray) -> np.ndarray:
        """Cluster ids [F] of a sequence [F, 17, 3]: the nearest centre of each frame."""
        if self.centres is None:
            raise RuntimeError('ClusterLabeler.predict before fit or from_state')
        return _nearest(self._project(_cluster_features(joints, self.future)), self.centres)

    def state_dict(self) -> Dict[str, np.ndarray]:
        """Everything ``from_state`` needs, as numpy arrays (fits in a model file)."""
        if self.centres is None:
            raise RuntimeError('ClusterLabeler.state_dict before fit')
        return {'k': np.array(self.k), 'pca_dims': np.array(self.pca_dims),
                'future': np.array(self.future), 'seed': np.array(self.seed),
                'mean': self.mean.copy(), 'components': self.components.copy(),
                'centres': self.centres.copy()}

    @classmethod
    def from_state(cls, state: Dict[str, np.ndarray]) -> 'ClusterLabeler':
        labeler = cls(int(state['k']), int(state['pca_dims']), int(state['future']),
                      int(state['seed']))
        labeler.mean = np.asarray(state['mean'], dtype=float)
        labeler.components = np.asarray(state['components'], dtype=float)
        labeler.centres = np.asarray(state['centres'], dtype=float)
        if labeler.centres.shape[0] != labeler.k:
            raise ValueError('cluster state: centres do not match k')
        return labeler


# --- Per-file and human-defined labels ---------------------------------------------

def action_labels(sequences, vocabulary: Optional[Sequence[str]] = None
                  ) -> Tuple[List[np.ndarray], Tuple[str, ...]]:
    """
    Per-frame ids from each sequence's action (``Sequence50.action``).

    ``vocabulary`` defaults to the sorted set of actions; an action outside a given
    vocabulary raises ``ValueError``. Returns (one id array [F] per sequence, vocabulary).
    """
    vocab = tuple(vocabulary) if vocabulary is not None else tuple(
        sorted({s.action for s in sequences}))
    index = {name: i for i, name in enumerate(vocab)}
    out = []
    for seq in sequences:
        if seq.action not in index:
            raise ValueError(f'action {seq.action!r} of {seq.name} is not in the '
                             f'vocabulary {vocab}')
        out.append(np.full(len(seq.joints), index[seq.action], dtype=np.int64))
    return out, vocab


def h36m_frame_labels(label_ids, num_frames: Optional[int] = None,
                      num_labels: int = 11) -> np.ndarray:
    """
    Turn the authors' Human3.6M frame-wise labels into per-frame ids [F] (50 Hz).

    ``label_ids`` is a path of a label11 file (read with ``mocap.read_label_file``) or
    the ids it gave. With ``num_frames`` the length must match the motion; ids must lie
    in 0..num_labels-1.
    """
    if isinstance(label_ids, (str, bytes)) or hasattr(label_ids, '__fspath__'):
        label_ids = mocap.read_label_file(label_ids, num_labels)
    ids = np.asarray(label_ids, dtype=np.int64).reshape(-1)
    if num_frames is not None and len(ids) != num_frames:
        raise ValueError(f'{len(ids)} label frames for {num_frames} motion frames')
    if len(ids) and (ids.min() < 0 or ids.max() >= num_labels):
        raise ValueError(f'label ids must lie in 0..{num_labels - 1}')
    return ids


# --- One interface for every label source -------------------------------------------

@dataclass
class LabelScheme:
    """
    A label source by name: its label names, how to label a sequence, its state.

    ``kinematic`` and ``clusters`` label joints alone (``label``); ``actions`` (per-file
    action names) and ``h36m11`` (the authors' frame-wise labels) need the data set's
    annotation, so only ``label_sequence`` works for them. ``state_dict`` /
    ``from_state`` round-trip the scheme as numpy arrays for the model file.
    """

    name: str
    label_names: Tuple[str, ...]
    clusters: Optional[ClusterLabeler] = None

    @property
    def num_labels(self) -> int:
        return len(self.label_names)

    @property
    def from_joints(self) -> bool:
        """Tell whether labels come from the skeleton alone (usable on live input)."""
        return self.name in ('kinematic', 'clusters')

    @classmethod
    def create(cls, name: str, sequences=(), k: int = 8, seed: int = 0,
               vocabulary: Optional[Sequence[str]] = None,
               skeleton_json=None) -> 'LabelScheme':
        """
        Make a scheme by name.

        ``clusters`` fits and ``actions`` reads its vocabulary on ``sequences``
        (``Sequence50`` or arrays [F, 17, 3]; training data only).
        """
        if name == 'kinematic':
            return cls(name, KINEMATIC_LABELS)
        if name == 'clusters':
            joints = [getattr(s, 'joints', s) for s in sequences]
            if not joints:
                raise ValueError('the clusters scheme needs training sequences to fit')
            labeler = ClusterLabeler(k, seed=seed).fit(joints)
            return cls(name, labeler.label_names, labeler)
        if name == 'actions':
            if vocabulary is None:
                vocabulary = sorted({s.action for s in sequences})
            if not vocabulary:
                raise ValueError('the actions scheme needs a vocabulary or sequences')
            return cls(name, tuple(vocabulary))
        if name == 'h36m11':
            names = H36M_LABELS11 if skeleton_json is None else tuple(
                mocap.h36m_label_names(skeleton_json))
            return cls(name, names)
        raise ValueError(f'unknown label scheme {name!r}; use one of {SCHEMES}')

    def label(self, joints: np.ndarray) -> np.ndarray:
        """Label ids [F] of joints [F, 17, 3] (kinematic and clusters schemes)."""
        if self.name == 'kinematic':
            return kinematic_labels(joints)
        if self.name == 'clusters':
            return self.clusters.predict(joints)
        raise ValueError(f'the {self.name} scheme needs data set labels: use '
                         'label_sequence')

    def label_sequence(self, sequence) -> np.ndarray:
        """Label ids [F] of a ``Sequence50`` under this scheme."""
        if self.from_joints:
            return self.label(sequence.joints)
        if self.name == 'actions':
            return action_labels([sequence], self.label_names)[0][0]
        if sequence.labels is None:
            raise ValueError(f'{sequence.name} has no frame-wise labels')
        return h36m_frame_labels(sequence.labels, len(sequence.joints), self.num_labels)

    def state_dict(self) -> Dict[str, np.ndarray]:
        """Return the scheme as numpy arrays; cluster state under keys 'clusters.*'."""
        state = {'scheme': np.array(self.name), 'label_names': np.array(self.label_names)}
        if self.clusters is not None:
            state.update({f'clusters.{k}': v for k, v in self.clusters.state_dict().items()})
        return state

    @classmethod
    def from_state(cls, state: Dict[str, np.ndarray]) -> 'LabelScheme':
        name = str(np.asarray(state['scheme']))
        if name not in SCHEMES:
            raise ValueError(f'unknown label scheme {name!r} in the state')
        names = tuple(str(n) for n in np.asarray(state['label_names']).reshape(-1))
        clusters = None
        if name == 'clusters':
            clusters = ClusterLabeler.from_state(
                {k[len('clusters.'):]: v for k, v in state.items()
                 if k.startswith('clusters.')})
        elif name == 'kinematic' and names != KINEMATIC_LABELS:
            raise ValueError('kinematic label names in the state differ from this '
                             "version's KINEMATIC_LABELS")
        return cls(name, names, clusters)


# --- Report -------------------------------------------------------------------------

def label_shares(sequences, scheme: Optional[LabelScheme] = None
                 ) -> Dict[str, Tuple[int, np.ndarray]]:
    """Per action: (frame count, share of each label) under ``scheme`` (kinematic)."""
    scheme = scheme or LabelScheme.create('kinematic')
    ids: Dict[str, List[np.ndarray]] = {}
    for seq in sequences:
        ids.setdefault(seq.action, []).append(scheme.label_sequence(seq))
    out = {}
    for action in sorted(ids):
        frames = np.concatenate(ids[action])
        out[action] = (len(frames),
                       np.bincount(frames, minlength=scheme.num_labels) / max(len(frames), 1))
    return out


def label_report(sequences, scheme: Optional[LabelScheme] = None,
                 min_share: float = 0.01) -> str:
    """Make a Markdown table: per action, the frames and the share of each label."""
    scheme = scheme or LabelScheme.create('kinematic')
    rows = []
    for action, (count, share) in label_shares(sequences, scheme).items():
        parts = [f'{scheme.label_names[i]} {100.0 * share[i]:.0f}%'
                 for i in np.argsort(-share, kind='stable') if share[i] >= min_share]
        rows.append([action, count, ', '.join(parts)])
    return '\n'.join(markdown_table(['action', 'frames', 'label shares'], rows, 'lrl'))


def load_by_folder(root, split: str) -> list:
    """
    Load a CMU split as 50 Hz ``Sequence50`` whose action is the folder name.

    Unlike ``dataset.load_cmu`` this keeps ``walking_extra`` apart from ``walking``.
    """
    from symlabel_ros import dataset
    tree = mocap.cmu_tree(root)
    out = []
    for path in dataset.list_files(root, split):
        clip = mocap.load_expmap(path, tree, path.parent.name)
        out.append(dataset.Sequence50(dataset.clip_to_50hz(clip), path.stem,
                                      path.parent.name))
    return out


def main(argv=None) -> int:
    """Print the kinematic label shares per action folder of a CMU split."""
    parser = argparse.ArgumentParser(
        description='Share of each kinematic label per action folder of a CMU split.')
    parser.add_argument('--data', required=True, help='CMU mocap root (cmu_mocap)')
    parser.add_argument('--split', default='train',
                        choices=('train', 'validation', 'test'))
    parser.add_argument('--min-share', type=float, default=0.01,
                        help='leave out labels below this share (default 0.01)')
    args = parser.parse_args(argv)
    print(f'kinematic labels, CMU {args.split} split (50 Hz frames)')
    print(label_report(load_by_folder(args.data, args.split), min_share=args.min_share))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
