# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
What the benchmark reads of processes and of the machine, from /proc (Linux).

The node's figures are those of its process tree: the node and its inference child
(engine 'process'). Every reading is best effort: a process that has gone reads as
nothing (empty dict, None), never as an error.
"""

from importlib import metadata
import os
from pathlib import Path
import platform
import time
from typing import Dict, List, Optional


def path_with_first(tree) -> str:
    """PYTHONPATH with the source tree ``tree`` first: a child imports that checkout's package."""
    rest = [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]
    return os.pathsep.join([str(tree)] + rest)


def rss_mb(pid='self') -> Dict[str, float]:
    """Resident and peak resident memory of one process (MB): rss_mb, peak_rss_mb."""
    out = {}
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            key, _, value = line.partition(':')
            if key in ('VmRSS', 'VmHWM'):
                out['rss_mb' if key == 'VmRSS' else 'peak_rss_mb'] = \
                    round(int(value.split()[0]) / 1024.0, 1)
    except (OSError, ValueError, IndexError):
        pass
    return out


def children(pid) -> List[int]:
    """Child processes of a process (the node's inference process)."""
    try:
        return [int(c) for task in Path(f'/proc/{pid}/task').iterdir()
                for c in (task / 'children').read_text().split()]
    except OSError:
        return []


def tree(pid) -> List[int]:
    """List a process and all its descendants."""
    out, todo = [], [pid]
    while todo:
        process = todo.pop()
        out.append(process)
        todo.extend(children(process))
    return out


def tree_rss_mb(pid) -> Dict[str, float]:
    """Memory of a process and of its descendants, summed (MB): rss_mb, peak_rss_mb."""
    parts = [rss_mb(p) for p in tree(pid)]
    return {key: round(sum(part.get(key, 0.0) for part in parts), 1)
            for key in ('rss_mb', 'peak_rss_mb')}


def cpu_seconds(pid) -> Optional[float]:
    """User + system CPU seconds so far of a process and its descendants (None: gone)."""
    total = 0.0
    for process in tree(pid):
        try:
            fields = Path(f'/proc/{process}/stat').read_text().rsplit(')', 1)[1].split()
        except OSError:
            if process == pid:
                return None
            continue
        total += (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    return total


class CpuMeter:
    """CPU use of a process tree between readings, in % of one core."""

    def __init__(self, pid):
        self.pid = pid
        self._cpu, self._wall = cpu_seconds(pid), time.monotonic()

    def read(self) -> Optional[float]:
        """Percent of one core since the last reading (or since made); None if gone."""
        cpu, wall = cpu_seconds(self.pid), time.monotonic()
        percent = None
        if cpu is not None and self._cpu is not None and wall > self._wall:
            percent = round(100.0 * (cpu - self._cpu) / (wall - self._wall), 1)
        self._cpu, self._wall = cpu, wall
        return percent


def machine() -> Dict:
    """Describe the machine the figures were measured on."""
    try:
        load = [float(x) for x in Path('/proc/loadavg').read_text().split()[:3]]
    except OSError:
        load = []
    model = platform.processor()
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                model = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    try:
        torch_version = metadata.version('torch')
    except metadata.PackageNotFoundError:
        torch_version = 'none'
    return {'cpus': os.cpu_count(), 'cpu': model, 'load_average_1_5_15': load,
            'torch': torch_version, 'python': platform.python_version(),
            'time_utc': time.strftime('%Y-%m-%d %H:%M:%S', time.gmtime())}
