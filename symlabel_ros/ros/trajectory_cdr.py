# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Serialise the forecast as a trajectory_msgs/MultiDOFJointTrajectory straight from arrays.

The rclpy message of 8 persons holds 50 points of 136 Transforms, about 7,000 Python
objects: building it took 39 ms of each forecast, more than the inference. Publishers
(and rosbag2) take serialised bytes too, so this module writes the CDR (XCDR1, little
endian, as ROS 2 serialises it) with numpy: one block of doubles per point.
"""

import struct
from typing import Sequence

import numpy as np

from symlabel_ros.skeleton import JOINT_NAMES

_ENCAPSULATION = b'\x00\x01\x00\x00'   # CDR little endian
_U32 = struct.Struct('<I')
_TIME = struct.Struct('<iI')
# A Transform is translation (x, y, z) and rotation (x, y, z, w): the identity rotation.
_IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


class _Writer:
    """Bytes with CDR alignment, counted from the end of the encapsulation header."""

    def __init__(self):
        self.parts, self.size = [_ENCAPSULATION], 0

    def align(self, size: int) -> None:
        pad = -self.size % size
        if pad:
            self.write(b'\x00' * pad)

    def write(self, data: bytes) -> None:
        self.parts.append(data)
        self.size += len(data)

    def string(self, text: str) -> None:
        data = text.encode() + b'\x00'
        self.align(4)
        self.write(_U32.pack(len(data)) + data)

    def count(self, n: int) -> None:
        self.align(4)
        self.write(_U32.pack(n))

    def time(self, seconds: float) -> None:
        nanoseconds = int(round(seconds * 1e9))
        self.align(4)
        self.write(_TIME.pack(*divmod(nanoseconds, 1_000_000_000)))


def trajectory_cdr(header, person_ids: Sequence[int], poses: np.ndarray,
                   times: np.ndarray) -> bytes:
    """
    Serialise joints "<person>/<joint>", one point per future frame ``times`` [H] s ahead.

    ``poses`` [P, H, 17, 3]; ``header`` anything with frame_id and stamp.sec / nanosec.
    """
    persons, frames = poses.shape[:2]
    out = _Writer()
    out.write(_TIME.pack(header.stamp.sec, header.stamp.nanosec))
    out.string(header.frame_id)
    out.count(persons * len(JOINT_NAMES))
    for pid in person_ids:
        for joint in JOINT_NAMES:
            out.string(f'{pid}/{joint}')
    transforms = np.empty((frames, persons * len(JOINT_NAMES), 7), '<f8')
    transforms[..., :3] = np.swapaxes(poses, 0, 1).reshape(frames, -1, 3)
    transforms[..., 3:] = _IDENTITY
    out.count(frames)
    for block, t in zip(transforms, times):
        out.count(len(block))
        if len(block):
            out.align(8)
            out.write(block.tobytes())
        out.count(0)   # velocities
        out.count(0)   # accelerations
        out.time(float(t))
    return b''.join(out.parts)
