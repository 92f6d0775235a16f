# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The heading-aligned model frame."""

import numpy as np

from symlabel_ros import dataset
from symlabel_ros.augment import turn_about_z
from symlabel_ros.model_frame import ModelFrame


def test_round_trip_and_facing(cmu_root):
    seq = dataset.load_cmu(cmu_root, 'test')[4]  # test/walking/walking_1
    world = turn_about_z(seq.joints[:60], 2.0, [3.0, -1.0, 0.25])
    frame = ModelFrame.from_pose(world[None, -1])
    local = frame.to_model(world[None])
    np.testing.assert_allclose(frame.to_world(local)[0], world, atol=1e-12)
    pelvis = local[0, :, 0]
    assert np.allclose(pelvis[-1, :2], 0.0) and abs(pelvis[-1, 2] - 1.25) < 0.2
    # The walker moved towards +x in the model frame: earlier frames lie behind.
    assert pelvis[0, 0] < -0.5 and abs(pelvis[0, 1]) < 0.2


def test_frame_ignores_world_yaw_and_offset(cmu_root):
    seq = dataset.load_cmu(cmu_root, 'test')[0]
    pose = seq.joints[:10]
    a = ModelFrame.from_pose(pose[None, -1]).to_model(pose[None])
    moved = turn_about_z(pose, -1.3, [0.5, 7.0, 0.0])
    b = ModelFrame.from_pose(moved[None, -1]).to_model(moved[None])
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_a_turned_frame_sees_the_person_turned_the_other_way(cmu_root):
    # Training shows each window from a random heading this way (training.py).
    pose = dataset.load_cmu(cmu_root, 'test')[0].joints[:10]
    frame = ModelFrame.from_pose(pose[None, -1])
    turned = frame.turned(np.array([0.7]))
    expected = turn_about_z(frame.to_model(pose[None])[0], -0.7, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(turned.to_model(pose[None])[0], expected, atol=1e-12)
    np.testing.assert_allclose(turned.to_world(turned.to_model(pose[None])), pose[None],
                               atol=1e-12)
