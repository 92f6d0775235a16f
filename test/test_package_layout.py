# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The package is installed as colcon installs it, so that ROS tools find its parts.

ros2 run and launch_ros look for executables in <prefix>/lib/symlabel_ros; colcon test
runs pytest only when the package's test extra names it (the ament_python template).
Both hold for the development venv (make venv) and a colcon workspace.
"""

from importlib import import_module
from importlib.metadata import distribution
import os
from pathlib import Path

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import pytest

ROS2_WHEELS = Path(__file__).resolve().parents[1].parent / 'shared' / 'ros2_wheels'
SCRIPTS = sorted(e.name for e in distribution('symlabel_ros').entry_points
                 if e.group == 'console_scripts')


def test_every_console_script_is_where_ros2_run_looks():
    libexec = Path(get_package_prefix('symlabel_ros'), 'lib', 'symlabel_ros')
    missing = [name for name in SCRIPTS if not os.access(libexec / name, os.X_OK)]
    assert not missing, f'not executable in {libexec}: {missing}'


def test_launch_and_config_files_are_installed():
    share = Path(get_package_share_directory('symlabel_ros'))
    assert (share / 'launch' / 'symlabel.launch.py').is_file()
    assert (share / 'config' / 'symlabel.yaml').is_file()


def test_launch_testing_is_there_where_the_wheels_are():
    # Else the launch test would skip unnoticed in make test and CI.
    if not ROS2_WHEELS.is_dir():
        pytest.skip(f'no {ROS2_WHEELS}: launch_testing comes with a ROS 2 install here')
    for module in ('launch', 'launch_ros', 'launch_testing', 'launch_testing_ros', 'ros2cli'):
        import_module(module)


def test_colcon_test_runs_pytest():
    requirements = distribution('symlabel_ros').requires or []
    assert any(r.startswith('pytest') and 'extra == "test"' in r for r in requirements), \
        requirements
