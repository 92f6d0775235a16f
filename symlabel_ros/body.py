# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The person frame: what the network sees of a person, whatever the body and the frame.

Every CMU training file shares one ASF body and one floor, so a network fed raw joints
learns that body and that floor. The person frame removes both before the network and
puts them back after it:

- the floor comes from the person (the lowest ankle over the history), never from
  z = 0 of the input frame, and the origin sits on it under the last pelvis, turned so
  that the person faces +x (``ModelFrame``);
- the body is retargeted onto one reference body: each bone keeps its direction and
  takes the reference length, and the pelvis path is scaled by reference size / the
  person's size. A child, a tall adult or a tracker whose bones are longer or shorter
  all reach the network as the same body;
- forecasts go back with the person's own bone lengths (median over the history), so
  the forecast body keeps the observed person's bone lengths exactly at every horizon.

``forecast_to_world`` does the way back and what a robot needs of it: the first frames
continue the observed pose and its velocity, people standing still stay still, long
horizons settle into a plausible pose instead of drifting, and feet stay above the floor.
"""

from dataclasses import dataclass
from functools import lru_cache
from typing import Optional

import numpy as np

from symlabel_ros.model_frame import ModelFrame
from symlabel_ros.resample import DT
from symlabel_ros.skeleton import bone_lengths, BONES, JOINT_INDEX, MIRROR_INDEX

_PARENTS = np.array([p for p, _ in BONES])
_CHILDREN = np.array([c for _, c in BONES])


def _path_matrix() -> np.ndarray:
    """[17, 16]: 1 where a bone lies on the path from the pelvis to a joint."""
    path = np.zeros((len(BONES) + 1, len(BONES)))
    for b, (parent, child) in enumerate(BONES):      # parents come first in BONES
        path[child] = path[parent]
        path[child, b] = 1.0
    return path


# Joints = pelvis + _PATH @ bone vectors, bone vectors = _INCIDENCE @ joints: one matrix
# product each instead of a loop over the bones.
_PATH = _path_matrix()
_INCIDENCE = np.zeros((len(BONES), len(BONES) + 1))
_INCIDENCE[np.arange(len(BONES)), _CHILDREN] = 1.0
_INCIDENCE[np.arange(len(BONES)), _PARENTS] = -1.0
ANKLES = (JOINT_INDEX['l_ankle'], JOINT_INDEX['r_ankle'])
_PELVIS = JOINT_INDEX['pelvis']


def _symmetric(lengths) -> np.ndarray:
    """Average each left bone with its right twin (the reference is mirror-symmetric)."""
    lengths = np.asarray(lengths, dtype=float)
    mirrored_child = MIRROR_INDEX[_CHILDREN]
    twin = np.array([int(np.flatnonzero(_CHILDREN == c)[0]) for c in mirrored_child])
    return 0.5 * (lengths + lengths[twin])


# Reference body: the median bone lengths (m) of the CMU training frames, in BONES order,
# left and right averaged (test_body checks them against the data).
REFERENCE_BONES = _symmetric([0.1409, 0.4283, 0.4073, 0.1426, 0.4286, 0.4113, 0.1162,
                              0.1166, 0.1758, 0.0918, 0.2066, 0.2746, 0.1894, 0.2029,
                              0.2837, 0.1899])
# Bones whose sum measures a body's size: both legs (thighs and shins). Stride, walking
# speed and pelvis height go with the legs, and trackers and rigs place the hip, spine,
# neck and shoulder points very differently (Human3.6M's spine is twice CMU's, its legs
# 1.07 times): with the spine in the sum that body's paths were scaled as if it were
# 1.15 times CMU's. Legs alone were chosen on the validation files (docs/MODEL.md: real people).
_SIZE_BONES = np.array([i for i, (p, c) in enumerate(BONES)
                        if c in (JOINT_INDEX[n] for n in ('r_knee', 'r_ankle', 'l_knee',
                                                          'l_ankle'))])
# Share of the history's frames whose lowest ankle may lie below the floor estimate:
# tracker jitter and a foot lifted for the whole history barely move it.
FLOOR_PERCENTILE = 10.0


def floor_height(history: np.ndarray) -> np.ndarray:
    """Floor z [P] under persons [P, F, 17, 3]: a low percentile of the lowest ankle."""
    lowest = np.sort(np.asarray(history)[..., ANKLES, 2].min(-1), axis=-1)
    return lowest[..., int(round(FLOOR_PERCENTILE / 100.0 * (lowest.shape[-1] - 1)))]


def lowest_ankle(history: np.ndarray) -> np.ndarray:
    """Return the lowest ankle z [P] over the history: forecast feet stay above it."""
    return np.asarray(history)[..., ANKLES, 2].min(axis=(-1, -2))


def _median_over_frames(values: np.ndarray) -> np.ndarray:
    """np.median(values, axis=1) by selection of the middle two (a third of its time)."""
    frames = values.shape[1]
    middle = [(frames - 1) // 2, frames // 2]
    part = np.partition(values, middle, axis=1)
    return 0.5 * (part[:, middle[0]] + part[:, middle[1]])


def person_bones(history: np.ndarray) -> np.ndarray:
    """Return bone lengths [P, 16]: their median over the history (robust to jitter)."""
    return _median_over_frames(bone_lengths(history))


def body_size(bones: np.ndarray) -> np.ndarray:
    """Size [...] of bodies with bone lengths [..., 16]: the length of both legs."""
    return np.asarray(bones)[..., _SIZE_BONES].sum(-1)


REFERENCE_SIZE = float(body_size(REFERENCE_BONES))


def bone_vectors(joints: np.ndarray):
    """Return unit directions [..., 16, 3] and lengths [..., 16] of bones of [..., 17, 3]."""
    vectors = _matrix_over_joints(_INCIDENCE, joints)
    lengths = np.sqrt(np.einsum('...i,...i->...', vectors, vectors))
    return vectors / np.maximum(lengths, 1e-9)[..., None], lengths


def rebuild(pelvis: np.ndarray, directions: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """
    Joints [..., 17, 3] from a pelvis [..., 3], bone directions and lengths.

    ``lengths`` broadcasts against ``directions[..., 0]`` (e.g. [P, 1, 16] for frames of
    P persons).
    """
    steps = directions * np.asarray(lengths)[..., None]
    return pelvis[..., None, :] + _matrix_over_joints(_PATH, steps)


def _matrix_over_joints(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``matrix @ points`` for points [..., n, 3]: one product over all frames (fast)."""
    return np.swapaxes(np.tensordot(points, matrix, axes=([-2], [1])), -1, -2)


