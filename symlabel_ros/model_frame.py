# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The heading-aligned model frame and its exact inverse.

The network sees every person in a frame anchored under the last observed pelvis, on
the person's floor, turned about z so that the person faces +x. Forecasts go back to the
caller's frame with the inverse, so global translation is kept. ``body.PersonFrame``
adds the person's floor estimate and body on top of it.
"""

from dataclasses import dataclass, field

import numpy as np

from symlabel_ros.skeleton import JOINT_INDEX

_HIPS = (JOINT_INDEX['l_hip'], JOINT_INDEX['r_hip'])
_SHOULDERS = (JOINT_INDEX['l_shoulder'], JOINT_INDEX['r_shoulder'])
_PELVIS = JOINT_INDEX['pelvis']


@dataclass(frozen=True)
class ModelFrame:
    """
    Per-person origin [P, 3] (z: the floor) and heading yaw [P] in the world frame.

    Frozen: the rotations are made once (a forecast turns joints three times), so a new
    yaw needs a new frame.
    """

    origin: np.ndarray
    yaw: np.ndarray
    # Row vectors times this turn world into model coordinates; its transpose turns back.
    _to_model: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        rot = np.zeros((len(self.yaw), 3, 3))   # R(yaw): model -> world for column vectors
        rot[:, 0, 0], rot[:, 0, 1] = c, -s
        rot[:, 1, 0], rot[:, 1, 1] = s, c
        rot[:, 2, 2] = 1.0
        object.__setattr__(self, '_to_model', rot)

    @classmethod
    def from_pose(cls, pose: np.ndarray, floor=0.0) -> 'ModelFrame':
        """
        Make the frame of [P, 17, 3] poses (usually the last observed ones).

        ``floor``: the height [P] (or one for all) of the origin; the input frame's z = 0
        unless the caller knows better (``body.floor_height``).
        """
        pose = np.asarray(pose, dtype=float)
        left = (pose[:, _HIPS[0]] - pose[:, _HIPS[1]]
                + pose[:, _SHOULDERS[0]] - pose[:, _SHOULDERS[1]])
        # Facing direction = left turned by -90 degrees about z.
        yaw = np.arctan2(-left[:, 0], left[:, 1])
        origin = pose[:, _PELVIS].copy()
        origin[:, 2] = floor
        return cls(origin, yaw)

    def turned(self, extra_yaw: np.ndarray) -> 'ModelFrame':
        """Return this frame turned by ``extra_yaw`` [P] more about z (same origin)."""
        return ModelFrame(self.origin, self.yaw + extra_yaw)

    def turn_to_model(self, vectors: np.ndarray) -> np.ndarray:
        """World vectors [P, ..., 3] (directions, offsets) turned into the model frame."""
        return (vectors.reshape(vectors.shape[0], -1, 3) @ self._to_model).reshape(
            vectors.shape)

    def to_model(self, joints: np.ndarray) -> np.ndarray:
        """World joints [P, ..., 3] to the model frame."""
        shifted = joints.reshape(joints.shape[0], -1, 3) - self.origin[:, None]
        return (shifted @ self._to_model).reshape(joints.shape)

    def to_world(self, joints: np.ndarray) -> np.ndarray:
        """Model-frame joints [P, ..., 3] back to the world frame."""
        flat = joints.reshape(joints.shape[0], -1, 3)
        return (flat @ self._to_model.transpose(0, 2, 1) + self.origin[:, None]).reshape(
            joints.shape)
