# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Message adapters and builders: k4a markers, PoseArray, forecast outputs, RViz markers."""

from builtin_interfaces.msg import Duration
import float32
from geometry_msgs.msg import Point, Pose, PoseArray, Transform, Vector3
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import get_typestore, Stores
from sensor_msgs.msg import PointField
from std_msgs.msg import ColorRGBA
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray, UVCoordinate

from symlabel_ros import skeleton as sk
from symlabel_ros.pipeline import Publication, stamp_seconds
from symlabel_ros.resample import DT
from symlabel_ros.ros import marker_cdr, markers, messages, outputs
from symlabel_ros.ros.marker_cdr import MalformedMessage
from symlabel_ros.ros.trajectory_cdr import trajectory_cdr
from symlabel_ros.skeleton import BONES, JOINT_INDEX, JOINT_NAMES, K4ABT_JOINT_NAMES

HEADER = messages.make_header('depth_camera_link', 1234.5678)
ROSBAGS = get_typestore(Stores.ROS2_JAZZY)


def body(seed: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(17, 3))


def from_rosbags(msg, msgtype: str):
    """Pass a message through CDR to rosbags, as read from a bag (no rclpy classes)."""
    return ROSBAGS.deserialize_cdr(bytes(serialize_message(msg)), msgtype)


def test_stamps_round_trip():
    assert stamp_seconds(HEADER.stamp) == pytest.approx(1234.5678, abs=1e-9)
    assert messages.make_header('f', 3.9999999999).stamp.nanosec <= 999999999


def with_every_field_set(msg):
    """Fill the variable-length fields a tracker leaves empty, to test the CDR walk."""
    for i, marker in enumerate(msg.markers):
        marker.ns = 'body' * (i % 3)
        marker.text = 'x' * (i % 5)
        marker.points = [Point(x=float(i))] * (i % 2)
        marker.colors = [ColorRGBA(r=1.0)] * (i % 3)
        marker.texture.header.frame_id = 'cam' * (i % 2)
        marker.texture.format = 'png' * (i % 2)
        marker.texture.data = list(range(i % 7))
        marker.uv_coordinates = [UVCoordinate(u=0.5)] * (i % 2)
        marker.mesh_resource = 'package://m' * (i % 2)
        marker.mesh_file.filename = 'f' * (i % 3)
        marker.mesh_file.data = list(range(i % 4))
        marker.frame_locked = bool(i % 2)
    return msg


@pytest.mark.parametrize('read_as', ['rclpy', 'rosbags', 'cdr', 'cdr, every field set'])
def test_k4a_markers_round_trip(read_as):
    bodies = {3: body(0), 12: body(1)}
    msg = messages.k4a_markers(HEADER, bodies)
    assert sorted(m.id for m in msg.markers) == sorted(
        b * 100 + j for b in bodies for j in range(32))
    if read_as == 'rosbags':
        msg = from_rosbags(msg, 'visualization_msgs/msg/MarkerArray')
    if read_as.startswith('cdr'):
        if 'every field' in read_as:
            msg = with_every_field_set(msg)
        observation = messages.from_k4a_cdr(serialize_message(msg))
    else:
        observation = messages.from_k4a_markers(msg)
    assert observation.rejected == {}
    assert stamp_seconds(observation.header.stamp) == pytest.approx(1234.5678)
    assert observation.header.frame_id == 'depth_camera_link'
    assert sorted(observation.bodies) == [3, 12]
    for b, joints in bodies.items():
        np.testing.assert_allclose(observation.bodies[b], joints, atol=1e-12)


@pytest.mark.parametrize('kind', ['uniform', 'frame ids differ', 'layouts differ'])
def test_markers_of_one_layout_are_read_at_once_as_one_by_one(kind, monkeypatch):
    msg = messages.k4a_markers(HEADER, {3: body(0), 12: body(1)})
    msg.markers[7].action = Marker.DELETE
    if kind == 'frame ids differ':
        msg.markers[5].header = messages.make_header('depth_camera_lin2', 1234.5678)
    if kind == 'layouts differ':
        msg.markers[40].ns = 'body'
    data = serialize_message(msg)
    read_uniform, results = marker_cdr._read_uniform, []
    monkeypatch.setattr(marker_cdr, '_read_uniform',
                        lambda *args: results.append(read_uniform(*args)) or results[-1])
    at_once = marker_cdr.read_marker_array(data)
    assert (results[0] is None) == (kind == 'layouts differ')
    monkeypatch.setattr(marker_cdr, '_read_uniform', lambda *args: None)
    one_by_one = marker_cdr.read_marker_array(data)
    for field, a, b in zip(at_once._fields, at_once, one_by_one):
        np.testing.assert_array_equal(a, b, err_msg=field)
    assert len(at_once.ids) == 64
    assert at_once.frame_ids[5] == msg.markers[5].header.frame_id
    assert at_once.actions[7] == Marker.DELETE and at_once.actions[8] == Marker.ADD
    assert at_once.ids.tolist() == [m.id for m in msg.markers]
    assert tuple(at_once.positions[9]) == messages._position(msg.markers[9].pose)
    assert at_once.sec[3] == 1234 and at_once.nanosec[3] == HEADER.stamp.nanosec


