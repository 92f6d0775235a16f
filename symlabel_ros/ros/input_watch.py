# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
How late input is read, and how much of it never was, from rclpy's MessageInfo.

A node that cannot keep up does not see it in its own callbacks: messages wait in the
subscription's queue (which then drops the oldest), and each callback still runs fast.
The middleware's receive time and each publisher's sequence numbers show both.
"""

from collections import deque
import time
from typing import Dict

import numpy as np

WINDOW = 200


class InputWatch:
    """Queue delays (s) of recent messages and messages lost per publisher."""

    def __init__(self):
        self.delays = deque(maxlen=WINDOW)
        self.dropped = 0
        self._last_sequence: Dict[bytes, int] = {}

    def note(self, info) -> None:
        """Record one message's MessageInfo (a dict), as the callback reads it."""
        received = info.get('received_timestamp') or 0
        if received > 0:   # the middleware's clock: system time in ns
            self.delays.append(max(time.time_ns() - received, 0) * 1e-9)
        sequence = info.get('publication_sequence_number')
        gid = info.get('publisher_gid')
        if not sequence or gid is None:   # not every middleware numbers its messages
            return
        key = bytes(gid.get('data', b'')) if isinstance(gid, dict) else bytes(gid)
        last = self._last_sequence.get(key)
        if last is not None and sequence > last + 1:
            self.dropped += sequence - last - 1
        if last is None or sequence > last:
            self._last_sequence[key] = sequence

    def delay_ms(self, q: float) -> float:
        """Return the q-th percentile of the recent queue delays in ms (0 without any)."""
        return float(np.percentile(self.delays, q)) * 1000.0 if self.delays else 0.0
