# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Serialised ROS 2 messages written straight from arrays (XCDR1, little endian).

rclpy builds a Python object for every point of a message and converts each again to
publish it; for the forecast's trajectory and markers that cost more than the forecast.
Publishers and rosbag2 take serialised bytes too. The writers of ``trajectory_cdr`` and
``marker_cdr`` use this cursor; their tests read the bytes back with rclpy.
"""

import struct

import numpy as np

ENCAPSULATION = b'\x00\x01\x00\x00'   # CDR little endian
_U32 = struct.Struct('<I')
_I32 = struct.Struct('<i')
_TIME = struct.Struct('<iI')


class CdrWriter:
    """Bytes with CDR alignment, counted from the end of the encapsulation header."""

    def __init__(self):
        self.parts, self.size = [ENCAPSULATION], 0

    def align(self, size: int) -> None:
        pad = -self.size % size
        if pad:
            self.write(b'\x00' * pad)

    def write(self, data: bytes) -> None:
        self.parts.append(data)
        self.size += len(data)

    def string(self, text: str) -> None:
        data = text.encode() + b'\x00'
        self.align(4)
        self.write(_U32.pack(len(data)) + data)

    def count(self, n: int) -> None:
        """Write a sequence's length (or any uint32)."""
        self.align(4)
        self.write(_U32.pack(n))

    def int32(self, value: int) -> None:
        self.align(4)
        self.write(_I32.pack(value))

    def boolean(self, value: bool) -> None:
        self.write(b'\x01' if value else b'\x00')

    def stamp(self, sec: int, nanosec: int) -> None:
        self.align(4)
        self.write(_TIME.pack(sec, nanosec))

    def duration(self, seconds: float) -> None:
        self.stamp(*divmod(int(round(seconds * 1e9)), 1_000_000_000))

    def header(self, header) -> None:
        """Write a std_msgs/Header of anything with stamp.sec, stamp.nanosec, frame_id."""
        self.stamp(header.stamp.sec, header.stamp.nanosec)
        self.string(header.frame_id)

    def doubles(self, values: np.ndarray) -> None:
        """Write float64 values (a struct of doubles or an array of them)."""
        self.align(8)
        self.write(np.ascontiguousarray(values, '<f8').tobytes())

    def floats(self, values: np.ndarray) -> None:
        self.align(4)
        self.write(np.ascontiguousarray(values, '<f4').tobytes())

    def sequence(self, values: np.ndarray, kind: str) -> None:
        """Write a sequence of structs of one number type: [N, fields] of '<f8' or '<f4'."""
        self.count(len(values))
        if len(values):
            (self.doubles if kind == '<f8' else self.floats)(values)

    def data(self) -> bytes:
        return b''.join(self.parts)
