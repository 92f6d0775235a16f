# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Input lag seen from rclpy's MessageInfo: messages lost per publisher, time queued."""

import time

from symlabel_ros.ros.input_watch import InputWatch


def info(sequence, publisher=b'a', waited_s=0.0):
    return {'source_timestamp': 0, 'received_timestamp': time.time_ns() - int(waited_s * 1e9),
            'publication_sequence_number': sequence, 'reception_sequence_number': None,
            'publisher_gid': {'implementation_identifier': 'rmw', 'data': publisher}}


def test_gaps_in_each_publishers_sequence_count_as_lost():
    watch = InputWatch()
    for sequence in (5, 6, 9, 10):  # 7 and 8 never read
        watch.note(info(sequence))
    for sequence in (1, 2, 3):      # another publisher, no gap
        watch.note(info(sequence, b'b'))
    watch.note(info(4))             # out of order (a late one): no loss
    assert watch.dropped == 2


def test_middlewares_without_sequence_numbers_count_nothing():
    watch = InputWatch()
    for _ in range(3):
        watch.note(dict(info(0), publication_sequence_number=None))
    assert watch.dropped == 0


def test_queue_delay_is_the_time_since_the_middleware_received_it():
    watch = InputWatch()
    assert watch.delay_ms(99) == 0.0
    watch.note(info(1, waited_s=0.05))
    watch.note(info(2, waited_s=0.0))
    assert watch.delay_ms(99) >= 49.0 and watch.delay_ms(0) < watch.delay_ms(99)
