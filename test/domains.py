# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
DDS domains of a test run: a block of ids that no other run on this host holds.

conftest.py claims the block when pytest starts, with a lock file that goes with the
process, so suites run in parallel on one host (two clones, CI jobs, colcon test beside
make test) never share a domain. ROS_DOMAIN_ID is then the block's first id, for every
subprocess and the launch test; ``domain(k)`` is the k-th id of the block, for tests that
run several nodes that must not hear each other.
"""

import fcntl
import os
from pathlib import Path
import tempfile

# Domains 1-100: 0 is every ROS system's default, and up to 101 Fast DDS's ports stay
# below Linux's ephemeral port range.
BLOCK = 4
BLOCKS = 25
_lock = None


def claim_block() -> int:
    """Claim a free block, set ROS_DOMAIN_ID to its first id and return it."""
    global _lock
    start = os.getpid() % BLOCKS  # spreads runs over the range: the first free one wins
    for k in range(BLOCKS):
        first = 1 + ((start + k) % BLOCKS) * BLOCK
        path = Path(tempfile.gettempdir()) / f'symlabel_ros_test_domains_{first}.lock'
        try:
            lock = open(path, 'a')
        except OSError:  # another user's lock file
            continue
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            continue
        _lock = lock
        os.environ['ROS_DOMAIN_ID'] = str(first)
        return first
    raise RuntimeError(f'all {BLOCKS} blocks of test DDS domains are taken on this host')


def domain(k: int = 0) -> int:
    """Return the k-th DDS domain id of this run's block."""
    if not 0 <= k < BLOCK:
        raise ValueError(f'a run has {BLOCK} domains, not {k + 1}')
    return int(os.environ['ROS_DOMAIN_ID']) + k
