# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The input frame's up direction, read from the people in it.

The network and the person frame need z up (REP 103). A camera's own frame has another
up: the Azure Kinect driver publishes its bodies in ``depth_camera_link``, an optical
frame (z forward, y down) tilted 6 degrees, and a camera on a robot looks down at some
angle. Two cues tell up (``UpEstimate``, per frame, over the last half minute): people
stand upright most of the time, so their mean torso direction (pelvis to neck) is near
up, though a basketball player leans 10-20 degrees; and a foot at rest stands on the
floor, so each ankle at rest keeps to a plane across up. The estimate is the torso mean
with its parts along the directions the resting ankles spread in taken out, as far as
they spread beyond their scatter about the floor (``CONTACT_SCATTER_M``): a person who
walks about fixes up by the floor, one who stands still by the torso. Each ankle's
spread counts about its own mean: a tracker may place the left ankle higher than the
right, which would tilt a straight walk about its path. ``upright`` turns
points into a frame with that direction as +z, and ``forecast_upright`` forecasts there
and returns the poses in the input's frame.
"""

import dataclasses
from typing import Dict, Optional

import numpy as np

from symlabel_ros.skeleton import JOINT_INDEX

PELVIS, NECK = JOINT_INDEX['pelvis'], JOINT_INDEX['neck']
ANKLES = (JOINT_INDEX['l_ankle'], JOINT_INDEX['r_ankle'])
TIME_CONSTANT_S = 30.0    # the estimate forgets older torsos with this time constant
# Up is solved again at most this often (s of stamps): every message checks it, and over
# a second of a 30 s memory it moves by a thirtieth at most.
REFRESH_S = 1.0
SETTLED_TORSOS = 25       # torsos (about 1 s of one person at 30 Hz) before it counts
MIN_TORSO_M = 0.1         # shorter pelvis-neck spans are tracking faults, not torsos
# An ankle slower than this rests on the floor; frames further apart say nothing of speed.
AT_REST_M_S, MAX_STEP_S = 0.15, 0.2
# How far resting ankles scatter about the floor plane (heel, flat foot, toe-off; tracker
# noise). Chosen on the train and validation files over 3-10 cm by the mean angle per
# recording, over actions; test_up_axis.py prints the test files' angles.
CONTACT_SCATTER_M = 0.05
# Beyond this angle from +z the frame is taken for one whose up is not z (people lean,
# bend and sit by less on average; a camera's optical frame is 90 degrees off).
NOT_Z_UP_DEG = 45.0
# The Azure Kinect's depth camera looks this far down from its base, in this frame.
K4A_TILT_DEG = 6.0
K4A_FRAME_ID = 'depth_camera_link'


class UpEstimate:
    """Up in one frame from the people's torsos and resting ankles, decaying with time."""

    def __init__(self, time_constant: float = TIME_CONSTANT_S):
        self.time_constant = time_constant
        self.reset()

    def reset(self) -> None:
        """Forget everything (a new frame)."""
        self._torsos = np.zeros(3)          # sum of unit torso directions
        self._weight = 0.0                  # how many
        self._contacts = np.zeros((2, 4))       # per ankle, sums of its resting points and
        self._squares = np.zeros((2, 3, 3))     # their count, and of their outer products
        self._stamp: Optional[float] = None
        self._last: Dict[object, tuple] = {}   # person: (stamp, ankles [2, 3])
        self._solved: Optional[tuple] = None   # (stamp, up) of the last solution

    def add(self, stamp: float, bodies: Dict[object, np.ndarray]) -> None:
        """Add the people {id: joints [17, 3] (m)} observed at ``stamp`` (s)."""
        if self._stamp is not None and stamp > self._stamp:
            decay = np.exp(-(stamp - self._stamp) / self.time_constant)
            self._torsos *= decay
            self._weight *= decay
            self._contacts *= decay
            self._squares *= decay
        if self._stamp is None or stamp > self._stamp:
            self._stamp = stamp
        for person, joints in bodies.items():
            joints = np.asarray(joints, dtype=float)
            torso = joints[NECK] - joints[PELVIS]
            length = np.linalg.norm(torso)
            if np.isfinite(length) and length >= MIN_TORSO_M:
                self._torsos += torso / length
                self._weight += 1.0
            self._add_resting_ankles(person, stamp, joints[list(ANKLES)])
        # People gone for longer than a step say nothing more (and tracker ids grow).
        self._last = {p: seen for p, seen in self._last.items()
                      if stamp - seen[0] <= MAX_STEP_S}

    def _add_resting_ankles(self, person, stamp: float, ankles: np.ndarray) -> None:
        before = self._last.get(person)
        self._last[person] = (stamp, ankles)
        if before is None or not 0.0 < stamp - before[0] <= MAX_STEP_S:
            return
        speed = np.linalg.norm(ankles - before[1], axis=-1) / (stamp - before[0])
        for ankle in np.flatnonzero(np.isfinite(speed) & (speed < AT_REST_M_S)):
            point = ankles[ankle]
            self._contacts[ankle] += np.append(point, 1.0)
            self._squares[ankle] += np.outer(point, point)

    @property
    def up(self) -> Optional[np.ndarray]:
        """Return the frame's up direction (unit [3]) once enough torsos were seen, or None."""
        if self._weight < SETTLED_TORSOS or not np.linalg.norm(self._torsos):
            return None
        if self._solved is None or not 0.0 <= self._stamp - self._solved[0] < REFRESH_S:
            self._solved = (self._stamp, self._solve())
        return self._solved[1]

    def _solve(self) -> np.ndarray:
        torso = self._torsos / self._weight
        counts = self._contacts[:, 3]
        if counts.sum() >= 2.0:
            # Each ankle's squared deviations about its own mean, pooled: a covariance (m^2).
            sums = self._contacts[:, :3]
            spread = (self._squares - np.einsum('ai,aj->aij', sums, sums)
                      / np.maximum(counts, 1e-9)[:, None, None]).sum(axis=0) / counts.sum()
            # Ridge: directions the resting ankles spread in cannot be up.
            torso = np.linalg.solve(spread / CONTACT_SCATTER_M ** 2 + np.eye(3), torso)
        return torso / np.linalg.norm(torso)

    def off_z_deg(self) -> Optional[float]:
        """Return the angle (deg) between the estimated up and +z; None while unsettled."""
        up = self.up
        return None if up is None else float(np.degrees(np.arccos(np.clip(up[2], -1, 1))))


