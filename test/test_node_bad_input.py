# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Bad input never stops the node: it keeps serving the good person and counts the rest.

Person 1 walks through every phase of a 30 Hz Azure Kinect stream; person 2 (and two
extra bodies) carry the faults: NaN joints, garbage marker ids, truncated messages,
persons beyond max_persons, implausible joints (1e30, bones of metres, teleports), messages
with a far-future stamp, an invalid nanosec or an empty frame_id, a duplicated and a
backwards stamp, a 2 s gap, and finally a frame_id change for everyone. A second node
takes PoseArrays with a wrong joint count.
"""

from types import SimpleNamespace

from domains import domain
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from ros_helpers import (cmu_motion, continued, input_type, latest_diagnostics, NodeProcess,
                         pose_array_ticks, Probe, ros_context)
from visualization_msgs.msg import Marker

from symlabel_ros.pipeline import stamp_seconds
from symlabel_ros.ros import messages
from symlabel_ros.skeleton import JOINT_INDEX

RATE = 30.0
STAMP0 = 2000.0
FRAME, OTHER_FRAME = 'depth_camera_link', 'other_camera'
# Phase boundaries in ticks of the 30 Hz stream.
NAN_FROM, GARBAGE_FROM, REPEAT_FROM, GAP_FROM, RETURN_AT, FRAME_AT, END = (
    36, 54, 66, 76, 136, 190, 235)
OUTPUTS = ('points', 'markers', 'diagnostics')
PARAMETERS = {'predict_every': 10, 'max_persons': 3, 'track_timeout': 3.0, 'max_gap': 0.5}


def stamp_of(tick: int) -> float:
    return STAMP0 + tick / RATE


def k4a_stream(walk: np.ndarray, wash: np.ndarray):
    """One list of messages per tick: the good person, the faulty ones, the faults."""
    return [k4a_tick(walk, wash, i) for i in range(END)]


def k4a_tick(walk: np.ndarray, wash: np.ndarray, i: int):
    """Faults last several ticks each: a best-effort topic may lose a message."""
    frame_id = OTHER_FRAME if i >= FRAME_AT else FRAME
    bodies = {1: walk[i]}
    if i < GAP_FROM or i >= RETURN_AT:
        bodies[2] = wash[i].copy()
    if NAN_FROM <= i < GARBAGE_FROM:
        bodies[2][[3, 6, 13]] = np.nan  # a few occluded joints: filled
        if i % 5 == 0:
            bodies[2][:8] = np.nan  # most of the body: dropped
    if GARBAGE_FROM <= i < REPEAT_FROM:
        bodies[3] = walk[i] + [0.0, -2.0, 0.0]
        bodies[4] = walk[i] + [0.0, -4.0, 0.0]  # beyond max_persons
        bodies[2] = implausible(bodies[2], i)
    msg = messages.k4a_markers(messages.make_header(frame_id, stamp_of(i)), bodies)
    if GARBAGE_FROM <= i < REPEAT_FROM:
        header = msg.markers[0].header
        msg.markers += [Marker(header=header, id=-5), Marker(header=header, id=2 * 100 + 40)]
        if i % 4 == 0:  # serialised bytes cut short: a malformed message
            return [msg, bytes(serialize_message(msg))[:1000]]
        return [msg, bad_header(walk[i], i)]
    if not REPEAT_FROM <= i < GAP_FROM:
        return [msg]
    if i % 2:
        return [msg, msg]  # the same stamps again
    old = messages.make_header(frame_id, stamp_of(i) - 0.5)
    return [messages.k4a_markers(old, {1: walk[i - 15]}), msg]


def implausible(joints: np.ndarray, i: int) -> np.ndarray:
    """Person 2 as no tracker should see a person: every third tick a new fault."""
    joints = joints.copy()
    if i % 3 == 0:
        joints[JOINT_INDEX['l_wrist']] = 1e30
    elif i % 3 == 1:
        joints[JOINT_INDEX['head']] += [0.0, 0.0, 2.0]  # a neck of 2 m
    else:
        joints += [10.0, 0.0, 0.0]  # 10 m in one frame
    return joints


def bad_header(joints: np.ndarray, i: int):
    """Make a message of a new body 5 with a header the node must not believe."""
    if i % 4 == 1:  # far in the future: would expire everyone, leave a phantom
        header = messages.make_header(FRAME, 2.0 ** 31 - 1)
    elif i % 4 == 2:
        header = messages.make_header(FRAME, stamp_of(i))
        header.stamp.nanosec = 4294967295
    else:
        header = messages.make_header('', stamp_of(i))
    return messages.k4a_markers(header, {5: joints + [0.0, 3.0, 0.0]})


@pytest.fixture(scope='module')
def bad_run(cmu_root):
    walk = continued(cmu_motion(cmu_root, 'test/walking/walking_1.txt', RATE), END)
    wash = cmu_motion(cmu_root, 'test/washwindow/washwindow_1.txt', RATE)[:END] + [0, 2, 0]
    walk50 = cmu_motion(cmu_root, 'test/walking/walking_1.txt', 50.0)[:85]
    run = SimpleNamespace()
    # Both nodes start at once; their start-up (torch import) dominates the run time.
    k4a_node = NodeProcess(domain(0), PARAMETERS)
    pose_node = NodeProcess(domain(1), dict(PARAMETERS, input_format='pose_array'))
    try:
        with ros_context(domain(0)) as context:
            probe = Probe(context, input_type('k4a_markers'), OUTPUTS)
            probe.wait_for_node(k4a_node)
            ticks = k4a_stream(walk, wash)
            probe.publish_paced(ticks[:FRAME_AT], RATE)
            # Every 50 Hz frame from now on: more than this machine may keep up with.
            run.predict_every_set = probe.set_parameters(predict_every=1)[0].successful
            probe.publish_paced(ticks[FRAME_AT:], RATE)
            probe.spin_for(1.2)  # the last diagnostics report
            run.k4a = SimpleNamespace(alive=k4a_node.alive(), received=probe.received,
                                      diagnostics=latest_diagnostics(probe))
            probe.close()
        with ros_context(domain(1)) as context:
            probe = Probe(context, input_type('pose_array'), OUTPUTS)
            probe.wait_for_node(pose_node)
            ticks = pose_array_ticks(walk50, 50.0, STAMP0)
            wrong = ticks[60][0]
            wrong.poses = wrong.poses[:16]
            probe.publish_paced(ticks, 50.0)
            probe.spin_for(1.2)
            run.pose = SimpleNamespace(alive=pose_node.alive(), received=probe.received,
                                       diagnostics=latest_diagnostics(probe))
            probe.close()
    finally:
        run.k4a_exit, run.pose_exit = k4a_node.stop(), pose_node.stop()
        run.k4a_log = k4a_node.output()
    return run


def clouds(received, first_tick: float, last_tick: float, person: int):
    """Clouds stamped within the ticks that forecast the given person."""
    out = []
    for _, cloud in received['points']:
        tick = (stamp_seconds(cloud.header.stamp) - STAMP0) * RATE
        if first_tick <= tick <= last_tick and person in messages.cloud_array(cloud)['person']:
            out.append(cloud)
    return out


def test_the_node_stays_up(bad_run):
    assert bad_run.k4a.alive and bad_run.pose.alive
    assert bad_run.k4a_exit == 0 and bad_run.pose_exit == 0, bad_run.k4a_log


@pytest.mark.parametrize('first, last', [(NAN_FROM, GARBAGE_FROM), (GARBAGE_FROM, REPEAT_FROM),
                                         (GAP_FROM, RETURN_AT), (RETURN_AT, FRAME_AT)])
def test_the_good_person_is_served_through_every_fault(bad_run, first, last):
    # predict_every 10 is 5 forecasts a second: at least one in each phase (>= 0.33 s).
    assert clouds(bad_run.k4a.received, first, last, 1)


def test_diagnostics_count_every_fault(bad_run):
    counts = {k: int(v) for k, v in bad_run.k4a.diagnostics.items() if v.isdigit()}
    print('bad input counts: ' + ', '.join(f'{k} {v}' for k, v in counts.items()))
    assert counts['nan_joints_filled'] >= 10
    assert counts['nan_joints_dropped'] >= 1
    assert counts['bad_marker_id'] >= 2
    assert counts['malformed_message'] >= 1
    assert counts['max_persons'] >= 1
    assert counts['stamp_duplicate'] >= 1
    assert counts['stamp_backwards'] >= 1
    assert counts['gap_reset'] >= 1
    assert counts['frame_id_reset'] == 1
    assert counts['track_expired'] >= 1  # the extra body 3 left for good
    for fault in ('implausible_distance', 'implausible_bones', 'implausible_speed',
                  'stamp_ahead_of_clock', 'stamp_invalid', 'frame_id_empty'):
        assert counts[fault] >= 2, fault
    assert counts['timeline_reset'] == 0


def test_no_bad_header_expires_anyone_or_leaves_a_phantom(bad_run):
    persons = {int(p) for _, cloud in bad_run.k4a.received['points']
               for p in set(messages.cloud_array(cloud)['person'].tolist())}
    assert 5 not in persons
    assert int(bad_run.k4a.diagnostics['tracked_persons']) <= 2


def test_published_clouds_hold_only_plausible_points(bad_run):
    for _, cloud in bad_run.k4a.received['points']:
        points = messages.cloud_array(cloud)
        xyz = np.stack([points['x'], points['y'], points['z']], axis=-1)
        assert np.isfinite(xyz).all() and np.abs(xyz).max(initial=0.0) < 20.0


def test_no_traceback_from_any_bad_input(bad_run):
    assert 'Traceback' not in bad_run.k4a_log


def test_forecasts_inference_cannot_keep_up_with_are_counted_as_skipped(bad_run):
    assert bad_run.predict_every_set
    diagnostics = bad_run.k4a.diagnostics
    # A due state is overtaken when inference takes longer than the input period.
    if float(diagnostics['inference_latency_median_ms']) > 2000.0 / RATE:
        assert int(diagnostics['skipped_forecasts']) > 0
    assert clouds(bad_run.k4a.received, FRAME_AT + RATE, END, 1)


def test_problems_raise_the_diagnostic_level(bad_run):
    levels = [m.status[0].level for _, m in bad_run.k4a.received['diagnostics']]
    assert b'\x01' in levels


def test_a_gap_restarts_the_persons_history(bad_run):
    received = bad_run.k4a.received
    # After the 2 s gap person 2 needs a full second of new history first, then is served
    # again (0.8 s before the frame change: several forecasts at predict_every 10).
    assert not clouds(received, RETURN_AT, RETURN_AT + RATE - 2, 2)
    assert clouds(received, RETURN_AT + RATE, FRAME_AT, 2)
    deleted = [a for _, a in received['markers']
               if any(m.action == Marker.DELETE and m.id == 20 for m in a.markers)]
    assert deleted, 'the reset person kept its stale forecast markers'


def test_a_frame_id_change_resets_everyone_and_outputs_follow_the_new_frame(bad_run):
    received = bad_run.k4a.received
    assert not clouds(received, FRAME_AT, FRAME_AT + RATE - 2, 1)
    after = clouds(received, FRAME_AT + RATE, END, 1)
    assert after
    assert {c.header.frame_id for c in after} == {OTHER_FRAME}


def test_warnings_are_throttled(bad_run):
    lines = [line for line in bad_run.k4a_log.splitlines() if 'filled NaN joints' in line]
    # Filled joints came in on 15 frames within 0.6 s: one warning.
    assert len(lines) == 1
    assert 'stamp went backwards' in bad_run.k4a_log


def test_wrong_pose_count_is_rejected_and_the_person_kept(bad_run):
    assert int(bad_run.pose.diagnostics['wrong_joint_count']) == 1
    assert int(bad_run.pose.diagnostics['gap_reset']) == 0
    stamps = [stamp_seconds(c.header.stamp) - STAMP0
              for _, c in bad_run.pose.received['points']]
    assert any(s > 1.3 for s in stamps), 'forecasts stopped after the bad PoseArray'
