# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The canonical 17-joint skeleton and the tables that map every source onto it.

A source is described by a table alone: for each canonical joint, either the index of
the source joint or a {source index: weight} dict for joints that are blends (ZED's
pelvis is the mid-hip point). ``SkeletonSource.to_canonical`` applies the table.
"""

from dataclasses import dataclass
from functools import cached_property
from typing import Dict, Mapping, Sequence, Union

import numpy as np

JOINT_NAMES = (
    'pelvis', 'r_hip', 'r_knee', 'r_ankle', 'l_hip', 'l_knee', 'l_ankle',
    'spine', 'thorax', 'neck', 'head',
    'l_shoulder', 'l_elbow', 'l_wrist', 'r_shoulder', 'r_elbow', 'r_wrist',
)
NUM_JOINTS = len(JOINT_NAMES)
JOINT_INDEX = {name: i for i, name in enumerate(JOINT_NAMES)}

# Parent of each canonical joint (-1 for the root); defines the bones.
PARENTS = (-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 9, 8, 11, 12, 8, 14, 15)
BONES = tuple((p, c) for c, p in enumerate(PARENTS) if p >= 0)


def _mirror_index() -> np.ndarray:
    """Index permutation that swaps left and right joints."""
    def swap(name):
        if name.startswith('l_'):
            return 'r_' + name[2:]
        if name.startswith('r_'):
            return 'l_' + name[2:]
        return name
    return np.array([JOINT_INDEX[swap(n)] for n in JOINT_NAMES])


MIRROR_INDEX = _mirror_index()
LEFT_JOINTS = tuple(i for i, n in enumerate(JOINT_NAMES) if n.startswith('l_'))
RIGHT_JOINTS = tuple(i for i, n in enumerate(JOINT_NAMES) if n.startswith('r_'))

TableEntry = Union[int, Mapping[int, float]]


@dataclass(frozen=True)
class SkeletonSource:
    """A skeleton layout of some tracker or dataset and its map onto the canonical one."""

    name: str
    num_joints: int
    table: Sequence[TableEntry]

    def __post_init__(self):
        if len(self.table) != NUM_JOINTS:
            raise ValueError(f'{self.name}: table needs {NUM_JOINTS} entries, '
                             f'got {len(self.table)}')
        for entry in self.table:
            for index in _entry_weights(entry):
                if not 0 <= index < self.num_joints:
                    raise ValueError(f'{self.name}: joint index {index} outside '
                                     f'0..{self.num_joints - 1}')

    @property
    def weights(self) -> np.ndarray:
        """Matrix W [17, num_joints] with canonical = W @ source."""
        w = np.zeros((NUM_JOINTS, self.num_joints))
        for row, entry in enumerate(self.table):
            for index, weight in _entry_weights(entry).items():
                w[row, index] = weight
        return w

    def to_canonical(self, joints: np.ndarray) -> np.ndarray:
        """
        Map [..., num_joints, 3] source joints to [..., 17, 3] canonical joints.

        A NaN source joint makes only the canonical joints that use it NaN.
        """
        joints = np.asarray(joints, dtype=float)
        if joints.shape[-2:] != (self.num_joints, 3):
            raise ValueError(f'{self.name}: expected [..., {self.num_joints}, 3] joints, '
                             f'got shape {joints.shape}')
        index, weight = self._gather
        return np.einsum('...rkc,rk->...rc', joints[..., index, :], weight)

    @cached_property
    def _gather(self):
        """
        Source indices and weights [17, K] of each canonical joint.

        Rows of fewer than K entries repeat their first index at weight 0: a NaN there
        makes the row NaN, as it does anyway.
        """
        entries = [_entry_weights(entry) for entry in self.table]
        k = max(len(entry) for entry in entries)
        index = [list(e) + [next(iter(e))] * (k - len(e)) for e in entries]
        weight = [list(e.values()) + [0.0] * (k - len(e)) for e in entries]
        return np.array(index), np.array(weight)


def _entry_weights(entry: TableEntry) -> Dict[int, float]:
    if isinstance(entry, Mapping):
        return {int(k): float(v) for k, v in entry.items()}
    return {int(entry): 1.0}


# ZED BODY_18 order: NOSE, NECK, R_SHOULDER, R_ELBOW, R_WRIST, L_SHOULDER, L_ELBOW,
# L_WRIST, R_HIP, R_KNEE, R_ANKLE, L_HIP, L_KNEE, L_ANKLE, R_EYE, L_EYE, R_EAR, L_EAR.
_ZED_PELVIS = {8: 0.5, 11: 0.5}


def _zed_on_spine(t: float) -> Dict[int, float]:
    """Weigh ZED joints for a point a fraction t from the mid-hip point to NECK."""
    return {8: 0.5 * (1.0 - t), 11: 0.5 * (1.0 - t), 1: t}


# COCO-17 (most 2D keypoint detectors, lifted to 3D): NOSE, L_EYE, R_EYE, L_EAR, R_EAR,
# L_SHOULDER, R_SHOULDER, L_ELBOW, R_ELBOW, L_WRIST, R_WRIST, L_HIP, R_HIP, L_KNEE,
# R_KNEE, L_ANKLE, R_ANKLE. No pelvis or spine: they lie between the hips and shoulders.
def _coco_on_spine(t: float) -> Dict[int, float]:
    """Weigh COCO joints for a point a fraction t from the mid-hip to the mid-shoulder."""
    return {11: 0.5 * (1.0 - t), 12: 0.5 * (1.0 - t), 5: 0.5 * t, 6: 0.5 * t}


_K4ABT_TABLE = (0, 22, 23, 24, 18, 19, 20, 1, 2, 3, 26, 5, 6, 7, 12, 13, 14)
SOURCES = {
    'cmu': SkeletonSource('cmu', 38, (0, 8, 9, 10, 2, 3, 4, 14, 15, 18, 19,
                                      21, 22, 23, 30, 31, 32)),
    'h36m': SkeletonSource('h36m', 32, (0, 1, 2, 3, 6, 7, 8, 12, 13, 14, 15,
                                        17, 18, 19, 25, 26, 27)),
    'k4abt': SkeletonSource('k4abt', 32, _K4ABT_TABLE),
    'zed18': SkeletonSource('zed18', 18, (
        _ZED_PELVIS, 8, 9, 10, 11, 12, 13,
        _zed_on_spine(0.45), _zed_on_spine(0.85), 1, {16: 0.5, 17: 0.5},
        5, 6, 7, 2, 3, 4)),
    # BODY_34 is the k4abt layout and the two heels after it.
    'zed34': SkeletonSource('zed34', 34, _K4ABT_TABLE),
    # BODY_38 has no head joint: the head is the mid-ear point, as for BODY_18.
    'zed38': SkeletonSource('zed38', 38, (0, 19, 21, 23, 18, 20, 22, 1, 3, 4,
                                          {8: 0.5, 9: 0.5}, 12, 14, 16, 13, 15, 17)),
    'coco17': SkeletonSource('coco17', 17, (
        {11: 0.5, 12: 0.5}, 12, 14, 16, 11, 13, 15,
        _coco_on_spine(0.45), _coco_on_spine(0.85), {5: 0.5, 6: 0.5}, {3: 0.5, 4: 0.5},
        5, 7, 9, 6, 8, 10)),
}
# Orbbec Femto body tracking publishes the Azure Kinect layout.
SOURCES['femto'] = SOURCES['k4abt']
# The layouts trackers publish, which the node reads (its joint_layout parameter).
TRACKER_LAYOUTS = ('k4abt', 'femto', 'zed18', 'zed34', 'zed38', 'coco17')

K4ABT_JOINT_NAMES = (
    'PELVIS', 'SPINE_NAVEL', 'SPINE_CHEST', 'NECK', 'CLAVICLE_LEFT', 'SHOULDER_LEFT',
    'ELBOW_LEFT', 'WRIST_LEFT', 'HAND_LEFT', 'HANDTIP_LEFT', 'THUMB_LEFT',
    'CLAVICLE_RIGHT', 'SHOULDER_RIGHT', 'ELBOW_RIGHT', 'WRIST_RIGHT', 'HAND_RIGHT',
    'HANDTIP_RIGHT', 'THUMB_RIGHT', 'HIP_LEFT', 'KNEE_LEFT', 'ANKLE_LEFT', 'FOOT_LEFT',
    'HIP_RIGHT', 'KNEE_RIGHT', 'ANKLE_RIGHT', 'FOOT_RIGHT', 'HEAD', 'NOSE', 'EYE_LEFT',
    'EAR_LEFT', 'EYE_RIGHT', 'EAR_RIGHT',
)
ZED38_JOINT_NAMES = (
    'PELVIS', 'SPINE_1', 'SPINE_2', 'SPINE_3', 'NECK', 'NOSE', 'LEFT_EYE', 'RIGHT_EYE',
    'LEFT_EAR', 'RIGHT_EAR', 'LEFT_CLAVICLE', 'RIGHT_CLAVICLE', 'LEFT_SHOULDER',
    'RIGHT_SHOULDER', 'LEFT_ELBOW', 'RIGHT_ELBOW', 'LEFT_WRIST', 'RIGHT_WRIST', 'LEFT_HIP',
    'RIGHT_HIP', 'LEFT_KNEE', 'RIGHT_KNEE', 'LEFT_ANKLE', 'RIGHT_ANKLE', 'LEFT_BIG_TOE',
    'RIGHT_BIG_TOE', 'LEFT_SMALL_TOE', 'RIGHT_SMALL_TOE', 'LEFT_HEEL', 'RIGHT_HEEL',
    'LEFT_HAND_THUMB_4', 'RIGHT_HAND_THUMB_4', 'LEFT_HAND_INDEX_1', 'RIGHT_HAND_INDEX_1',
    'LEFT_HAND_MIDDLE_4', 'RIGHT_HAND_MIDDLE_4', 'LEFT_HAND_PINKY_1', 'RIGHT_HAND_PINKY_1',
)
COCO17_JOINT_NAMES = (
    'nose', 'left_eye', 'right_eye', 'left_ear', 'right_ear', 'left_shoulder',
    'right_shoulder', 'left_elbow', 'right_elbow', 'left_wrist', 'right_wrist', 'left_hip',
    'right_hip', 'left_knee', 'right_knee', 'left_ankle', 'right_ankle',
)
ZED18_JOINT_NAMES = (
    'NOSE', 'NECK', 'R_SHOULDER', 'R_ELBOW', 'R_WRIST', 'L_SHOULDER', 'L_ELBOW', 'L_WRIST',
    'R_HIP', 'R_KNEE', 'R_ANKLE', 'L_HIP', 'L_KNEE', 'L_ANKLE', 'R_EYE', 'L_EYE', 'R_EAR',
    'L_EAR',
)


def source(name: str) -> SkeletonSource:
    """Look up a skeleton source by name, with a clear error for unknown ones."""
    try:
        return SOURCES[name]
    except KeyError:
        raise ValueError(f'unknown skeleton source {name!r}; known: '
                         f'{", ".join(sorted(SOURCES))}') from None


def bone_lengths(joints: np.ndarray) -> np.ndarray:
    """Lengths [..., 16] of the canonical bones of [..., 17, 3] joints."""
    parents = np.array([p for p, _ in BONES])
    children = np.array([c for _, c in BONES])
    return np.linalg.norm(joints[..., children, :] - joints[..., parents, :], axis=-1)


def mirror(joints: np.ndarray) -> np.ndarray:
    """Left/right mirror image in a frame with y to the left: swap sides, flip y."""
    out = np.array(joints[..., MIRROR_INDEX, :], dtype=float)
    out[..., 1] *= -1.0
    return out