def rotation_to_z(up: np.ndarray) -> np.ndarray:
    """Return the smallest rotation [3, 3] that turns the unit vector ``up`` into +z."""
    up = np.asarray(up, dtype=float) / np.linalg.norm(up)
    axis = np.cross(up, [0.0, 0.0, 1.0])
    cos = up[2]
    if cos < -1.0 + 1e-9:   # upside down: half a turn about x
        return np.diag([1.0, -1.0, -1.0])
    cross = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                      [-axis[1], axis[0], 0.0]])
    return np.eye(3) + cross + cross @ cross / (1.0 + cos)


def upright(points: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """
    Turn points [P, ..., 3] into the frame whose +z is up.

    ``rotation``: [3, 3] for every person, or [P, 3, 3], one for each.
    """
    points = np.asarray(points)
    if rotation.ndim == 2:
        return points @ rotation.T
    return np.einsum('pij,p...j->p...i', rotation, points)


def back_from_upright(points: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Undo ``upright``: points [P, ..., 3] back into the input's frame."""
    points = np.asarray(points)
    if rotation.ndim == 2:
        return points @ rotation
    return np.einsum('pji,p...j->p...i', rotation, points)


def optical_axes(tilt_deg: float = K4A_TILT_DEG) -> np.ndarray:
    """
    Return the rotation [3, 3] from a z-up frame to a camera's optical axes.

    The camera looks along +x, ``tilt_deg`` down; its optical frame has x right, y down,
    z forward (the Azure Kinect driver's ``depth_camera_link``). Its row 1 negated is the
    camera's view of up.
    """
    t = np.radians(tilt_deg)
    forward, left, up = [np.cos(t), 0.0, -np.sin(t)], [0.0, 1.0, 0.0], [np.sin(t), 0.0,
                                                                        np.cos(t)]
    return np.array([np.negative(left), np.negative(up), forward])   # x right, y down, z


def optical_view(points: np.ndarray, tilt_deg: float = K4A_TILT_DEG,
                 height_m: float = 1.5) -> np.ndarray:
    """Return points [..., 3] of a z-up frame as a camera ``height_m`` up sees them."""
    return (np.asarray(points) - [0.0, 0.0, height_m]) @ optical_axes(tilt_deg).T


def forecast_upright(method, history: np.ndarray, horizon_frames: int, warmup=None,
                     rotation: Optional[np.ndarray] = None):
    """
    Forecast ``history`` [P, t, 17, 3] of a frame whose up ``rotation`` turns into +z.

    ``method``: a Predictor or anything with its ``forecast``. None: the frame is z up.
    The forecast's poses come back in the history's frame.
    """
    if rotation is None:
        return method.forecast(history, horizon_frames, warmup)
    forecast = method.forecast(upright(history, rotation), horizon_frames, warmup)
    return dataclasses.replace(forecast, poses=back_from_upright(forecast.poses, rotation))
