# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Skeleton messages in, forecast messages out.

Inputs are read with plain attribute access, so the adapters work on rclpy messages
and on messages deserialised by rosbags alike. Outputs are rclpy messages built from
numpy arrays; the PointCloud2 layout is ``CLOUD_DTYPE``, which numpy reads back without
copying (``cloud_array``).
"""

from dataclasses import dataclass, field
from typing import Dict, Mapping, Sequence

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseArray, Vector3
import numpy as np
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import ColorRGBA, Header, String
from visualization_msgs.msg import Marker, MarkerArray

from symlabel_ros.resample import DT
from symlabel_ros.ros import marker_cdr
from symlabel_ros.skeleton import JOINT_NAMES, NUM_JOINTS, SkeletonSource, SOURCES, \
    TRACKER_LAYOUTS

K4A = SOURCES['k4abt']
K4A_ID_STRIDE = 100  # marker id = body_id * 100 + joint index (Azure Kinect ROS driver)
BAD_MARKER_ID = 'bad_marker_id'
WRONG_JOINT_COUNT = 'wrong_joint_count'
MALFORMED_MESSAGE = 'malformed_message'
_MARKER_ADD = 0

CLOUD_DTYPE = np.dtype({
    'names': ['x', 'y', 'z', 't', 'person', 'joint', 'label'],
    'formats': ['<f4', '<f4', '<f4', '<f4', '<u4', '<u2', 'u1'],
    'offsets': [0, 4, 8, 12, 16, 20, 22],
    'itemsize': 24,
})
_POINT_FIELD_TYPES = {
    np.dtype('<f4'): PointField.FLOAT32, np.dtype('<f8'): PointField.FLOAT64,
    np.dtype('<u4'): PointField.UINT32, np.dtype('<u2'): PointField.UINT16,
    np.dtype('u1'): PointField.UINT8, np.dtype('<i4'): PointField.INT32,
    np.dtype('<i2'): PointField.INT16, np.dtype('i1'): PointField.INT8,
}
_NUMPY_TYPES = {code: dtype for dtype, code in _POINT_FIELD_TYPES.items()}

# The canonical joint each k4abt joint is drawn from (joints the canonical lacks: nearest).
K4A_FROM_CANONICAL = K4A.canonical_of_joint


@dataclass
class Observation:
    """One input message: header, person id -> [17, 3] joints (NaN = unseen), rejects."""

    header: object = None
    bodies: Dict[int, np.ndarray] = field(default_factory=dict)
    rejected: Dict[str, int] = field(default_factory=dict)


def make_header(frame_id: str, seconds: float) -> Header:
    """Make a header stamped at ``seconds``."""
    sec = int(np.floor(seconds))
    nanosec = min(int(round((seconds - sec) * 1e9)), 999999999)
    return Header(frame_id=frame_id, stamp=Time(sec=sec, nanosec=nanosec))


def _duration(seconds: float) -> Duration:
    nanoseconds = int(round(seconds * 1e9))
    return Duration(sec=nanoseconds // 1000000000, nanosec=nanoseconds % 1000000000)


def _position(pose) -> tuple:
    p = pose.position
    return (p.x, p.y, p.z)


# --- inputs ----------------------------------------------------------------------------

def from_k4a_markers(msg, layout: SkeletonSource = K4A) -> Observation:
    """
    Read the bodies of an Azure Kinect body_tracking_data MarkerArray.

    Marker id = body_id * 100 + the joint's index in ``layout`` (the k4abt joints, or
    another tracker's that a relay publishes so). Markers with a negative id or a joint
    index beyond the layout's are counted as bad and skipped; joints a body lacks are NaN.
    """
    return _k4a_observation(marker_cdr.Markers.of_rows([
        (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id, m.id, m.action,
         _position(m.pose)) for m in msg.markers]), layout)


def from_k4a_cdr(data: bytes, layout: SkeletonSource = K4A) -> Observation:
    """
    Read the bodies of a serialised MarkerArray, as ``from_k4a_markers`` does.

    Raises marker_cdr.MalformedMessage for bytes that are no MarkerArray.
    """
    return _k4a_observation(marker_cdr.read_marker_array(data), layout)


def k4a_cdr_observation(data: bytes, layout: SkeletonSource = K4A) -> Observation:
    """``from_k4a_cdr``, with malformed bytes a counted rejection instead of an error."""
    try:
        return from_k4a_cdr(data, layout)
    except marker_cdr.MalformedMessage:
        return Observation(rejected={MALFORMED_MESSAGE: 1})


def _k4a_observation(markers: marker_cdr.Markers, layout: SkeletonSource) -> Observation:
    """Bodies from the markers' arrays; the header is the first kept marker's."""
    added = markers.actions == _MARKER_ADD
    body, joint = np.divmod(markers.ids, K4A_ID_STRIDE)
    bad = added & ((markers.ids < 0) | (joint >= layout.num_joints))
    kept = np.flatnonzero(added & ~bad)
    persons = np.unique(body[kept])
    joints = np.full((len(persons), layout.num_joints, 3), np.nan)
    joints[np.searchsorted(persons, body[kept]), joint[kept]] = markers.positions[kept]
    bodies = dict(zip(persons.tolist(), layout.to_canonical(joints)))
    header = None
    if len(kept):
        first = kept[0]
        header = Header(frame_id=markers.frame_ids[first],
                        stamp=Time(sec=int(markers.sec[first]),
                                   nanosec=int(markers.nanosec[first])))
    count = int(bad.sum())
    return Observation(header, bodies, {BAD_MARKER_ID: count} if count else {})


def names_layout(joint_names: Sequence[str]) -> SkeletonSource:
    """
    Return the layout of poses in the order of ``joint_names`` (a PoseArray's).

    Every canonical joint must be named exactly once; other names are poses to ignore.
    """
    names = list(joint_names)
    missing = [n for n in JOINT_NAMES if names.count(n) != 1]
    if missing:
        raise ValueError('joint_names must name each canonical joint exactly once; '
                         f'check: {", ".join(missing)}')
    return SkeletonSource('joint_names', len(names), tuple(names.index(n) for n in JOINT_NAMES),
                          tuple(names))


def input_layout(input_format: str, joint_layout: str = '',
                 joint_names: Sequence[str] = JOINT_NAMES) -> SkeletonSource:
    """
    Return what the joints of an input are (the node's joint_layout and joint_names).

    ``joint_layout`` names a tracker's (``skeleton.TRACKER_LAYOUTS``: marker joint ids or
    pose order); empty, the format's own: k4abt markers, poses after ``joint_names``.
    ValueError says what is wrong.
    """
    if joint_layout:
        if joint_layout not in TRACKER_LAYOUTS:
            raise ValueError(f'joint_layout must be empty or one of '
                             f'{", ".join(TRACKER_LAYOUTS)}, got {joint_layout!r}')
        return SOURCES[joint_layout]
    return names_layout(joint_names) if input_format == 'pose_array' else K4A


def from_pose_array(msg, layout: SkeletonSource, person_id: int = 0) -> Observation:
    """Read the one person of a PoseArray (orientations ignored); reject a wrong count."""
    if len(msg.poses) != layout.num_joints:
        return Observation(msg.header, {}, {WRONG_JOINT_COUNT: 1})
    positions = np.array([_position(pose) for pose in msg.poses], dtype=float)
    return Observation(msg.header, {person_id: layout.to_canonical(positions)})


# --- outputs ---------------------------------------------------------------------------

def forecast_cloud(header: Header, person_ids: Sequence[int], poses: np.ndarray,
                   times: np.ndarray, labels: np.ndarray) -> PointCloud2:
    """
    Build one point per (person, future frame, joint) of poses [P, H, 17, 3].

    ``times`` [P, H] are seconds ahead of the header stamp, ``labels`` [P, H] label ids.
    """
    persons, frames, joints = poses.shape[:3]
    shape = (persons, frames, joints)
    points = np.empty(shape, dtype=CLOUD_DTYPE)
    for axis, name in enumerate('xyz'):
        points[name] = poses[..., axis]
    points['t'] = np.broadcast_to(np.asarray(times)[:, :, None], shape)
    points['person'] = np.broadcast_to(np.asarray(person_ids)[:, None, None], shape)
    points['joint'] = np.broadcast_to(np.arange(joints), shape)
    points['label'] = np.broadcast_to(np.asarray(labels)[:, :, None], shape)
    fields = [PointField(name=name, offset=CLOUD_DTYPE.fields[name][1],
                         datatype=_POINT_FIELD_TYPES[CLOUD_DTYPE.fields[name][0]], count=1)
              for name in CLOUD_DTYPE.names]
    return PointCloud2(header=header, height=1, width=points.size, fields=fields,
                       is_bigendian=False, point_step=CLOUD_DTYPE.itemsize,
                       row_step=CLOUD_DTYPE.itemsize * points.size, is_dense=True,
                       data=points.tobytes())


def forecast_points(header: Header, person_ids: Sequence[int], current: np.ndarray,
                    current_labels: np.ndarray, poses: np.ndarray, times: np.ndarray,
                    labels: np.ndarray) -> PointCloud2:
    """
    Build the node's forecast cloud: each person's current pose, then the forecast.

    ``current`` [P, 17, 3] are the latest observed joints with their labels [P]; they
    come first, one 50 Hz frame before the first forecast frame (t <= 0: now), so that
    a consumer such as the guard counts where a person is as well as where they will be.
    """
    now = np.asarray(times)[:, :1] - DT
    return forecast_cloud(header, person_ids,
                          np.concatenate([np.asarray(current)[:, None], poses], axis=1),
                          np.concatenate([now, times], axis=1),
                          np.concatenate([np.asarray(current_labels)[:, None], labels], 1))


def empty_cloud(header: Header) -> PointCloud2:
    """Build the forecast cloud of an input with nobody tracked: 'nobody', not 'no news'."""
    return forecast_cloud(header, [], np.zeros((0, 0, NUM_JOINTS, 3)), np.zeros((0, 0)),
                          np.zeros((0, 0), dtype=int))


def cloud_array(msg) -> np.ndarray:
    """Return the points of a PointCloud2 as a structured array (a view of its data)."""
    dtype = np.dtype({
        'names': [f.name for f in msg.fields],
        'formats': [_NUMPY_TYPES[f.datatype] for f in msg.fields],
        'offsets': [f.offset for f in msg.fields],
        'itemsize': msg.point_step,
    })
    return np.frombuffer(msg.data, dtype=dtype, count=msg.width * msg.height)


def labels_message(lines: Sequence[str]) -> String:
    """Build the labels String: one line per person."""
    return String(data='\n'.join(lines))


def diagnostics(header: Header, name: str, level: bytes, message: str,
                values: Mapping[str, object]) -> DiagnosticArray:
    """Build a DiagnosticArray with one status of key/value pairs."""
    status = DiagnosticStatus(level=level, name=name, message=message, hardware_id=name,
                              values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    return DiagnosticArray(header=header, status=[status])


# --- skeleton messages from canonical joints (replay tool, tests) -----------------------

def k4a_markers(header: Header, bodies: Mapping[int, np.ndarray],
                lifetime: float = 0.25, layout: SkeletonSource = K4A) -> MarkerArray:
    """
    Build an Azure Kinect body_tracking_data MarkerArray of canonical [17, 3] bodies.

    ``layout``: another tracker's joints in the same id scheme (``from_canonical``).
    """
    markers = []
    for body, joints in bodies.items():
        k4a = layout.from_canonical(np.asarray(joints, dtype=float))
        markers.extend(
            Marker(header=header, id=body * K4A_ID_STRIDE + j, type=Marker.SPHERE,
                   action=Marker.ADD, pose=Pose(position=Point(x=x, y=y, z=z)),
                   scale=Vector3(x=0.05, y=0.05, z=0.05),
                   color=ColorRGBA(r=0.2, g=0.8, b=0.2, a=1.0),
                   lifetime=_duration(lifetime))
            for j, (x, y, z) in enumerate(k4a.tolist()))
    return MarkerArray(markers=markers)


def pose_array(header: Header, joints: np.ndarray, joint_names: Sequence[str] = JOINT_NAMES,
               layout: SkeletonSource = None) -> PoseArray:
    """
    Build a PoseArray of canonical [17, 3] joints in the order of ``joint_names``.

    ``layout``: a tracker's joints instead (``from_canonical``: its keypoints on the body).
    """
    if layout is None:
        names = names_layout(joint_names)
        positions = np.zeros((names.num_joints, 3))
        positions[list(names.table)] = joints
    else:
        positions = layout.from_canonical(np.asarray(joints, dtype=float))
    return PoseArray(header=header, poses=[Pose(position=Point(x=x, y=y, z=z))
                                           for x, y, z in positions.tolist()])
