# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A one-line progress report of long work: done of total, rate and ETA.

It rewrites one line of a terminal (stderr by default) a few times a second and ends it
when the work is done; where the stream is no terminal (a log file, CI, a pipe) it
prints nothing, so logs keep only the final summaries.
"""

import sys
import time
from typing import Callable, Optional, TextIO


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    return f'{seconds // 60}:{seconds % 60:02d}' if seconds >= 60 else f'{seconds} s'


def _rate(rate: float, unit: str) -> str:
    """Units per second, or seconds per unit where fewer than one comes a second."""
    if rate >= 1.0 or rate <= 0.0:
        return f'{rate:.0f}{unit}/s'
    return f'{1.0 / rate:.1f} s each'


class Progress:
    """Progress of ``total`` units of work (``unit``: what one is) under a label."""

    def __init__(self, total: Optional[int], what: str, unit: str = '',
                 stream: TextIO = None, every: float = 0.25,
                 clock: Callable[[], float] = time.monotonic):
        self.total, self.what, self.unit = total, what, unit
        self.stream = sys.stderr if stream is None else stream
        self.live = self.stream.isatty()
        self.every, self.clock = every, clock
        self.start = self.shown = clock()
        self.done = 0

    def line(self, done: int) -> str:
        """Return the report after ``done`` units: count, share, rate and time left."""
        elapsed = max(self.clock() - self.start, 1e-9)
        rate = done / elapsed
        unit = f' {self.unit}' if self.unit else ''
        if not self.total:
            return f'{self.what}: {done}{unit}, {_rate(rate, unit)}, {_duration(elapsed)}'
        left = (self.total - done) / rate if rate > 0 else float('inf')
        eta = _duration(left) if left != float('inf') else '?'
        return (f'{self.what}: {done}/{self.total}{unit} ({100 * done / self.total:.0f} %), '
                f'{_rate(rate, unit)}, ETA {eta}')

    def update(self, done: int) -> None:
        """Report ``done`` units (a few times a second at most; always at the total)."""
        self.done = done
        now = self.clock()
        finished = self.total is not None and done >= self.total
        if self.live and (now - self.shown >= self.every or finished):
            self.shown = now
            print(f'\r{self.line(done)}\033[K', end='\n' if finished else '',
                  file=self.stream, flush=True)
            if finished:
                self.live = False  # the line is ended; nothing more on it

    def close(self) -> None:
        """End the line where the work stopped short of its total (or had none)."""
        if self.live and self.done:
            print(f'\r{self.line(self.done)}\033[K', file=self.stream, flush=True)
        self.live = False
