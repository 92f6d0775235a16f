# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Read the joints of a serialised visualization_msgs/MarkerArray without building it.

rclpy turns every Marker of a body tracker's MarkerArray into about a dozen Python
objects (header, pose, texture, mesh file...): 4 persons of 32 joints at 50 Hz took
the node's whole GIL. The node subscribes with ``raw=True`` instead and this module
walks the CDR bytes (XCDR1, as ROS 2 serialises them) for the few fields it needs:
each marker's stamp, frame_id, id, action and position.
"""

import struct
from typing import List, NamedTuple

_ENCAPSULATION = {b'\x00\x00': '>', b'\x00\x01': '<'}  # CDR big / little endian


class MarkerJoint(NamedTuple):
    """The fields of one Marker that the k4a adapter reads."""

    sec: int
    nanosec: int
    frame_id: str
    marker_id: int
    action: int
    x: float
    y: float
    z: float


class MalformedMessage(ValueError):
    """Bytes that are not a MarkerArray of this ROS distribution."""


class _Reader:
    """A cursor over a CDR payload; alignment counts from the end of the 4-byte header."""

    def __init__(self, data: bytes):
        if len(data) < 4 or bytes(data[:2]) not in _ENCAPSULATION:
            raise MalformedMessage('not a CDR-encapsulated message')
        self.data, self.at = data, 4
        order = _ENCAPSULATION[bytes(data[:2])]
        self.u32 = struct.Struct(order + 'I')
        self.stamp = struct.Struct(order + 'iI')
        self.marker = struct.Struct(order + 'iii')  # id, type, action
        self.point = struct.Struct(order + '3d')

    def align(self, size: int):
        self.at += -(self.at - 4) % size

    def unpack(self, layout: struct.Struct, align: int = 4):
        self.align(align)
        values = layout.unpack_from(self.data, self.at)
        self.at += layout.size
        return values

    def count(self) -> int:
        return self.unpack(self.u32)[0]

    def skip(self, size: int, align: int = 1):
        """Skip ``size`` bytes (after aligning); past the end is malformed."""
        self.align(align)
        self.at += size
        if self.at > len(self.data):
            raise MalformedMessage('message ends early')

    def string(self) -> bytes:
        length = self.count()
        start = self.at
        self.skip(length)
        return bytes(self.data[start:start + length - 1])  # without the NUL

    def skip_string(self):
        self.skip(self.count())

    def skip_sequence(self, item_size: int, item_align: int):
        count = self.count()
        if count:
            self.skip(count * item_size, item_align)

    def skip_header(self):
        self.unpack(self.stamp)
        self.skip_string()


def read_marker_array(data: bytes) -> List[MarkerJoint]:
    """Each marker's stamp, frame_id, id, action and position; MalformedMessage if bad."""
    reader = _Reader(data)
    try:
        return [_read_marker(reader) for _ in range(reader.count())]
    except struct.error as error:
        raise MalformedMessage(f'message ends early: {error}') from None


def _read_marker(r: _Reader) -> MarkerJoint:
    sec, nanosec = r.unpack(r.stamp)
    frame_id = r.string().decode('utf-8', 'replace')
    r.skip_string()  # ns
    marker_id, _, action = r.unpack(r.marker)
    x, y, z = r.unpack(r.point, 8)  # pose.position
    r.skip(4 * 8 + 3 * 8, 8)  # pose.orientation, scale
    r.skip(4 * 4 + 2 * 4 + 1, 4)  # color, lifetime, frame_locked
    r.skip_sequence(3 * 8, 8)  # points
    r.skip_sequence(4 * 4, 4)  # colors
    r.skip_string()  # texture_resource
    r.skip_header()  # texture (sensor_msgs/CompressedImage)
    r.skip_string()  # texture.format
    r.skip_sequence(1, 1)  # texture.data
    r.skip_sequence(2 * 4, 4)  # uv_coordinates
    r.skip_string()  # text
    r.skip_string()  # mesh_resource
    r.skip_string()  # mesh_file.filename
    r.skip_sequence(1, 1)  # mesh_file.data
    r.skip(1)  # mesh_use_embedded_materials
    return MarkerJoint(sec, nanosec, frame_id, marker_id, action, x, y, z)
