# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Serialise the forecast as a trajectory_msgs/MultiDOFJointTrajectory straight from arrays.

The rclpy message of 8 persons holds 50 points of 136 Transforms, about 7,000 Python
objects: building it took 39 ms of each forecast, more than the inference. Publishers
(and rosbag2) take serialised bytes too, so this module writes the CDR (XCDR1, little
endian, as ROS 2 serialises it) with numpy: one block of doubles per point.
"""

from typing import Sequence

import numpy as np

from symlabel_ros.ros.cdr_writer import CdrWriter
from symlabel_ros.skeleton import JOINT_NAMES

# A Transform is translation (x, y, z) and rotation (x, y, z, w): the identity rotation.
_IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


def trajectory_cdr(header, person_ids: Sequence[int], poses: np.ndarray,
                   times: np.ndarray) -> bytes:
    """
    Serialise joints "<person>/<joint>", one point per future frame ``times`` [H] s ahead.

    ``poses`` [P, H, 17, 3]; ``header`` anything with frame_id and stamp.sec / nanosec.
    """
    persons, frames = poses.shape[:2]
    out = CdrWriter()
    out.header(header)
    out.count(persons * len(JOINT_NAMES))
    for pid in person_ids:
        for joint in JOINT_NAMES:
            out.string(f'{pid}/{joint}')
    transforms = np.empty((frames, persons * len(JOINT_NAMES), 7), '<f8')
    transforms[..., :3] = np.swapaxes(poses, 0, 1).reshape(frames, -1, 3)
    transforms[..., 3:] = _IDENTITY
    out.count(frames)
    for block, t in zip(transforms, times):
        out.sequence(block, '<f8')
        out.count(0)   # velocities
        out.count(0)   # accelerations
        out.duration(float(t))
    return out.data()
