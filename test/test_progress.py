# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Progress lines of long work: rate and ETA on a terminal, nothing elsewhere."""

import io

from symlabel_ros.progress import Progress


class Terminal(io.StringIO):
    """A stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


class Clock:
    """A clock the test sets."""

    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_terminal_gets_rate_and_eta_and_an_ended_line():
    stream, clock = Terminal(), Clock()
    progress = Progress(100, 'forecasting', 'frames', stream=stream, clock=clock)
    clock.now = 2.0
    progress.update(25)
    assert stream.getvalue().endswith('forecasting: 25/100 frames (25 %), 12 frames/s, '
                                      'ETA 6 s\033[K')
    clock.now = 2.1
    progress.update(26)  # within a quarter second: not redrawn
    assert stream.getvalue().count('\r') == 1
    clock.now = 8.0
    progress.update(100)
    assert stream.getvalue().endswith('ETA 0 s\033[K\n')
    progress.close()
    assert stream.getvalue().count('\r') == 2


def test_open_ended_work_reports_count_and_rate():
    stream, clock = Terminal(), Clock()
    progress = Progress(None, 'replaying', 'frames', stream=stream, clock=clock)
    clock.now = 90.0
    progress.update(2700)
    progress.close()
    assert stream.getvalue().endswith('replaying: 2700 frames, 30 frames/s, 1:30\033[K\n')


def test_quiet_when_not_a_terminal():
    stream = io.StringIO()
    progress = Progress(10, 'reading', stream=stream)
    for done in range(1, 11):
        progress.update(done)
    progress.close()
    assert stream.getvalue() == ''


def test_slow_work_reports_seconds_each():
    progress = Progress(24, 'predictor section', 'cases', stream=io.StringIO(), clock=Clock())
    progress.clock.now = 90.0
    assert progress.line(3) == 'predictor section: 3/24 cases (12 %), 30.0 s each, ETA 10:30'
