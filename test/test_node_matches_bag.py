# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The live node and ``symlabel_bag analyze`` publish the same forecasts for the same input.

A bag of two walking persons (k4a markers at 30 Hz) is analysed, and its very messages
(the CDR bytes) are published to the real node, at half speed so that it rarely falls
behind. Every forecast the node publishes answers one due point of forecast.bag: at its
stamp, with the same points, labels and trajectory; or, where the node's inference took
the due histories late (a loaded machine), at a later input of the same stride, once.
"""

from domains import domain
import numpy as np
import pytest
from ros_helpers import NodeProcess, Probe, ros_context
from test_bag import read_back
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from symlabel_ros import data
from symlabel_ros.pipeline import stamp_seconds
from symlabel_ros.ros import bag, messages, outputs, replay

RATE = 30.0
STRIDE = 5
OUTPUTS = ('points', 'trajectory', 'labels')


def skeleton_bytes(path):
    reader = replay.open_bag(path)
    try:
        connection = replay.skeleton_connection(reader)
        return [raw for _, raw in replay.read_messages(reader, connection, raw=True)]
    finally:
        reader.close()


def by_stamp(pairs):
    return {round(stamp_seconds(msg.header.stamp), 6): msg for msg in pairs}


@pytest.fixture(scope='module')
def both(tmp_path_factory):
    folder = tmp_path_factory.mktemp('node_vs_bag')
    recording = folder / 'walking.bag'
    bag.make(data.DEMO_CLIP, recording, 'k4a_markers', persons=2, rate=RATE)
    bag.analyze(recording, folder / 'analysis', stride=STRIDE)
    classes = {bag.OUTPUT_NAMES[name]: kind for name, (kind, _) in outputs.TOPICS.items()}
    analysed = {}
    written, _ = read_back(folder / 'analysis' / bag.FORECAST_BAG, classes)
    for name in OUTPUTS:
        analysed[name] = [msg for _, msg in written[bag.OUTPUT_NAMES[name]]]
    node = NodeProcess(domain(2), {'predict_every': STRIDE})
    try:
        with ros_context(domain(2)) as context:
            probe = Probe(context, MarkerArray, OUTPUTS)
            probe.wait_for_node(node)
            sent = skeleton_bytes(recording)
            # The first message sets the 50 Hz grid: resent until it surely arrived (the
            # copies are dropped as duplicated stamps), so both grids are the same.
            probe.publish_paced([[sent[0]]] * 5, 5.0)
            probe.publish_paced([[raw] for raw in sent[1:]], RATE / 2)
            probe.spin_for(0.5)
            live = {name: [msg for _, msg in probe.received[name]] for name in OUTPUTS}
            probe.close()
    finally:
        node.stop()
    return analysed, live


# A late take of the due histories forecasts from a later input, before the next due
# point: within one stride of 50 Hz frames.
LATE_S = STRIDE / 50.0


def cloud_stamps(clouds):
    """Stamps (s, rounded as by_stamp keys them) of the clouds that hold a forecast."""
    return [round(stamp_seconds(c.header.stamp), 6) for c in clouds if c.width]


def test_every_live_forecast_answers_one_due_point_of_the_analysis(both):
    analysed, live = both
    stamps = cloud_stamps(live['points'])
    assert len(stamps) >= 10
    due = np.array(sorted(by_stamp(analysed['points'])))
    answered = [due[due <= s + 1e-6].max(initial=-np.inf) for s in stamps]
    late = [s - d for s, d in zip(stamps, answered) if s - d > 1e-6]
    assert all(gap < LATE_S for gap in late), f'forecasts off the due points: {late}'
    assert len(set(answered)) == len(answered), 'a due point answered twice'
    assert len(late) <= len(stamps) // 2, f'{len(late)} of {len(stamps)} forecasts late'


def test_points_labels_and_trajectories_are_the_same(both):
    analysed, live = both
    bag_clouds, bag_lines = by_stamp(analysed['points']), dict(
        zip(by_stamp(analysed['points']), [m.data for m in analysed['labels']]))
    live_clouds = [c for c in live['points'] if c.width]
    on_time = [(stamp, cloud) for stamp, cloud in zip(cloud_stamps(live_clouds), live_clouds)
               if stamp in bag_clouds]
    assert len(on_time) >= 5
    for stamp, cloud in on_time:
        ours, theirs = messages.cloud_array(cloud), messages.cloud_array(bag_clouds[stamp])
        for field in ('person', 'joint', 'label'):
            np.testing.assert_array_equal(ours[field], theirs[field])
        for field in ('x', 'y', 'z', 't'):
            np.testing.assert_allclose(ours[field], theirs[field], atol=1e-5)
    lines = dict(zip(cloud_stamps(live['points']), [m.data for m in live['labels']]))
    assert [lines[s] for s in lines if s in bag_lines] == \
        [bag_lines[s] for s in lines if s in bag_lines]
    bag_trajectories = by_stamp(analysed['trajectory'])
    compared = 0
    for trajectory in live['trajectory']:
        theirs = bag_trajectories.get(round(stamp_seconds(trajectory.header.stamp), 6))
        if theirs is None:
            continue   # a late take (the test above)
        compared += 1
        assert isinstance(trajectory, MultiDOFJointTrajectory)
        assert trajectory.joint_names == theirs.joint_names
        assert len(trajectory.points) == len(theirs.points)
    assert compared >= 5
