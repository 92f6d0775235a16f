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
from typing import Dict, Mapping, Sequence, Tuple, Union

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
    # The source's own joint names (the trackers'), which place its joints on a body.
    joint_names: Sequence[str] = ()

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
    def canonical_of_joint(self) -> np.ndarray:
        """
        Return the canonical joint [num_joints] each source joint sits at, or nearest.

        A joint the table takes alone is that canonical joint; the others go by name
        (``_nearest_canonical``: the face to the head, a hand to its wrist, a foot to its
        ankle, a clavicle to the neck). Needs ``joint_names``.
        """
        if len(self.joint_names) != self.num_joints:
            raise ValueError(f'{self.name}: no joint names to place its joints by')
        direct = {entry: canonical for canonical, entry in enumerate(self.table)
                  if not isinstance(entry, Mapping)}
        return np.array([direct[j] if j in direct else _nearest_canonical(self.name, name)
                         for j, name in enumerate(self.joint_names)])

    def from_canonical(self, joints: np.ndarray) -> np.ndarray:
        """Place [..., num_joints, 3] source joints on [..., 17, 3] canonical bodies."""
        return np.asarray(joints)[..., self.canonical_of_joint, :]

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


# Source joints the canonical skeleton lacks, by a word of their name: where they sit.
_NEAREST_BY_WORD = {'nose': 'head', 'eye': 'head', 'ear': 'head', 'head': 'head',
                    'clavicle': 'neck', 'neck': 'neck', 'spine': 'spine',
                    'hand': 'wrist', 'handtip': 'wrist', 'thumb': 'wrist', 'index': 'wrist',
                    'middle': 'wrist', 'pinky': 'wrist',
                    'foot': 'ankle', 'toe': 'ankle', 'heel': 'ankle'}
_SIDES = {'left': 'l', 'l': 'l', 'right': 'r', 'r': 'r'}


def _nearest_canonical(source: str, name: str) -> int:
    """Return the canonical joint a source joint of this name sits nearest."""
    words = name.lower().split('_')
    side = next((_SIDES[w] for w in words if w in _SIDES), None)
    part = next((_NEAREST_BY_WORD[w] for w in words if w in _NEAREST_BY_WORD), None)
    if part is None:
        raise ValueError(f'{source}: no canonical joint near {name!r}')
    sided = f'{side}_{part}'
    return JOINT_INDEX[sided if sided in JOINT_INDEX else part]


def _entry_weights(entry: TableEntry) -> Dict[int, float]:
    if isinstance(entry, Mapping):
        return {int(k): float(v) for k, v in entry.items()}
    return {int(entry): 1.0}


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
ZED34_JOINT_NAMES = (
    'PELVIS', 'NAVAL_SPINE', 'CHEST_SPINE', 'NECK', 'LEFT_CLAVICLE', 'LEFT_SHOULDER',
    'LEFT_ELBOW', 'LEFT_WRIST', 'LEFT_HAND', 'LEFT_HANDTIP', 'LEFT_THUMB', 'RIGHT_CLAVICLE',
    'RIGHT_SHOULDER', 'RIGHT_ELBOW', 'RIGHT_WRIST', 'RIGHT_HAND', 'RIGHT_HANDTIP',
    'RIGHT_THUMB', 'LEFT_HIP', 'LEFT_KNEE', 'LEFT_ANKLE', 'LEFT_FOOT', 'RIGHT_HIP',
    'RIGHT_KNEE', 'RIGHT_ANKLE', 'RIGHT_FOOT', 'HEAD', 'NOSE', 'LEFT_EYE', 'LEFT_EAR',
    'RIGHT_EYE', 'RIGHT_EAR', 'LEFT_HEEL', 'RIGHT_HEEL',
)
ZED18_JOINT_NAMES = (
    'NOSE', 'NECK', 'R_SHOULDER', 'R_ELBOW', 'R_WRIST', 'L_SHOULDER', 'L_ELBOW', 'L_WRIST',
    'R_HIP', 'R_KNEE', 'R_ANKLE', 'L_HIP', 'L_KNEE', 'L_ANKLE', 'R_EYE', 'L_EYE', 'R_EAR',
    'L_EAR',
)


