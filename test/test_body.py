# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The person frame: what the network sees does not depend on the frame or the body."""

import numpy as np
import pytest

from symlabel_ros import augment, body, dataset, skeleton


@pytest.fixture(scope='module')
def histories(cmu_root):
    """Observed 50-frame windows of a walker, a jumper and a soccer player."""
    sequences = {s.name: s.joints for s in dataset.load_cmu(cmu_root, 'test')}
    return np.stack([sequences['walking_1'][:50], sequences['jumping_1'][100:150],
                     sequences['soccer_1'][150:200]])


def test_reference_body_is_the_cmu_body(cmu_root):
    joints = np.concatenate([s.joints for s in dataset.load_cmu(cmu_root, 'train')])
    measured = np.median(skeleton.bone_lengths(joints), axis=0)
    twin = skeleton.MIRROR_INDEX[[c for _, c in skeleton.BONES]]
    order = [[c for _, c in skeleton.BONES].index(t) for t in twin]
    symmetric = 0.5 * (measured + measured[order])
    np.testing.assert_allclose(body.REFERENCE_BONES, symmetric, atol=1e-3)


@pytest.mark.parametrize('yaw, shift', [(0.0, (0.0, 0.0, 1.5)), (0.0, (0.0, 0.0, -0.9)),
                                        (1.3, (5.0, -2.0, 0.0)), (-2.8, (-1.0, 30.0, 0.4))])
def test_the_frame_does_not_change_what_the_network_sees(histories, yaw, shift):
    moved = augment.turn_about_z(histories, yaw, shift)
    a = body.PersonFrame.from_history(histories).to_model(histories)
    b = body.PersonFrame.from_history(moved).to_model(moved)
    np.testing.assert_allclose(a, b, atol=1e-9)


@pytest.mark.parametrize('scale', [0.6, 0.8, 1.2])
def test_a_smaller_or_larger_body_is_seen_as_the_reference_body(histories, scale):
    scaled = augment.scale_body(histories, scale, np.array([[1.0, 2.0, -0.5]] * 3))
    a = body.PersonFrame.from_history(histories).to_model(histories)
    b = body.PersonFrame.from_history(scaled).to_model(scaled)
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_every_body_reaches_the_network_on_the_reference_bones(histories):
    factors = np.random.default_rng(0).uniform(0.85, 1.15, (3, 16))
    other = augment.scale_bones(histories, factors)
    local = body.PersonFrame.from_history(other).to_model(other)
    lengths = body.bone_vectors(local)[1]
    np.testing.assert_allclose(lengths, np.broadcast_to(body.REFERENCE_BONES, lengths.shape),
                               atol=1e-9)


def test_a_rig_with_another_spine_walks_at_its_own_speed(histories):
    """Spine points placed elsewhere (Human3.6M's spine is twice CMU's) change no path."""
    factors = np.ones((3, 16))
    spine = [i for i, (_, c) in enumerate(skeleton.BONES)
             if skeleton.JOINT_NAMES[c] in ('spine', 'thorax')]
    factors[:, spine] = 2.0
    same = augment.scale_bones(histories, np.ones((3, 16)))   # on the median bones too
    other = augment.scale_bones(histories, factors)
    a = body.PersonFrame.from_history(same).to_model(same)
    b = body.PersonFrame.from_history(other).to_model(other)
    np.testing.assert_allclose(b[:, :, 0], a[:, :, 0], atol=1e-9)


def test_forecasts_come_back_on_the_persons_own_bones(histories):
    other = augment.scale_bones(histories, np.full((3, 16), 1.1))
    frame = body.PersonFrame.from_history(other)
    world = frame.to_world(frame.to_model(other))
    np.testing.assert_allclose(body.bone_vectors(world)[1],
                               np.broadcast_to(frame.bones[:, None], (3, 50, 16)), atol=1e-9)
    # Directions and the pelvis path survive the round trip.
    np.testing.assert_allclose(world[:, :, 0], other[:, :, 0], atol=1e-9)
    np.testing.assert_allclose(body.bone_vectors(world)[0], body.bone_vectors(other)[0],
                               atol=1e-9)


def test_floor_comes_from_the_ankles_not_from_z_zero(histories):
    raised = histories + np.array([0.0, 0.0, 0.9])
    np.testing.assert_allclose(body.floor_height(raised), body.floor_height(histories) + 0.9)
    frame = body.PersonFrame.from_history(raised)
    np.testing.assert_allclose(frame.rigid.origin[:, 2], body.floor_height(raised))
    # CMU ankles stand about 5-10 cm above CMU's floor.
    assert np.all(np.abs(body.floor_height(histories) - 0.07) < 0.06)


