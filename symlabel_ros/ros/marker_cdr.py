# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Read and write serialised visualization_msgs/MarkerArrays without building them.

rclpy turns every Marker of a body tracker's MarkerArray into about a dozen Python
objects (header, pose, texture, mesh file...): 4 persons of 32 joints at 50 Hz took
the node's whole GIL. The node subscribes with ``raw=True`` instead and this module
walks the CDR bytes (XCDR1, as ROS 2 serialises them) for the few fields it needs:
each marker's stamp, frame_id, id, action and position.

A tracker's markers usually all have the layout of the first one (the same string and
sequence lengths). Then every field sits at the same offset in each marker, and all
markers are read at once with numpy (``_read_uniform``); otherwise marker by marker.
Either way the fields come out as arrays (``Markers``), as the adapter uses them.

The node's own markers (``markers.forecast_markers``: line lists of every skeleton
drawn) are written the same way round, from arrays (``write_marker_array``): as rclpy
messages they cost about 4.5 ms of every 8-person forecast.
"""

import struct
from typing import List, NamedTuple, Optional, Sequence

import numpy as np

from symlabel_ros.ros.cdr_writer import CdrWriter

_ENCAPSULATION = {b'\x00\x00': '>', b'\x00\x01': '<'}  # CDR big / little endian


class Markers(NamedTuple):
    """The fields the k4a adapter reads, one row per Marker."""

    sec: np.ndarray        # [N] int
    nanosec: np.ndarray    # [N] int
    frame_ids: List[str]
    ids: np.ndarray        # [N] int
    actions: np.ndarray    # [N] int
    positions: np.ndarray  # [N, 3] float (pose.position)

    @classmethod
    def of_rows(cls, rows: List[tuple]) -> 'Markers':
        """Stack (sec, nanosec, frame_id, id, action, (x, y, z)) rows."""
        if not rows:
            return cls(np.zeros(0, int), np.zeros(0, int), [], np.zeros(0, int),
                       np.zeros(0, int), np.zeros((0, 3)))
        sec, nanosec, frame_ids, ids, actions, positions = zip(*rows)
        return cls(np.array(sec), np.array(nanosec), list(frame_ids), np.array(ids),
                   np.array(actions), np.array(positions, dtype=float))


class MalformedMessage(ValueError):
    """Bytes that are not a MarkerArray of this ROS distribution."""


class _Reader:
    """A cursor over a CDR payload; alignment counts from the end of the 4-byte header."""

    def __init__(self, data: bytes):
        if len(data) < 4 or bytes(data[:2]) not in _ENCAPSULATION:
            raise MalformedMessage('not a CDR-encapsulated message')
        self.data, self.at = data, 4
        self.order = order = _ENCAPSULATION[bytes(data[:2])]
        # While the first marker is read: where its fields and length fields start.
        self.fields: Optional[dict] = None
        self.u32 = struct.Struct(order + 'I')
        self.stamp = struct.Struct(order + 'iI')
        self.marker = struct.Struct(order + 'iii')  # id, type, action
        self.point = struct.Struct(order + '3d')

    def align(self, size: int):
        self.at += -(self.at - 4) % size

    def unpack(self, layout: struct.Struct, align: int = 4, name: str = ''):
        self.align(align)
        if self.fields is not None and name:
            self.fields.setdefault(name, []).append(self.at)
        values = layout.unpack_from(self.data, self.at)
        self.at += layout.size
        return values

    def count(self) -> int:
        return self.unpack(self.u32, name='length')[0]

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


def read_marker_array(data: bytes) -> Markers:
    """Each marker's stamp, frame_id, id, action and position; MalformedMessage if bad."""
    reader = _Reader(data)
    try:
        count = reader.count()
        if count == 0:
            return Markers.of_rows([])
        start, reader.fields = reader.at, {}
        first = _read_marker(reader)
        uniform = _read_uniform(reader, start, count) if count > 1 else None
        if uniform is not None:
            return uniform
        reader.fields = None
        return Markers.of_rows([first] + [_read_marker(reader) for _ in range(count - 1)])
    except struct.error as error:
        raise MalformedMessage(f'message ends early: {error}') from None