def with_bones(joints: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Move the same way on bones of other lengths: directions and pelvis kept."""
    directions, _ = bone_vectors(joints)
    return rebuild(joints[..., _PELVIS, :], directions, lengths)


@dataclass
class PersonFrame:
    """
    Per person: the heading-aligned frame on the person's floor, the person's bones.

    ``to_model`` turns world joints [P, ..., 17, 3] into the network's frame and body;
    ``to_world`` turns the network's joints back into the world on the person's body.
    """

    rigid: ModelFrame
    bones: np.ndarray        # [P, 16] the person's bone lengths (m)
    scale: np.ndarray        # [P] reference size / the person's size

    @classmethod
    def from_history(cls, history: np.ndarray) -> 'PersonFrame':
        """Make the frame of persons [P, F, 17, 3] observed over F frames (the last: now)."""
        history = np.asarray(history, dtype=float)
        return cls._of(history, person_bones(history))

    @classmethod
    def _of(cls, history: np.ndarray, bones: np.ndarray) -> 'PersonFrame':
        rigid = ModelFrame.from_pose(history[:, -1], floor=floor_height(history))
        return cls(rigid, bones, REFERENCE_SIZE / np.maximum(body_size(bones), 1e-6))

    @classmethod
    def observe(cls, history: np.ndarray):
        """
        Return the frame of persons [P, F, 17, 3] and their history in it.

        The same as ``from_history(history)`` and ``frame.to_model(history)``, with the
        history's bones measured once (the node forecasts this way at 50 Hz).
        """
        history = np.asarray(history, dtype=float)
        vectors = _matrix_over_joints(_INCIDENCE, history)
        lengths = np.sqrt(np.einsum('...i,...i->...', vectors, vectors))
        frame = cls._of(history, _median_over_frames(lengths))
        steps = vectors * (REFERENCE_BONES / np.maximum(lengths, 1e-9))[..., None]
        pelvis = frame.rigid.to_model(history[:, :, _PELVIS])
        pelvis *= frame._scale_like(pelvis)
        return frame, pelvis[..., None, :] + _matrix_over_joints(
            _PATH, frame.rigid.turn_to_model(steps))

    def _scale_like(self, pelvis: np.ndarray) -> np.ndarray:
        """Shape the scale [P] to broadcast against pelvis points [P, ..., 3]."""
        return self.scale.reshape((-1,) + (1,) * (pelvis.ndim - 1))

    def _bones_like(self, directions: np.ndarray) -> np.ndarray:
        """Shape the bone lengths [P, 16] to broadcast against [P, ..., 16, 3]."""
        return self.bones.reshape((len(self.bones),) + (1,) * (directions.ndim - 3) + (-1,))

    def to_model(self, joints: np.ndarray) -> np.ndarray:
        """World joints [P, ..., 17, 3] -> the network's frame, on the reference body."""
        local = self.rigid.to_model(np.asarray(joints, dtype=float))
        directions, _ = bone_vectors(local)
        pelvis = local[..., _PELVIS, :]
        return rebuild(pelvis * self._scale_like(pelvis), directions, REFERENCE_BONES)

    def to_world(self, joints: np.ndarray) -> np.ndarray:
        """Turn the network's joints [P, ..., 17, 3] into world joints on the own body."""
        joints = np.asarray(joints, dtype=float)
        directions, _ = bone_vectors(joints)
        pelvis = joints[..., _PELVIS, :]
        return self.rigid.to_world(rebuild(pelvis / self._scale_like(pelvis), directions,
                                           self._bones_like(directions)))


# Time constant (s) over which the forecast hands over from the current pose's exact
# joints (continuity at the first frame, ``current_pose``) to the person's median bones.
CONTINUITY_S = 0.4
# Past the horizon it was trained for, the network runs free and drifts. There the pose
# relaxes towards the observed mean pose (the best still guess for a motion of unknown
# phase) with this time constant, and the pelvis never outruns the observed person.
# 2 s was best among 0.5, 1 and 2 s (validation files) and 1, 2 and 3 s (train files) on
# the long protocol's pelvis-relative error at 2-4 s, in a comparison run outside the
# repo (the test split was not used; rerun it with symlabel_eval --split validation
# --protocol long after changing SETTLE_S).
TRAINED_HORIZON_S = 1.0
SETTLE_S = 2.0
# Horizontal pelvis speed limit: this many times the fastest observed, at least MIN_SPEED.
SPEED_MARGIN = 1.5
MIN_SPEED_M_S = 2.0


def settle(model_future: np.ndarray, model_history: np.ndarray) -> np.ndarray:
    """
    Keep free-running forecasts [P, H, 17, 3] (network frame) plausible at long horizons.

    Beyond TRAINED_HORIZON_S the pose relative to the pelvis, and the pelvis height,
    relax towards their means over the observed frames [P, T, 17, 3]; the pelvis's
    horizontal speed is capped at SPEED_MARGIN times the fastest observed.
    """
    times = np.arange(1, model_future.shape[1] + 1) * DT
    if times[-1] <= TRAINED_HORIZON_S:
        return model_future
    future = np.array(model_future, dtype=float)
    late = np.maximum(times - TRAINED_HORIZON_S, 0.0)
    weight = (1.0 - np.exp(-late / SETTLE_S))[None, :, None, None]
    pelvis = future[:, :, _PELVIS:_PELVIS + 1]
    relative = future - pelvis
    observed_relative = model_history - model_history[:, :, _PELVIS:_PELVIS + 1]
    mean_relative = observed_relative.mean(axis=1, keepdims=True)
    relative += weight * (mean_relative - relative)
    mean_height = model_history[:, :, _PELVIS, 2].mean(1)[:, None, None]
    pelvis[..., 2] += weight[..., 0] * (mean_height - pelvis[..., 2])
    pelvis[:, :, 0, :2] = _capped_path(pelvis[:, :, 0, :2], model_history[:, :, _PELVIS, :2])
    return pelvis + relative


def _capped_path(path: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """Shorten the steps of a horizontal pelvis path [P, H, 2] to the speed limit."""
    observed_steps = np.linalg.norm(np.diff(observed, axis=1), axis=-1)
    limit = np.maximum(SPEED_MARGIN * observed_steps.max(1), MIN_SPEED_M_S * DT)
    steps = np.diff(np.concatenate([observed[:, -1:], path], axis=1), axis=1)
    lengths = np.linalg.norm(steps, axis=-1, keepdims=True)
    steps *= np.minimum(1.0, limit[:, None, None] / np.maximum(lengths, 1e-12))
    return observed[:, -1:] + np.cumsum(steps, axis=1)


# A person whose joints kept within STILL_M of where they are now over the history (the
# range of most joints: the 80th percentile over joints) stands still, and the forecast
# keeps them still; from MOVING_M on it is the network's alone, in between a blend.
# A swaying stance seen through a tracker whose error varies slowly (markerless ones:
# 2 cm sway and 1 cm of error smooth over 0.2 s reach 4-5 cm) stays mostly below
# STILL_M. People who have just set off have not gone that far yet; they are told by
# their departure: now lies outside the cloud of where they were before, by LEAVING_M
# (held) to LEFT_M (the network's), while the now of a swaying or drifting person lies
# within it. Both pairs were chosen on the validation files (docs/MODEL.md: people standing
# still and people setting off).
STILL_M, MOVING_M = 0.05, 0.08
LEAVING_M, LEFT_M = 0.02, 0.06
SMOOTH_FRAMES = 5
MOST_JOINTS = 0.8


def _recent_means(history: np.ndarray) -> np.ndarray:
    """Return 0.1 s means [P, B, 17, 3] of histories [P, T, 17, 3], the last one: now."""
    frames = history.shape[1] // SMOOTH_FRAMES * SMOOTH_FRAMES
    return history[:, history.shape[1] - frames:].reshape(
        (len(history), -1, SMOOTH_FRAMES) + history.shape[2:]).mean(axis=2)


def _most_joints(distances: np.ndarray) -> np.ndarray:
    """Return the MOST_JOINTS quantile over the joints of distances [P, 17]."""
    ordered = np.sort(distances, axis=-1)
    return ordered[:, int(round(MOST_JOINTS * (ordered.shape[-1] - 1)))]


def motion_range(history: np.ndarray) -> np.ndarray:
    """
    Return how far [P] (m) most joints of [P, T, 17, 3] strayed from where they are.

    Over 0.1 s means of the history (``_recent_means``), which halve a tracker's
    frame-to-frame noise and leave real motion as it is.
    """
    return _strayed(_recent_means(history))


def departure(history: np.ndarray) -> np.ndarray:
    """
    Return how far [P] (m) most joints of [P, T, 17, 3] have left where they were.

    The distance of now (the last 0.1 s mean) from the mean of the earlier 0.1 s means,
    less the earlier means' own largest distance from that mean: about 0 for people
    swaying or seen through a drifting tracker, the distance covered for people setting
    off from a standstill.
    """
    return _departed(_recent_means(history))


def _strayed(means: np.ndarray) -> np.ndarray:
    away = means - means[:, -1:]
    return np.sqrt(_most_joints(np.einsum('...i,...i->...', away, away).max(axis=1)))


def _departed(means: np.ndarray) -> np.ndarray:
    earlier, now = means[:, :-1], means[:, -1]
    centre = earlier.mean(axis=1)
    spread = np.linalg.norm(earlier - centre[:, None], axis=-1).max(axis=1)
    return _most_joints(np.linalg.norm(now - centre, axis=-1) - spread)


def _ramp(value: np.ndarray, low: float, high: float) -> np.ndarray:
    return np.clip((value - low) / (high - low), 0.0, 1.0)


def stillness_gate(history: np.ndarray) -> np.ndarray:
    """Share [P] in 0..1 of the forecast motion kept: 0 for people standing still."""
    means = _recent_means(history)     # once for both tests: this runs every forecast
    return np.maximum(_ramp(_strayed(means), STILL_M, MOVING_M),
                      _ramp(_departed(means), LEAVING_M, LEFT_M))


# The network's first frames lag the observed motion (it was trained on noisy histories
# too, and hedges). Over the first VELOCITY_S the forecast is drawn towards the observed
# velocity extrapolated (the last VELOCITY_FRAMES steps), as far as the history's noise
# lets the velocity be trusted: fully up to NOISE_LOW_M of tracker noise (standard
# deviation per coordinate), not at all from NOISE_HIGH_M on. Where it is not trusted,
# the forecast starts from the pose smoothed over the last SMOOTH_FIT_FRAMES (a quadratic
# fit, read at the last frame) instead of the noisy last one. Chosen on the validation
# files, clean and under 3-20 mm of jitter (docs/MODEL.md: the first frames).
VELOCITY_FRAMES = 3
VELOCITY_S = 0.1
NOISE_LOW_M, NOISE_HIGH_M = 0.002, 0.008
NOISE_FRAMES = 20
SMOOTH_FIT_FRAMES = 15
# Median length of the second difference of white noise of unit standard deviation per
# coordinate: sqrt(6) times the median of a chi distribution with 3 degrees of freedom.
_NOISE_TO_SECOND_DIFFERENCE = np.sqrt(6.0) * 1.5382


def _quadratic_fit_at_zero(times: np.ndarray) -> np.ndarray:
    """Weights [n]: a quadratic least-squares fit of samples at ``times`` [n], read at 0."""
    return np.linalg.pinv(np.vander(np.asarray(times, dtype=float), 3))[-1]


_SMOOTH_WEIGHTS = _quadratic_fit_at_zero(np.arange(SMOOTH_FIT_FRAMES) - (SMOOTH_FIT_FRAMES - 1))


def tracker_noise(history: np.ndarray) -> np.ndarray:
    """
    Estimate the noise [P] (m, per coordinate) of histories [P, T, 17, 3].

    From the median length of the joints' second differences over the last NOISE_FRAMES:
    smooth motion at 50 Hz barely bends from frame to frame, tracker jitter does.
    """
    recent = history[:, -NOISE_FRAMES:]
    bend = recent[:, 2:] - 2.0 * recent[:, 1:-1] + recent[:, :-2]
    squares = np.einsum('...i,...i->...', bend, bend).reshape(len(history), -1)
    middle = squares.shape[1] // 2    # the median by selection (np.median sorts: slower)
    return np.sqrt(np.partition(squares, middle, axis=1)[:, middle]) \
        / _NOISE_TO_SECOND_DIFFERENCE


# Tracker noise reaches the network too, which then misjudges the motion: under 15 mm of
# jitter its 1 s error grew by a tenth. So the network sees the history smoothed as far as
# the velocity is not trusted (not at all for clean histories): each frame replaced by a
# quadratic fit over DENOISE_FRAMES around it (the ends: the first or last such frames).
# Chosen on the validation files over 7 and 9 frames (docs/MODEL.md: the first frames).
DENOISE_FRAMES = 5


@lru_cache(maxsize=4)
def _local_fits(frames: int) -> np.ndarray:
    """[frames, frames]: row t reads frame t off a quadratic fit of DENOISE_FRAMES near it."""
    fits = np.zeros((frames, frames))
    span = min(DENOISE_FRAMES, frames)
    for t in range(frames):
        first = int(np.clip(t - span // 2, 0, frames - span))
        fits[t, first:first + span] = _quadratic_fit_at_zero(np.arange(first, first + span) - t)
    return fits


def denoised(history: np.ndarray, trust: np.ndarray) -> np.ndarray:
    """
    Return histories [P, T, 17, 3] as the network sees them: smoothed by 1 - ``trust`` [P].

    People whose velocity is trusted (``velocity_trust`` 1: clean histories) are returned
    as they are.
    """
    history = np.asarray(history, dtype=float)
    if np.all(trust >= 1.0) or history.shape[1] < 3:
        return history
    frames = history.shape[1]
    smoothed = (_local_fits(frames) @ history.reshape(len(history), frames, -1)).reshape(
        history.shape)
    return history + (1.0 - trust)[:, None, None, None] * (smoothed - history)


def velocity_trust(history: np.ndarray) -> np.ndarray:
    """Share [P] in 0..1 of the extrapolated velocity taken into the first frames."""
    return np.clip((NOISE_HIGH_M - tracker_noise(history)) / (NOISE_HIGH_M - NOISE_LOW_M),
                   0.0, 1.0)


def current_pose(history: np.ndarray, trust: np.ndarray) -> np.ndarray:
    """
    Return where persons [P, T, 17, 3] are now: [P, 1, 17, 3].

    The last observed pose as far as the velocity is trusted (``trust`` [P]), else the
    pose smoothed over the last SMOOTH_FIT_FRAMES: tracker noise is not where they are.
    """
    last = history[:, -1:]
    smoothed = np.tensordot(_SMOOTH_WEIGHTS, history[:, -SMOOTH_FIT_FRAMES:], axes=([0], [1]))
    return last + (1.0 - trust)[:, None, None, None] * (smoothed[:, None] - last)


def extrapolated(history: np.ndarray, start: np.ndarray, frames: int) -> np.ndarray:
    """
    Continue histories [P, T, 17, 3] at their last velocity: [P, frames, 17, 3].

    From ``start`` [P, 1, 17, 3] (``current_pose``), so that forecast and extrapolation
    leave from one pose however far the velocity is trusted.
    """
    velocity = (history[:, -1] - history[:, -1 - VELOCITY_FRAMES]) / VELOCITY_FRAMES
    steps = np.arange(1, frames + 1)[None, :, None, None]
    return start + steps * velocity[:, None]


def forecast_to_world(frame: PersonFrame, history: np.ndarray, model_history: np.ndarray,
                      model_future: np.ndarray, trust: Optional[np.ndarray] = None,
                      gate: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Turn the network's future [P, H, 17, 3] into the world, on the observed person.

    ``history`` [P, T, 17, 3] is what was observed, ``model_history`` what the network
    was given: the same in its frame (``frame.to_model``), ``denoised`` where the tracker
    is noisy; ``trust`` is ``velocity_trust(history)`` and ``gate`` ``stillness_gate(history)``
    where the caller has them already.
    Long horizons settle first (``settle``). The person's median bones differ from the
    last observed pose's own by the tracker's noise; that difference is added to the first
    frames and fades out (CONTINUITY_S), so the forecast starts exactly where the person
    is (``current_pose``: the last observed pose, smoothed where the tracker is noisy).
    The first frames follow
    the observed velocity as far as that noise allows (``velocity_trust``). People
    standing still stay still (``stillness_gate``). Feet never go below the lowest ankle
    of the history: the whole pose is lifted where they would.
    """
    history = np.asarray(history, dtype=float)
    # The last observed pose goes back with the future, in one pass.
    both = frame.to_world(np.concatenate([model_history[:, -1:],
                                          settle(model_future, model_history)], axis=1))
    trust = velocity_trust(history) if trust is None else trust
    now = current_pose(history, trust)
    offset, future = now - both[:, :1], both[:, 1:]
    since_first = np.arange(future.shape[1]) * DT
    future += offset * np.exp(-since_first / CONTINUITY_S)[None, :, None, None]
    pull = trust[:, None] * np.exp(-(since_first + DT) / VELOCITY_S)[None]
    future += pull[..., None, None] * (extrapolated(history, now, future.shape[1]) - future)
    gate = stillness_gate(history) if gate is None else gate
    future = now + gate[:, None, None, None] * (future - now)
    below = lowest_ankle(history)[:, None] - future[..., ANKLES, 2].min(-1)
    future[..., 2] += np.maximum(below, 0.0)[..., None]
    return future
