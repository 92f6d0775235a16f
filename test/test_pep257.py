# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Check the docstrings with ament_pep257 (the ROS 2 PEP 257 configuration)."""

from pathlib import Path

from ament_pep257.main import main
import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257(monkeypatch):
    monkeypatch.chdir(PACKAGE_ROOT)
    rc = main(argv=['.', 'test'])
    assert rc == 0, 'Found code style errors / warnings'
