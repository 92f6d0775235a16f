# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The heading-aligned model frame and its exact inverse.

The network sees every person in a frame anchored under the last observed pelvis, on
the person's floor, turned about z so that the person faces +x. Forecasts go back to the
caller's frame with the inverse, so global translation is kept. ``body.PersonFrame``
adds the person's floor estimate and body on top of it.
"""

from dataclasses import dataclass

import numpy as np

from symlabel_ros.skeleton import JOINT_INDEX

_HIPS = (JOINT_INDEX['l_hip'], JOINT_INDEX['r_hip'])
_SHOULDERS = (JOINT_INDEX['l_shoulder'], JOINT_INDEX['r_shoulder'])
_PELVIS = JOINT_INDEX['pelvis']


@dataclass
class ModelFrame:
    """Per-person origin [P, 3] (z: the floor) and heading yaw [P] in the world frame."""

    origin: np.ndarray
    yaw: np.ndarray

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

    def _rotate(self, joints: np.ndarray, sign: float) -> np.ndarray:
        """Turn [P, ..., 3] joints by sign * yaw about z (a batched matmul: fast)."""
        c, s = np.cos(self.yaw), np.sin(sign * self.yaw)
        rot = np.zeros((len(self.yaw), 3, 3))
        rot[:, 0, 0], rot[:, 0, 1] = c, -s
        rot[:, 1, 0], rot[:, 1, 1] = s, c
        rot[:, 2, 2] = 1.0
        flat = joints.reshape(joints.shape[0], -1, 3)
        return (flat @ rot.transpose(0, 2, 1)).reshape(joints.shape)

    def turn_to_model(self, vectors: np.ndarray) -> np.ndarray:
        """World vectors [P, ..., 3] (directions, offsets) turned into the model frame."""
        return self._rotate(vectors, -1.0)

    def to_model(self, joints: np.ndarray) -> np.ndarray:
        """World joints [P, ..., 3] to the model frame."""
        shifted = joints.reshape(joints.shape[0], -1, 3) - self.origin[:, None]
        return self._rotate(shifted, -1.0).reshape(joints.shape)

    def to_world(self, joints: np.ndarray) -> np.ndarray:
        """Model-frame joints [P, ..., 3] back to the world frame."""
        turned = self._rotate(joints, 1.0).reshape(joints.shape[0], -1, 3)
        return (turned + self.origin[:, None]).reshape(joints.shape)