# Where the reference body's torso joints sit on the line from the mid-hip point to the
# mid-shoulder point, as fractions of it (medians over the CMU train files; the pelvis
# 10 cm above the mid-hip point, the neck above the shoulders: test_skeleton.py checks
# them). Trackers without these joints (COCO-17, ZED BODY_18) get them there, where the
# network learned them: a pelvis at the mid-hip point cost 12-14 % at 1 s in the world
# frame on validation (docs/MODEL.md: trackers without a pelvis).
TORSO_FRACTIONS = {'pelvis': 0.27, 'spine': 0.57, 'thorax': 0.87, 'neck': 1.32}


def _on_torso(hips: Sequence[int], shoulders: Sequence[int], joint: str) -> Dict[int, float]:
    """Weigh source joints for a torso joint on the mid-hip to mid-shoulder line."""
    t = TORSO_FRACTIONS[joint]
    weights = {h: (1.0 - t) / len(hips) for h in hips}
    weights.update({s: t / len(shoulders) for s in shoulders})
    return weights


def _torso(hips: Sequence[int], shoulders: Sequence[int]) -> Tuple[Dict[int, float], ...]:
    """Return the table entries of pelvis, spine, thorax and neck, built on the torso line."""
    return tuple(_on_torso(hips, shoulders, j) for j in ('pelvis', 'spine', 'thorax', 'neck'))


# ZED BODY_18 order: NOSE, NECK, R_SHOULDER, R_ELBOW, R_WRIST, L_SHOULDER, L_ELBOW,
# L_WRIST, R_HIP, R_KNEE, R_ANKLE, L_HIP, L_KNEE, L_ANKLE, R_EYE, L_EYE, R_EAR, L_EAR.
# Its NECK is the mid-shoulder point.
_ZED18_PELVIS, _ZED18_SPINE, _ZED18_THORAX, _ZED18_NECK = _torso((8, 11), (1,))
# COCO-17 (most 2D keypoint detectors, lifted to 3D): NOSE, L_EYE, R_EYE, L_EAR, R_EAR,
# L_SHOULDER, R_SHOULDER, L_ELBOW, R_ELBOW, L_WRIST, R_WRIST, L_HIP, R_HIP, L_KNEE,
# R_KNEE, L_ANKLE, R_ANKLE.
_COCO_PELVIS, _COCO_SPINE, _COCO_THORAX, _COCO_NECK = _torso((11, 12), (5, 6))
_K4ABT_TABLE = (0, 22, 23, 24, 18, 19, 20, 1, 2, 3, 26, 5, 6, 7, 12, 13, 14)
SOURCES = {
    'cmu': SkeletonSource('cmu', 38, (0, 8, 9, 10, 2, 3, 4, 14, 15, 18, 19,
                                      21, 22, 23, 30, 31, 32)),
    'h36m': SkeletonSource('h36m', 32, (0, 1, 2, 3, 6, 7, 8, 12, 13, 14, 15,
                                        17, 18, 19, 25, 26, 27)),
    'k4abt': SkeletonSource('k4abt', 32, _K4ABT_TABLE, K4ABT_JOINT_NAMES),
    'zed18': SkeletonSource('zed18', 18, (
        _ZED18_PELVIS, 8, 9, 10, 11, 12, 13,
        _ZED18_SPINE, _ZED18_THORAX, _ZED18_NECK, {16: 0.5, 17: 0.5},
        5, 6, 7, 2, 3, 4), ZED18_JOINT_NAMES),
    # BODY_34 is the k4abt layout and the two heels after it.
    'zed34': SkeletonSource('zed34', 34, _K4ABT_TABLE, ZED34_JOINT_NAMES),
    # BODY_38 has no head joint: the head is the mid-ear point, as for BODY_18.
    'zed38': SkeletonSource('zed38', 38, (0, 19, 21, 23, 18, 20, 22, 1, 3, 4,
                                          {8: 0.5, 9: 0.5}, 12, 14, 16, 13, 15, 17),
                            ZED38_JOINT_NAMES),
    'coco17': SkeletonSource('coco17', 17, (
        _COCO_PELVIS, 12, 14, 16, 11, 13, 15,
        _COCO_SPINE, _COCO_THORAX, _COCO_NECK, {3: 0.5, 4: 0.5},
        5, 7, 9, 6, 8, 10), COCO17_JOINT_NAMES),
}
# Orbbec Femto body tracking publishes the Azure Kinect layout.
SOURCES['femto'] = SOURCES['k4abt']
# The layouts trackers publish, which the node reads (its joint_layout parameter).
TRACKER_LAYOUTS = ('k4abt', 'femto', 'zed18', 'zed34', 'zed38', 'coco17')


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