def _read_uniform(r: _Reader, start: int, count: int) -> Optional[Markers]:
    """
    Read all markers at once if each has the first one's layout, else return None.

    The first marker was read from ``start`` to ``r.at`` with its offsets recorded; the
    next one starts at the next 4-byte boundary. The walk depends only on the length
    fields and on alignment to 8 bytes: if that stride is a multiple of 8 and every
    marker's length fields equal the first one's, every marker's fields lie at the
    first one's offsets.
    """
    span = r.at - start
    stride = span + -(r.at - 4) % 4
    if stride % 8 or start + (count - 1) * stride + span > len(r.data):
        return None
    rows = np.lib.stride_tricks.as_strided(np.frombuffer(r.data, np.uint8, offset=start),
                                           (count, span), (stride, 1), writeable=False)
    lengths = [at - start for at in r.fields['length']]
    columns = (np.array(lengths)[:, None] + np.arange(4)).ravel()
    if not (rows[:, columns] == rows[0, columns]).all():
        return None

    def values(at: int, kind: str, n: int) -> np.ndarray:
        offset = at - start
        size = n * np.dtype(kind).itemsize
        return np.ascontiguousarray(rows[:, offset:offset + size]).view(r.order + kind)

    stamp, marker = r.fields['stamp'][0], r.fields['marker'][0]
    sec, nanosec = values(stamp, 'i4', 1)[:, 0], values(stamp + 4, 'u4', 1)[:, 0]
    ids, _, actions = values(marker, 'i4', 3).T  # id, type, action
    points = values(r.fields['point'][0], 'f8', 3)
    name = lengths[0] + 4  # frame_id, the first string: its bytes without the NUL
    size = int(r.u32.unpack_from(r.data, start + lengths[0])[0]) - 1
    names = rows[:, name:name + size]
    frames = ([bytes(names[0]).decode('utf-8', 'replace')] * count
              if (names == names[0]).all()
              else [bytes(n).decode('utf-8', 'replace') for n in names])
    return Markers(sec, nanosec, frames, ids, actions, points)


def _read_marker(r: _Reader) -> tuple:
    sec, nanosec = r.unpack(r.stamp, name='stamp')
    frame_id = r.string().decode('utf-8', 'replace')
    r.skip_string()  # ns
    marker_id, _, action = r.unpack(r.marker, name='marker')
    x, y, z = r.unpack(r.point, 8, name='point')  # pose.position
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
    return sec, nanosec, frame_id, marker_id, action, (x, y, z)


class MarkerSpec(NamedTuple):
    """The fields of a Marker the node sets; the others keep their defaults."""

    ns: str
    marker_id: int
    kind: int                                       # Marker.type
    action: int
    position: Sequence[float] = (0.0, 0.0, 0.0)
    scale: Sequence[float] = (0.0, 0.0, 0.0)
    color: Sequence[float] = (0.0, 0.0, 0.0, 0.0)   # r, g, b, a
    points: Optional[np.ndarray] = None             # [N, 3]
    colors: Optional[np.ndarray] = None             # [N, 4] r, g, b, a
    text: str = ''


_IDENTITY_POSE_ORIENTATION = (0.0, 0.0, 0.0, 1.0)
_NONE = np.zeros((0, 3))


def write_marker_array(header, markers: Sequence[MarkerSpec]) -> bytes:
    """Serialise a MarkerArray whose markers all carry ``header``."""
    out = CdrWriter()
    out.count(len(markers))
    for marker in markers:
        _write_marker(out, header, marker)
    return out.data()


def _write_marker(out: CdrWriter, header, m: MarkerSpec) -> None:
    """Write the fields in the order _read_marker skips them."""
    out.header(header)
    out.string(m.ns)
    out.int32(m.marker_id)
    out.int32(m.kind)
    out.int32(m.action)
    out.doubles(np.concatenate([m.position, _IDENTITY_POSE_ORIENTATION, m.scale]))
    out.floats(m.color)
    out.stamp(0, 0)            # lifetime: forever
    out.boolean(False)         # frame_locked
    out.sequence(_NONE if m.points is None else m.points, '<f8')
    out.sequence(np.zeros((0, 4)) if m.colors is None else m.colors, '<f4')
    out.string('')             # texture_resource
    out.stamp(0, 0)            # texture (sensor_msgs/CompressedImage): header,
    out.string('')
    out.string('')             # format,
    out.count(0)               # data
    out.count(0)               # uv_coordinates
    out.string(m.text)
    out.string('')             # mesh_resource
    out.string('')             # mesh_file.filename
    out.count(0)               # mesh_file.data
    out.boolean(False)         # mesh_use_embedded_materials
