# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Loaders for the expmap motion-capture text formats (CMU-Mocap, Human3.6M).

Both formats are one frame a line: root position, then one exponential map per joint.
Forward kinematics follows the datasets' own rules (row vectors, Rodrigues); the
result is converted to the canonical skeleton in metres with REP 103 axes.
"""

from dataclasses import dataclass
import json
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from symlabel_ros import skeleton as sk

# Both trees use y up, x to the person's left and z forward in the rest pose.
# REP 103 wants x forward, y left, z up: a cyclic permutation, so a proper rotation.
_TO_REP103 = np.array([[0.0, 0.0, 1.0],
                       [1.0, 0.0, 0.0],
                       [0.0, 1.0, 0.0]])

CMU_UNIT_M = 0.0254 / 0.45  # 1 ASF unit = 1/0.45 inch
H36M_UNIT_M = 0.001


class DataFileError(ValueError):
    """A motion or label file that cannot be read; the message names file and line."""


@dataclass(frozen=True)
class KinematicTree:
    """A dataset's kinematic tree as its skeleton.json describes it."""

    joint_names: Sequence[str]
    parents: np.ndarray
    offsets: np.ndarray
    unit_m: float
    frame_rate: float
    source: str

    @property
    def columns(self) -> int:
        return 3 + 3 * len(self.parents)

    @classmethod
    def from_json(cls, path, unit_m: float, source: str) -> 'KinematicTree':
        info = json.loads(Path(path).read_text())
        return cls(tuple(info['joint_names']), np.array(info['parents']),
                   np.array(info['offsets'], dtype=float), unit_m,
                   float(info['frame_rate_hz']), source)


@dataclass
class Clip:
    """A motion clip on the canonical skeleton: joints [F, 17, 3] in metres, REP 103."""

    joints: np.ndarray
    rate: float
    name: str = ''
    action: str = ''

    @property
    def duration(self) -> float:
        return (len(self.joints) - 1) / self.rate

    @property
    def times(self) -> np.ndarray:
        return np.arange(len(self.joints)) / self.rate


def rodrigues(r: np.ndarray) -> np.ndarray:
    """Rotation matrices [..., 3, 3] of exponential maps [..., 3]."""
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    k = np.divide(r, angle, out=np.zeros_like(r), where=angle > 1e-12)
    kx, ky, kz = k[..., 0], k[..., 1], k[..., 2]
    zero = np.zeros_like(kx)
    big_k = np.stack([np.stack([zero, -kz, ky], -1),
                      np.stack([kz, zero, -kx], -1),
                      np.stack([-ky, kx, zero], -1)], -2)
    s = np.sin(angle)[..., None]
    c = np.cos(angle)[..., None]
    eye = np.broadcast_to(np.eye(3), big_k.shape)
    return eye + s * big_k + (1.0 - c) * (big_k @ big_k)


def forward_kinematics(frames: np.ndarray, tree: KinematicTree) -> np.ndarray:
    """Joint positions [F, J, 3] in the tree's own units and axes."""
    num = len(tree.parents)
    rot = rodrigues(frames[:, 3:].reshape(len(frames), num, 3))
    glob = [None] * num
    pos = np.zeros((len(frames), num, 3))
    for i, parent in enumerate(tree.parents):
        if parent < 0:
            glob[i] = rot[:, i]
            pos[:, i] = tree.offsets[i] + frames[:, :3]
        else:
            pos[:, i] = tree.offsets[i] @ glob[parent] + pos[:, parent]
            glob[i] = rot[:, i] @ glob[parent]
    return pos


def read_numeric_table(path, columns: int) -> np.ndarray:
    """Read a comma- or space-separated table; errors name the file and line."""
    path = Path(path)
    lines = path.read_text().splitlines()
    rows = []
    for number, line in enumerate(lines, start=1):
        text = line.strip().rstrip(',')
        if not text:
            continue
        fields = text.replace(',', ' ').split()
        if len(fields) != columns:
            raise DataFileError(f'{path}:{number}: expected {columns} values, '
                                f'found {len(fields)}')
        try:
            rows.append(np.array(fields, dtype=float))
        except ValueError:
            bad = next(f for f in fields if not _is_float(f))
            raise DataFileError(f'{path}:{number}: not a number: {bad!r}') from None
    if not rows:
        raise DataFileError(f'{path}: empty file, no frames')
    return np.stack(rows)


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def tree_to_canonical(positions: np.ndarray, tree: KinematicTree) -> np.ndarray:
    """Source-tree positions to canonical joints in metres with REP 103 axes."""
    canonical = sk.source(tree.source).to_canonical(positions)
    return (canonical * tree.unit_m) @ _TO_REP103.T


def load_expmap(path, tree: KinematicTree, action: str = '') -> Clip:
    """Load one expmap text file as a canonical clip (without a leading rest pose)."""
    frames = without_rest_pose(read_numeric_table(path, tree.columns))
    joints = tree_to_canonical(forward_kinematics(frames, tree), tree)
    return Clip(joints, tree.frame_rate, Path(path).stem, action)


def without_rest_pose(frames: np.ndarray) -> np.ndarray:
    """
    Drop the leading rows that hold the skeleton's rest pose, when motion follows.

    Every CMU file opens with one: root rotation exactly zero, the limbs in the ASF's
    rest angles, 0.4-0.5 m from the next frame's joints. It is no motion of the person.
    """
    moving = np.flatnonzero(np.any(frames[:, 3:6] != 0.0, axis=1))
    return frames[moving[0]:] if len(moving) else frames


def cmu_tree(data_root) -> KinematicTree:
    """Read the CMU-Mocap tree from the data set's skeleton.json."""
    return KinematicTree.from_json(Path(data_root) / 'skeleton.json', CMU_UNIT_M, 'cmu')


def h36m_tree(skeleton_json) -> KinematicTree:
    """Read the Human3.6M tree from its skeleton.json."""
    return KinematicTree.from_json(skeleton_json, H36M_UNIT_M, 'h36m')


def read_label_file(path, num_labels: int = 11) -> np.ndarray:
    """Read a frame-wise one-hot label file (the authors' H3.6M format) as label ids."""
    table = read_numeric_table(path, num_labels)
    bad = np.flatnonzero(np.abs(table.sum(axis=1) - 1.0) > 1e-3)
    if len(bad):
        raise DataFileError(f'{path}:{bad[0] + 1}: a frame must have exactly one label')
    return table.argmax(axis=1)


def h36m_label_names(skeleton_json) -> Sequence[str]:
    """Return the authors' 11 frame-wise label names, in file order."""
    return tuple(json.loads(Path(skeleton_json).read_text())['labels11'])


def load_h36m_labelled(motion_path, label_path: Optional[str], skeleton_json):
    """Load a Human3.6M clip with its frame-wise labels (None without a label file)."""
    clip = load_expmap(motion_path, h36m_tree(skeleton_json))
    if label_path is None:
        return clip, None
    labels = read_label_file(label_path, len(h36m_label_names(skeleton_json)))
    if len(labels) != len(clip.joints):
        raise DataFileError(f'{label_path}: {len(labels)} label frames for '
                            f'{len(clip.joints)} motion frames in {motion_path}')
    return clip, labels
