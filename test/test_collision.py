# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Predicted separation from robot spheres and capsules, time to contact, the speed law."""

import numpy as np
import pytest

from symlabel_ros.collision import assess, GeometryError, GuardLimits, RobotGeometry

# Distances are float32 about the robot's centre: exact to far better than 0.1 mm here.
EXACT = 1e-4
LIMITS = GuardLimits(stop_distance=0.3, slow_distance=1.0, lookahead=1.0, reaction_time=0.25,
                     far_weight=0.5)


def test_distances_to_sphere_and_capsule_surfaces():
    robot = RobotGeometry.from_flat(spheres=[0, 0, 1, 0.5],
                                    capsules=[2, 0, 0, 2, 0, 2, 0.1])
    points = np.array([[0, 2, 1],          # 2 m from the sphere's centre
                       [0, 0, 1.2],        # inside the sphere
                       [2, 1, 1],          # beside the capsule's middle
                       [2, 0, 3]])         # beyond the capsule's top end
    np.testing.assert_allclose(robot.distances(points),
                               [[1.5, np.hypot(2, 2) - 0.1],
                                [-0.3, 2.0 - 0.1],
                                [np.hypot(2, 1) - 0.5, 0.9],
                                [np.hypot(2, 2) - 0.5, 0.9]], atol=EXACT)


def test_link_points_become_capsules():
    robot = RobotGeometry.from_link_points([[0, 0, 0], [0, 0, 1], [1, 0, 1]], 0.05)
    assert robot.parts == 2
    np.testing.assert_allclose(robot.distances([[0.5, 0, 1.5]]), [[np.hypot(0.5, 0.5) - 0.05,
                                                                   0.45]], atol=EXACT)


@pytest.mark.parametrize('spheres, capsules', [([0, 0, 1], []), ([], [0] * 6),
                                               ([0, 0, 0, -1], []), ([np.nan, 0, 0, 1], [])])
def test_bad_geometry_is_refused(spheres, capsules):
    with pytest.raises(GeometryError):
        RobotGeometry.from_flat(spheres, capsules)


def _walker(start_x, speed, times, joint=0, person=1):
    """One joint walking along -x towards a robot sphere at the origin (radius 0.1)."""
    points = np.stack([start_x - speed * times, np.zeros_like(times), np.ones_like(times)],
                      -1)
    return points, times, np.full(len(times), person), np.full(len(times), joint)


ROBOT = RobotGeometry.from_flat(spheres=[0, 0, 1, 0.1])
TIMES = np.arange(0, 51) * 0.02


def test_far_person_reads_clear():
    out = assess(*_walker(3.0, 0.5, TIMES), ROBOT, LIMITS)
    assert out.speed_scale == 1.0 and out.state == 'clear'
    assert out.time_to_contact == np.inf
    assert out.min_distance == pytest.approx(3.0 - 0.5 - 0.1, abs=EXACT)


def test_approaching_walker_slows_and_has_a_time_to_contact():
    # 1.4 m/s from 1.5 m: inside the stop distance (0.3 + 0.1 m of sphere) after 0.79 s.
    out = assess(*_walker(1.5, 1.4, TIMES), ROBOT, LIMITS)
    assert out.state == 'slow' and 0.0 < out.speed_scale < 1.0
    assert out.time_to_contact == pytest.approx(0.8)    # the first 20 ms frame inside
    risk = out.persons[1]
    assert risk.joint == 'pelvis' and risk.part == 'sphere 0'
    assert risk.min_distance == pytest.approx(1.5 - 1.4 - 0.1, abs=EXACT)
    # The documented law, worked by hand: the lowest 1 - w(t) (1 - ramp(d(t))).
    d = 1.5 - 1.4 * TIMES - 0.1
    ramp = np.clip((d - 0.3) / 0.7, 0, 1)
    w = 1 - 0.5 * np.clip((TIMES - 0.25) / 0.75, 0, 1)
    assert out.speed_scale == pytest.approx((1 - w * (1 - ramp)).min(), abs=EXACT / 0.7)
    assert out.persons[1].time_to_contact == pytest.approx(0.8)
    assert 0.36 < out.speed_scale < 0.37


def test_contact_within_the_reaction_time_stops():
    out = assess(*_walker(0.6, 1.4, TIMES), ROBOT, LIMITS)
    assert out.speed_scale == 0.0 and out.state == 'stop'
    assert out.time_to_contact <= LIMITS.reaction_time