def test_a_still_forecast_starts_exactly_at_the_observed_pose(histories):
    frame = body.PersonFrame.from_history(histories)
    local = frame.to_model(histories)
    held = np.repeat(local[:, -1:], 100, axis=1)
    future = body.forecast_to_world(frame, histories, local, held)
    # One frame (20 ms) on, it has moved on at the observed velocity only.
    pull = np.exp(-0.02 / body.VELOCITY_S)
    step = (histories[:, -1] - histories[:, -1 - body.VELOCITY_FRAMES]) / body.VELOCITY_FRAMES
    np.testing.assert_allclose(future[:, 0], histories[:, -1] + pull * step, atol=1e-9)
    # Then it settles onto the person's median bones.
    np.testing.assert_allclose(body.bone_vectors(future[:, -1])[1], frame.bones, atol=1e-3)


def _gliding(histories, velocity):
    """Carry the last observed pose of each history along at ``velocity`` (m/s)."""
    times = (np.arange(50) - 49) * 0.02
    return histories[:, -1:] + times[None, :, None, None] * np.asarray(velocity)


def test_under_tracker_noise_a_forecast_starts_from_the_smoothed_pose(histories):
    steady = _gliding(histories, [0.8, 0.3, 0.0])
    noisy = augment.jitter(steady, 0.015, np.random.default_rng(1))
    frame = body.PersonFrame.from_history(noisy)
    local = frame.to_model(noisy)
    held = np.repeat(local[:, -1:], 50, axis=1)
    start = body.forecast_to_world(frame, noisy, local, held)[:, 0]
    np.testing.assert_allclose(start, body.current_pose(noisy, np.zeros(3))[:, 0], atol=1e-9)
    # Nearer where the person is than the noisy last frame.
    off_start = np.linalg.norm(start - steady[:, -1], axis=-1).mean()
    off_last = np.linalg.norm(noisy[:, -1] - steady[:, -1], axis=-1).mean()
    assert off_start < 0.8 * off_last


def test_forecast_feet_never_go_below_the_observed_lowest_ankle(histories):
    frame = body.PersonFrame.from_history(histories)
    local = frame.to_model(histories)
    sunk = local[:, -1:].repeat(20, axis=1)
    sunk[:, :, :, 2] -= np.linspace(0, 0.5, 20)[None, :, None]
    future = body.forecast_to_world(frame, histories, local, sunk)
    lowest = future[..., body.ANKLES, 2].min(-1)
    assert np.all(lowest >= body.lowest_ankle(histories)[:, None] - 1e-9)


def test_long_forecasts_settle_and_never_run_away(histories):
    frame = body.PersonFrame.from_history(histories)
    local = frame.to_model(histories)
    # A network that runs away: the pelvis accelerates to 20 m/s, the pose twists.
    runaway = np.repeat(local[:, -1:], 200, axis=1)
    times = np.arange(1, 201) * 0.02
    runaway[..., 0] += (5.0 * times ** 2)[None, :, None]
    runaway[..., 1:, 1] += (0.3 * times)[None, :, None]
    settled = body.settle(runaway, local)
    np.testing.assert_allclose(settled[:, :40, 1:] - settled[:, :40, :1],
                               runaway[:, :40, 1:] - runaway[:, :40, :1], atol=1e-12)
    steps = np.linalg.norm(np.diff(settled[:, :, 0, :2], axis=1), axis=-1)
    observed = np.linalg.norm(np.diff(local[:, :, 0, :2], axis=1), axis=-1).max(1)
    limit = np.maximum(body.SPEED_MARGIN * observed, body.MIN_SPEED_M_S * 0.02)
    assert np.all(steps <= limit[:, None] + 1e-9)
    # At 4 s the pose has gone most of the way to the observed mean pose.
    mean_pose = (local - local[:, :, :1]).mean(1)
    left = np.exp(-(4.0 - body.TRAINED_HORIZON_S) / body.SETTLE_S)
    np.testing.assert_allclose(settled[:, -1] - settled[:, -1, :1] - mean_pose,
                               left * (runaway[:, -1] - runaway[:, -1, :1] - mean_pose),
                               atol=1e-9)
    assert left < 0.25
    # Up to the trained horizon nothing changes.
    short = runaway[:, :50]
    assert body.settle(short, local) is short


def test_people_standing_still_are_told_from_people_moving(histories):
    moving = body.stillness_gate(histories)
    assert np.all(moving == 1.0), 'walking, jumping and playing soccer move'
    rng = np.random.default_rng(0)
    still = augment.hold_still(histories, 49, 0.005, rng)
    assert np.all(body.stillness_gate(augment.jitter(still, 0.003, rng)) == 0.0)
    swaying = augment.hold_still(histories, 49, 0.02, rng)
    through_markerless = augment.drift(swaying, 0.01, 0.2, rng)
    assert np.all(body.stillness_gate(through_markerless) < 0.5), 'slow tracker error'
    assert np.all(body.departure(through_markerless) < body.LEAVING_M)
    # Setting off from a standstill: 0.2 s of motion is motion; a walker 0.1 s after the
    # start is told by the departure, while the range alone would still hold them.
    assert np.all(body.stillness_gate(augment.start_moving(histories, 50, 0.2)) == 1.0)
    walker = augment.start_moving(histories[:1], 50, 0.1)
    assert body.motion_range(walker)[0] < body.STILL_M + 0.1 * (body.MOVING_M - body.STILL_M)
    assert body.stillness_gate(walker)[0] > 0.5
    frame = body.PersonFrame.from_history(still)
    local = frame.to_model(still)
    wandering = local[:, -1:] + np.linspace(0, 1, 50)[None, :, None, None]  # 1 m in 1 s
    future = body.forecast_to_world(frame, still, local, wandering)
    np.testing.assert_allclose(future, np.repeat(still[:, -1:], 50, axis=1), atol=1e-9)


