# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: the real CMU data beside the repository; the run's DDS domains."""

import os
from pathlib import Path

import domains
import pytest

CMU_ROOT = Path(__file__).resolve().parents[1].parent / 'shared' / 'data' / 'cmu_mocap'
H36M_SKELETON = CMU_ROOT.parent / 'h36m_format' / 'skeleton.json'


def pytest_configure(config):
    # Before any test starts a node: DDS on this host only, on this run's own domains.
    domains.claim_block()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def pytest_report_header(config):
    first = domains.domain(0)
    return f'ROS_DOMAIN_ID {first} (this run holds {first}-{first + domains.BLOCK - 1})'


@pytest.fixture(scope='session')
def cmu_root() -> Path:
    if not CMU_ROOT.is_dir():
        pytest.skip(f'CMU data not found at {CMU_ROOT}')
    return CMU_ROOT


@pytest.fixture(scope='session')
def h36m_skeleton() -> Path:
    """Facts of the Human3.6M format (no data ships with it)."""
    if not H36M_SKELETON.is_file():
        pytest.skip(f'Human3.6M skeleton not found at {H36M_SKELETON}')
    return H36M_SKELETON