def test_scale_grows_with_separation_and_with_time():
    near = [assess(*_walker(x, 1.0, TIMES), ROBOT, LIMITS).speed_scale
            for x in (1.0, 1.3, 1.6, 1.9, 2.2)]
    assert np.all(np.diff(near) >= 0) and near[0] < near[-1]
    # The same closest approach later in the look-ahead slows less.
    sooner = assess(*_walker(0.9, 1.0, TIMES), ROBOT, LIMITS).speed_scale
    later = assess(*_walker(1.3, 1.0, TIMES), ROBOT, LIMITS).speed_scale
    assert sooner < later


def test_several_persons_and_the_lookahead():
    a = _walker(3.0, 0.5, TIMES, person=1)
    b = _walker(1.2, 0.0, TIMES, person=2, joint=13)       # a still hand 1.1 m off
    merged = [np.concatenate(x) for x in zip(a, b)]
    out = assess(*merged, ROBOT, LIMITS)
    assert set(out.persons) == {1, 2} and out.persons[2].joint == 'l_wrist'
    assert out.min_distance == pytest.approx(1.1, abs=EXACT)
    assert out.speed_scale == 1.0
    late = _walker(1.2, 1.0, np.array([0.0, 1.5]))
    assert assess(*late, ROBOT, LIMITS).speed_scale == 1.0, 'past the look-ahead'


def test_nobody_in_view_is_clear():
    empty = np.zeros((0, 3)), np.zeros(0), np.zeros(0, int), np.zeros(0, int)
    out = assess(*empty, ROBOT, LIMITS)
    assert out.speed_scale == 1.0 and out.min_distance == np.inf and not out.persons


def test_lead_time_false_alarms_and_contacts_of_a_stream():
    from symlabel_ros.evaluation import collision_eval
    limits = GuardLimits(lookahead=1.0)
    # The person comes from 3 m to 0 m at 1 m/s over frames 0..150 (50 Hz), then stays.
    separation = np.concatenate([3.0 - np.arange(151) / 50.0, np.zeros(20)])
    frames = np.arange(49, 170, collision_eval.STEP)
    # The guard warns from frame 75 on (the slow distance is crossed at frame 100).
    scales = np.where(frames >= 75, 0.5, 1.0)
    scales[frames >= 140] = 0.0
    out = collision_eval.score(frames, scales, separation, limits)
    assert len(out['leads']) == 1
    assert out['leads'][0] == pytest.approx((101 - 75) / 50.0, abs=0.05)
    assert out['false_alarms'] == 0 and out['contacts'] == 1 and out['stopped'] == 1
    # Warning while the person stays far off is a false alarm at every step.
    far = collision_eval.score(frames, np.full(len(frames), 0.5), np.full(170, 3.0), limits)
    assert far['false_alarms'] == len(frames) and not far['leads']


def test_collision_protocol_on_the_cmu_clips(cmu_root, tmp_path):
    import json
    from symlabel_ros import evaluation
    out = tmp_path / 'collision.json'
    rc = evaluation.main(['--data', str(cmu_root), '--protocol', 'collision', '--json',
                          str(out), '--methods', 'zero_velocity,constant_velocity'])
    assert rc == 0
    report = json.loads(out.read_text())
    walking = {name: entry['walking'] for name, entry in report['methods'].items()}
    assert walking['true_future']['events'] >= 20
    assert walking['true_future']['false_alarm_share'] == 0.0
    # Holding the last pose warns only once the person is already there.
    assert walking['zero_velocity']['median_lead_s'] < 0.1
    assert walking['constant_velocity']['median_lead_s'] >= 0.5


def test_distances_hold_far_from_the_origin():
    """A robot in a map frame 50 m out: float32 about its centre loses nothing."""
    far = np.array([50.0, -40.0, 0.0])
    robot = RobotGeometry.from_flat(spheres=list(far + [0, 0, 1]) + [0.5],
                                    capsules=list(far + [2, 0, 0]) + list(far + [2, 0, 2]) +
                                    [0.1])
    points = far + np.array([[0, 2, 1], [2, 1, 1], [0.0, 0.0, 1.31]])
    np.testing.assert_allclose(robot.distances(points)[:, 0], [1.5, np.hypot(2, 1) - 0.5,
                                                               -0.19], atol=EXACT)
