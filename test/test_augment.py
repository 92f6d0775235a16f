# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The body, frame, noise and stillness changes of training and the robust protocol."""

import numpy as np
import pytest

from symlabel_ros import augment, body, dataset
from symlabel_ros.training import TrainConfig


@pytest.fixture(scope='module')
def windows(cmu_root):
    sequences = {s.name: s.joints for s in dataset.load_cmu(cmu_root, 'test')}
    return np.stack([sequences['walking_1'][:100], sequences['jumping_1'][300:400]])


def test_bone_scaling_gives_the_asked_lengths(windows):
    factors = np.linspace(0.85, 1.15, 16)[None].repeat(2, 0)
    out = augment.scale_bones(windows, factors)
    np.testing.assert_allclose(body.bone_vectors(out)[1],
                               (body.person_bones(windows) * factors)[:, None].repeat(100, 1),
                               atol=1e-9)


def test_joint_offsets_move_only_the_placed_joints(windows):
    offsets = np.zeros((2, 17, 3))
    offsets[:, augment.PLACED_JOINTS] = [0.03, -0.02, 0.01]
    out = augment.offset_joints(windows, offsets)
    moved = np.linalg.norm(out - windows, axis=-1)
    np.testing.assert_allclose(moved[:, :, list(augment.PLACED_JOINTS)],
                               np.linalg.norm([0.03, -0.02, 0.01]), atol=1e-9)
    others = [j for j in range(17) if j not in augment.PLACED_JOINTS]
    assert np.abs(moved[:, :, others]).max() == 0.0


def test_rotation_keeps_distances_and_tilts_by_the_angle(windows):
    about = augment.anchor(windows, 49)
    out = augment.tilt(windows, 5.0, np.random.default_rng(0), about)
    np.testing.assert_allclose(np.linalg.norm(out - about[:, None, None], axis=-1),
                               np.linalg.norm(windows - about[:, None, None], axis=-1))
    up = windows[:, 49, 10] - windows[:, 49, 0]
    up_tilted = out[:, 49, 10] - out[:, 49, 0]
    angle = np.degrees(np.arccos(np.clip(
        (up * up_tilted).sum(-1) / np.linalg.norm(up, axis=-1) ** 2, -1, 1)))
    assert np.all(angle < 5.0 + 1e-6) and np.all(angle > 0.5)


def test_idle_people_barely_move(windows):
    still = augment.hold_still(windows, 49, 0.005, np.random.default_rng(0))
    assert np.abs(still - still[:, :1]).max() <= 0.01 + 1e-9
    np.testing.assert_allclose(still[:, 0] - still[:, 0, :1], windows[:, 49] - windows[:, 49, :1])


def test_slow_tracker_drift_wanders_centimetres_unseen_by_the_noise_estimate(windows):
    still = augment.hold_still(windows, 49, 0.0, np.random.default_rng(0))
    drifted = augment.drift(still, 0.01, 0.2, np.random.default_rng(1))
    error = drifted - still
    assert 0.008 < error.std() < 0.012, 'about 1 cm per coordinate'
    assert body.tracker_noise(drifted[:, :50]).max() < body.NOISE_LOW_M, 'the noise test misses it'
    one_second = np.linalg.norm(error[:, 50:] - error[:, :50], axis=-1)
    assert np.median(one_second) > 0.01, 'but not over a second'


def test_people_who_start_moving_stood_still_before(windows):
    out = augment.start_moving(windows, 50, 0.1)
    assert np.array_equal(out[:, :45], np.repeat(windows[:, :1], 45, axis=1))
    assert np.array_equal(out[:, 45:], windows[:, :55])


def test_dropped_frames_are_filled_in_from_their_neighbours(windows):
    out = augment.resampled_input(windows, 50, 50.0, 0.0, np.random.default_rng(0), 0.3)
    # A few frames lost at 50 Hz, linearly interpolated: millimetres, the rest untouched.
    changed = np.abs(out[:, :50] - windows[:, :50]).max(axis=(2, 3)) > 1e-9
    assert 0.1 < changed.mean() < 0.5
    assert np.abs(out[:, :50] - windows[:, :50]).max() < 0.05
    np.testing.assert_allclose(out[:, 49], windows[:, 49], atol=1e-9)
    assert np.array_equal(out[:, 50:], windows[:, 50:])


def test_a_30_hz_tracker_delivers_nearly_the_same_history(windows):
    out = augment.resampled_input(windows, 50, 30.0, 0.005, np.random.default_rng(0))
    # Linear interpolation between 30 Hz samples, stamps 5 ms off: centimetres at most.
    assert np.abs(out[:, :50] - windows[:, :50]).max() < 0.05
    np.testing.assert_allclose(out[:, 49], windows[:, 49], atol=1e-9)
    assert np.array_equal(out[:, 50:], windows[:, 50:])


def test_training_augmentation_draws_other_bodies_and_idle_people(windows):
    cfg = TrainConfig(body_scale_range=[0.6, 1.2], bone_scale=0.15, joint_offset_m=0.025,
                      tilt_max_deg=5.0, idle_share=0.5)
    many = np.repeat(windows, 20, axis=0)
    out, still = augment.augment_windows(many, 50, cfg, np.random.default_rng(0))
    sizes = body.body_size(body.person_bones(out))
    assert sizes.min() < 0.75 * sizes.max(), 'bodies of many sizes'
    assert 0.3 < still.mean() < 0.7
    motion = np.abs(np.diff(out[:, :, 0], axis=1)).max(axis=(1, 2))
    assert motion[still].max() < 0.002 < motion[~still].min()