@pytest.mark.parametrize('damage', ['truncated', 'not CDR', 'empty'])
def test_malformed_marker_bytes_raise_a_clear_error(damage):
    data = bytes(serialize_message(messages.k4a_markers(HEADER, {1: body(0)})))
    bad = {'truncated': data[:len(data) // 2], 'not CDR': b'\x07\x07' + data[2:],
           'empty': b''}[damage]
    with pytest.raises(MalformedMessage):
        messages.from_k4a_cdr(bad)
    rejected = messages.k4a_cdr_observation(bad)  # the node's and the bag tool's reading
    assert rejected.header is None and not rejected.bodies
    assert rejected.rejected == {messages.MALFORMED_MESSAGE: 1}


def test_k4a_joints_without_a_canonical_one_sit_at_the_nearest():
    joints = body(2)
    by_id = {m.id: m.pose.position for m in messages.k4a_markers(HEADER, {0: joints}).markers}
    for k4a_name, canonical in [('HAND_LEFT', 'l_wrist'), ('FOOT_RIGHT', 'r_ankle'),
                                ('NOSE', 'head')]:
        p = by_id[K4ABT_JOINT_NAMES.index(k4a_name)]
        np.testing.assert_allclose([p.x, p.y, p.z], joints[JOINT_INDEX[canonical]])


def test_garbage_marker_ids_are_counted_and_skipped():
    msg = messages.k4a_markers(HEADER, {1: body(0)})
    for bad_id in (-7, 1 * 100 + 32, 5 * 100 + 99):
        msg.markers.append(Marker(header=HEADER, id=bad_id))
    msg.markers.append(Marker(header=HEADER, id=900, action=Marker.DELETE))
    observation = messages.from_k4a_markers(msg)
    assert observation.rejected == {messages.BAD_MARKER_ID: 3}
    assert list(observation.bodies) == [1]
    np.testing.assert_allclose(observation.bodies[1], body(0))


def test_missing_k4a_joints_make_only_their_canonical_joints_nan():
    msg = messages.k4a_markers(HEADER, {1: body(0)})
    msg.markers = [m for m in msg.markers if m.id != 100 + K4ABT_JOINT_NAMES.index('KNEE_LEFT')]
    joints = messages.from_k4a_markers(msg).bodies[1]
    missing = np.flatnonzero(np.isnan(joints).any(axis=1))
    assert missing.tolist() == [JOINT_INDEX['l_knee']]


def test_an_empty_marker_array_has_no_header():
    observation = messages.from_k4a_markers(messages.k4a_markers(HEADER, {}))
    assert observation.header is None and observation.bodies == {}


@pytest.mark.parametrize('deserialise', [False, True])
def test_pose_array_follows_joint_names(deserialise):
    names = list(reversed(JOINT_NAMES)) + ['nose']
    joints = body(4)
    msg = messages.pose_array(HEADER, joints, names)
    assert len(msg.poses) == 18
    if deserialise:
        msg = from_rosbags(msg, 'geometry_msgs/msg/PoseArray')
    layout = messages.names_layout(names)
    observation = messages.from_pose_array(msg, layout, person_id=5)
    np.testing.assert_allclose(observation.bodies[5], joints)


def test_pose_array_of_the_wrong_length_is_rejected():
    msg = messages.pose_array(HEADER, body(0))
    msg.poses.append(Pose())
    observation = messages.from_pose_array(msg, messages.names_layout(JOINT_NAMES))
    assert observation.bodies == {}
    assert observation.rejected == {messages.WRONG_JOINT_COUNT: 1}


def test_a_tracker_layout_reads_poses_and_marker_ids_in_its_order():
    joints = body(2)
    coco = sk.source('coco17').from_canonical(joints)   # limbs as they are
    msg = PoseArray(header=HEADER, poses=[Pose(position=Point(x=x, y=y, z=z))
                                          for x, y, z in coco.tolist()])
    layout = messages.input_layout('pose_array', 'coco17')
    seen = messages.from_pose_array(msg, layout).bodies[0]
    for part in ('l_knee', 'r_wrist', 'l_shoulder'):
        np.testing.assert_allclose(seen[sk.JOINT_INDEX[part]], joints[sk.JOINT_INDEX[part]])
    hips = joints[[sk.JOINT_INDEX['l_hip'], sk.JOINT_INDEX['r_hip']]].mean(0)
    shoulders = joints[[sk.JOINT_INDEX['l_shoulder'], sk.JOINT_INDEX['r_shoulder']]].mean(0)
    float32.assert_close(seen[sk.JOINT_INDEX['pelvis']],   # on the torso line
                         hips + sk.TORSO_FRACTIONS['pelvis'] * (shoulders - hips),
                         float32.tolerance(np.abs(joints).max(), 4), 'COCO-17 pelvis')
    # Markers with ids body_id * 100 + the ZED BODY_38 index; 38 and over are bad ids.
    zed = messages.input_layout('k4a_markers', 'zed38')
    knee = sk.ZED38_JOINT_NAMES.index('RIGHT_KNEE')
    markers = MarkerArray(markers=[
        Marker(header=HEADER, id=300 + knee, pose=Pose(position=Point(x=1.0, y=2.0, z=0.5))),
        Marker(header=HEADER, id=300 + 38)])
    observation = messages.from_k4a_markers(markers, zed)
    np.testing.assert_allclose(observation.bodies[3][sk.JOINT_INDEX['r_knee']], (1, 2, 0.5))
    assert observation.rejected == {messages.BAD_MARKER_ID: 1}


def test_unknown_joint_layouts_are_refused_naming_the_known_ones():
    with pytest.raises(ValueError, match='zed34, zed38, coco17'):
        messages.input_layout('pose_array', 'openpose25')
    assert messages.input_layout('k4a_markers') is sk.SOURCES['k4abt']


def test_joint_names_must_name_every_canonical_joint_once():
    with pytest.raises(ValueError, match='l_wrist'):
        messages.names_layout([n for n in JOINT_NAMES if n != 'l_wrist'])
    with pytest.raises(ValueError, match='head'):
        messages.names_layout(list(JOINT_NAMES) + ['head'])


def forecast(persons=2, frames=5):
    rng = np.random.default_rng(7)
    poses = rng.normal(size=(persons, frames, 17, 3))
    times = np.tile(np.arange(1, frames + 1) * 0.02 - 0.01, (persons, 1))
    labels = rng.integers(0, 13, size=(persons, frames))
    return [4, 9][:persons], poses, times, labels


@pytest.mark.parametrize('deserialise', [False, True])
def test_forecast_cloud_layout_and_values(deserialise):
    ids, poses, times, labels = forecast()
    msg = messages.forecast_cloud(HEADER, ids, poses, times, labels)
    assert [(f.name, f.offset, f.datatype, f.count) for f in msg.fields] == [
        ('x', 0, PointField.FLOAT32, 1), ('y', 4, PointField.FLOAT32, 1),
        ('z', 8, PointField.FLOAT32, 1), ('t', 12, PointField.FLOAT32, 1),
        ('person', 16, PointField.UINT32, 1), ('joint', 20, PointField.UINT16, 1),
        ('label', 22, PointField.UINT8, 1)]
    assert (msg.width, msg.height, msg.point_step) == (2 * 5 * 17, 1, 24)
    assert msg.row_step == len(msg.data) == 24 * msg.width
    if deserialise:
        msg = from_rosbags(msg, 'sensor_msgs/msg/PointCloud2')
    points = messages.cloud_array(msg).reshape(2, 5, 17)
    np.testing.assert_allclose(np.stack([points[a] for a in 'xyz'], -1), poses, rtol=1e-6)
    np.testing.assert_allclose(points['t'][..., 0], times, rtol=1e-6)
    assert (points['person'][:, 0, 0] == ids).all()
    assert (points['joint'][0, 0] == np.arange(17)).all()
    assert (points['label'][..., 3] == labels).all()


def test_forecast_points_put_the_current_pose_first():
    ids, poses, times, labels = forecast()
    current = poses[:, 0] - 0.01
    msg = messages.forecast_points(HEADER, ids, current, np.array([4, 5]), poses, times,
                                   labels)
    points = messages.cloud_array(msg).reshape(2, 6, 17)
    np.testing.assert_allclose(np.stack([points[a] for a in 'xyz'], -1)[:, 0], current,
                               rtol=1e-6)
    np.testing.assert_allclose(points['t'][:, 0, 0], times[:, 0] - DT, rtol=1e-6)
    assert (points['label'][:, 0, 0] == [4, 5]).all()
    np.testing.assert_allclose(np.stack([points[a] for a in 'xyz'], -1)[:, 1:], poses,
                               rtol=1e-6)


def test_an_empty_cloud_says_nobody_is_there():
    msg = messages.empty_cloud(HEADER)
    assert msg.width == 0 and len(messages.cloud_array(msg)) == 0
    assert [f.name for f in msg.fields] == ['x', 'y', 'z', 't', 'person', 'joint', 'label']


def test_forecast_trajectory_serialised_from_arrays():
    ids, poses, times, _ = forecast()
    msg = deserialize_message(trajectory_cdr(HEADER, ids, poses, times[0]),
                              MultiDOFJointTrajectory)
    assert msg.header == HEADER
    assert msg.joint_names[:2] == ['4/pelvis', '4/r_hip']
    assert msg.joint_names[17] == '9/pelvis' and len(msg.joint_names) == 34
    assert len(msg.points) == 5
    point = msg.points[2]
    assert point.time_from_start.sec == 0
    assert point.time_from_start.nanosec == pytest.approx(0.05e9, abs=1)
    t = point.transforms[17 + JOINT_INDEX['head']].translation
    np.testing.assert_array_equal([t.x, t.y, t.z], poses[1, 2, JOINT_INDEX['head']])
    assert point.transforms[0].rotation.w == 1.0 and point.transforms[0].rotation.x == 0.0
    assert not point.velocities and not point.accelerations


@pytest.mark.parametrize('frame_id, persons', [('', 0), ('a', 1), ('base_link', 3)])
def test_trajectory_bytes_read_back_as_rclpy_writes_them(frame_id, persons):
    """Every alignment case (string lengths, empty sequences) reads back field for field."""
    poses = np.random.default_rng(persons).normal(size=(persons, 4, 17, 3))
    header = messages.make_header(frame_id, 1234.5)
    times = np.arange(1, 5) * DT + 0.013
    reference = MultiDOFJointTrajectory(
        header=header, joint_names=[f'{p}/{j}' for p in range(persons) for j in JOINT_NAMES],
        points=[MultiDOFJointTrajectoryPoint(
            transforms=[Transform(translation=Vector3(x=x, y=y, z=z))
                        for x, y, z in np.swapaxes(poses, 0, 1)[k].reshape(-1, 3).tolist()],
            time_from_start=Duration(sec=0, nanosec=int(round(t * 1e9))))
            for k, t in enumerate(times)])
    serialised = trajectory_cdr(header, range(persons), poses, times)
    assert deserialize_message(serialised, MultiDOFJointTrajectory) == reference
    assert len(serialised) == len(serialize_message(reference))


def test_diagnostics_carry_key_values():
    msg = messages.diagnostics(HEADER, 'symlabel: forecaster', b'\x01', 'input problems',
                               {'tracked_persons': 2, 'input_rate_hz': '30.0'})
    status = msg.status[0]
    assert status.level == b'\x01' and status.name == 'symlabel: forecaster'
    assert {kv.key: kv.value for kv in status.values} == {'tracked_persons': '2',
                                                          'input_rate_hz': '30.0'}


# --- RViz markers -------------------------------------------------------------------------

def test_forecast_horizons_end_at_the_horizon():
    assert markers.forecast_horizons(1.0) == [0.25, 0.5, 1.0]
    assert markers.forecast_horizons(0.1) == [0.1]
    assert markers.forecast_horizons(4.0) == [0.25, 0.5, 1.0, 2.0, 3.0, 4.0]
    assert len(markers.forecast_horizons(3.5)) <= markers.FORECAST_SLOTS


def test_person_markers_have_stable_namespaces_and_ids():
    _, poses, _, _ = forecast(frames=50)
    msg = deserialize_message(markers.forecast_markers(
        HEADER, [4, 9], poses[:, -1], poses, 1.0, ['4: walking', '9: standing']), MarkerArray)
    added = {(m.ns, m.id) for m in msg.markers if m.action == Marker.ADD}
    deleted = {(m.ns, m.id) for m in msg.markers if m.action == Marker.DELETE}
    for pid in (4, 9):
        assert {('observed', pid * 10), ('label', pid * 10)} <= added
        assert {('forecast', pid * 10 + k) for k in range(3)} <= added
        # Slots of longer horizons are deleted, so a shorter horizon leaves nothing behind.
        assert {('forecast', pid * 10 + k) for k in range(3, markers.FORECAST_SLOTS)} <= deleted
    observed = next(m for m in msg.markers if m.ns == 'observed' and m.id == 40)
    assert observed.type == Marker.LINE_LIST and len(observed.points) == 2 * 16
    assert observed.header.frame_id == 'depth_camera_link'
    label = next(m for m in msg.markers if m.ns == 'label' and m.id == 90)
    assert label.type == Marker.TEXT_VIEW_FACING and label.text == '9: standing'
    assert label.pose.position.z > poses[1, -1, JOINT_INDEX['head'], 2]
    ends = [[p.x, p.y, p.z] for p in observed.points[6:8]]  # the fourth bone
    np.testing.assert_array_equal(ends, poses[0, -1][list(BONES[3])])
    assert label.pose.orientation.w == 1.0 and observed.scale.x == markers.LINE_WIDTH


@pytest.mark.parametrize('persons, horizon', [(0, 1.0), (1, 0.1), (3, 4.0)])
def test_marker_bytes_read_back_and_rewrite_as_rclpy_writes_them(persons, horizon):
    """The bytes are what rclpy would serialise for the same markers (lengths, order)."""
    poses = np.random.default_rng(persons).normal(size=(persons, 200, 17, 3))
    data = markers.forecast_markers(HEADER, list(range(persons)), poses[:, 0], poses,
                                    horizon, [f'{p}: a label' for p in range(persons)])
    msg = deserialize_message(data, MarkerArray)
    assert len(serialize_message(msg)) == len(data)
    assert deserialize_message(serialize_message(msg), MarkerArray) == msg
    assert all(m.header == HEADER for m in msg.markers)


def test_skeleton_colours_by_side_and_by_horizon():
    _, poses, _, _ = forecast(persons=1, frames=50)
    msg = deserialize_message(markers.forecast_markers(
        HEADER, [4], poses[:, -1], poses, 1.0, ['4: walking']), MarkerArray)
    observed = next(m for m in msg.markers if m.ns == 'observed')
    colours = {(round(c.r, 2), round(c.b, 2)) for c in observed.colors}
    assert (0.1, 1.0) in colours and (1.0, 0.1) in colours  # blue left, red right
    near, far = [next(m for m in msg.markers if m.ns == 'forecast' and m.id == 40 + k)
                 for k in (0, 2)]
    assert (near.colors[0].r, near.colors[0].g) == (1.0, 1.0)  # yellow
    assert (far.colors[0].r, far.colors[0].g) == (0.0, 1.0)  # green


def test_vanished_persons_lose_every_marker():
    msg = markers.deleted_markers(HEADER, [4])
    assert all(m.action == Marker.DELETE for m in msg.markers)
    assert {(m.ns, m.id) for m in msg.markers} == (
        {('observed', 40), ('label', 40)}
        | {('forecast', 40 + k) for k in range(markers.FORECAST_SLOTS)})


def test_outputs_come_points_first_and_only_those_wanted():
    """The node publishes each output as it is built: the guard's point cloud first."""
    poses = np.random.default_rng(0).normal(size=(2, 5, 17, 3))
    publication = Publication(messages.make_header('map', 12.5), (3, 7), poses[:, 0],
                              np.zeros(2, int), poses, np.tile(np.arange(1, 6) * DT, (2, 1)),
                              np.zeros((2, 5), int), ['3: walking', '7: walking'], 0.1)
    built = outputs.build(publication, set(outputs.TOPICS))
    assert next(built)[0] == 'points'   # made before any other output is built
    assert [name for name, _ in built] == ['trajectory', 'labels', 'markers']
    assert [name for name, _ in outputs.build(publication, {'markers', 'points'})] == \
        ['points', 'markers']