@pytest.mark.parametrize('sigma', [0.005, 0.01, 0.015, 0.02])
def test_tracker_noise_is_measured_from_the_history(histories, sigma):
    noisy = augment.jitter(histories, sigma, np.random.default_rng(3))
    np.testing.assert_allclose(body.tracker_noise(noisy), sigma, rtol=0.15)
    assert np.all(body.tracker_noise(histories) < body.NOISE_LOW_M), 'mocap is clean'


def test_the_first_frames_keep_the_observed_velocity(histories):
    gliding = _gliding(histories, [1.2, -0.5, 0.0])
    frame = body.PersonFrame.from_history(gliding)
    local = frame.to_model(gliding)
    halted = np.repeat(local[:, -1:], 50, axis=1)     # a network that stops at once
    future = body.forecast_to_world(frame, gliding, local, halted)
    ahead = future[:, :, 0, :2] - gliding[:, -1:, 0, :2]
    expected = np.exp(-0.02 / body.VELOCITY_S) * 0.02 * np.array([1.2, -0.5])
    np.testing.assert_allclose(ahead[:, 0], np.broadcast_to(expected, (3, 2)), atol=1e-9)
    # The pull fades: half a second on, the forecast barely moves (the network stopped).
    late = np.diff(future[:, 25:, 0, :2], axis=1)
    assert np.abs(late).max() < 0.05 * 0.02 * 1.2
    # Noise the tracker adds is not taken for velocity.
    noisy = augment.jitter(gliding, 0.015, np.random.default_rng(4))
    assert np.all(body.velocity_trust(noisy) == 0.0)
    assert np.all(body.velocity_trust(gliding) == 1.0)


def test_a_partly_trusted_velocity_leaves_from_the_current_pose(histories):
    gliding = _gliding(histories, [1.2, -0.5, 0.0])
    noisy = augment.jitter(gliding, 0.005, np.random.default_rng(5))
    trust = body.velocity_trust(noisy)
    assert np.all((trust > 0.2) & (trust < 0.8)), 'between trusted and not'
    frame = body.PersonFrame.from_history(noisy)
    local = frame.to_model(noisy)
    halted = np.repeat(local[:, -1:], 50, axis=1)
    future = body.forecast_to_world(frame, noisy, local, halted)
    # One step on from where the person is, not from the noisy last frame.
    now = body.current_pose(noisy, trust)[:, 0]
    step = (noisy[:, -1] - noisy[:, -1 - body.VELOCITY_FRAMES]) / body.VELOCITY_FRAMES
    pull = trust[:, None, None] * np.exp(-0.02 / body.VELOCITY_S)
    np.testing.assert_allclose(future[:, 0], now + pull * step, atol=1e-9)


def test_observing_a_history_is_the_frame_and_the_history_in_it(histories):
    noisy = augment.jitter(histories, 0.01, np.random.default_rng(2))
    frame, local = body.PersonFrame.observe(noisy)
    np.testing.assert_allclose(local, frame.to_model(noisy), atol=1e-12)
    again = body.PersonFrame.from_history(noisy)
    np.testing.assert_allclose(again.bones, frame.bones)
    np.testing.assert_allclose(again.rigid.origin, frame.rigid.origin)


def test_clean_histories_reach_the_network_as_they_are(histories):
    trust = body.velocity_trust(histories)
    np.testing.assert_array_equal(body.denoised(histories, trust), histories)


def test_smoothing_keeps_paths_that_bend_smoothly():
    times = np.arange(50)[None, :, None, None] * 0.02
    path = np.ones((2, 1, 17, 3)) + 0.9 * times - 0.4 * times ** 2   # a quadratic path
    np.testing.assert_allclose(body.denoised(path, np.zeros(2)), path, atol=1e-9)


def test_under_tracker_noise_the_network_sees_the_path_not_the_noise(histories):
    noisy = augment.jitter(histories, 0.015, np.random.default_rng(6))
    trust = body.velocity_trust(noisy)
    seen = body.denoised(noisy, trust)
    off_seen = np.linalg.norm(seen - histories, axis=-1).mean()
    off_noisy = np.linalg.norm(noisy - histories, axis=-1).mean()
    assert off_seen < 0.8 * off_noisy
    assert np.all(body.tracker_noise(seen) < 0.5 * body.tracker_noise(noisy))
    # As far as the velocity is not trusted: half trusted, half smoothed.
    half = body.denoised(noisy, np.full(3, 0.5))
    np.testing.assert_allclose(half, 0.5 * (noisy + body.denoised(noisy, np.zeros(3))),
                               atol=1e-12)
