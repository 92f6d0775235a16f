# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The package is installed as colcon installs it, so that ROS tools find its parts.

ros2 run and launch_ros look for executables in <prefix>/lib/symlabel_ros; colcon test
runs pytest only when the package's test extra names it (the ament_python template).
Both hold for the development venv (make venv) and a colcon workspace.
"""

from importlib.metadata import distribution
import os
from pathlib import Path

from ament_index_python.packages import get_package_prefix, get_package_share_directory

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


def test_colcon_test_runs_pytest():
    requirements = distribution('symlabel_ros').requires or []
    assert any(r.startswith('pytest') and 'extra == "test"' in r for r in requirements), \
        requirements
