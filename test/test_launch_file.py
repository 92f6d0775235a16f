# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The launch file and parameter file as ROS users run them (``ros2 launch``).

The node itself under launch is test_symlabel_launch.py's (launch_testing).
"""

from pathlib import Path
import shutil
import subprocess
import sys

from ament_index_python.packages import get_package_prefix, PackageNotFoundError
import pytest
from rclpy.parameter import parameter_dict_from_yaml_file, parameter_value_to_python

CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'symlabel.yaml'


@pytest.mark.parametrize('node', ['/symlabel', '/robot1/symlabel', '/forecaster'])
def test_parameter_file_applies_to_renamed_and_namespaced_nodes(node):
    parameters = parameter_dict_from_yaml_file(str(CONFIG), use_wildcard=True,
                                               target_nodes=[node])
    assert {'horizon', 'engine', 'input_format'} <= set(parameters)


def _ros2() -> str:
    """Find the ros2 command beside this Python (the venv's), else on PATH."""
    beside = Path(sys.executable).with_name('ros2')
    return str(beside) if beside.is_file() else shutil.which('ros2')


def test_rviz_without_rviz2_is_refused_before_anything_starts():
    pytest.importorskip('launch_ros', reason='ros2 launch comes with a ROS 2 install')
    if not _ros2():
        pytest.skip('no ros2 command (ros2cli comes with a ROS 2 install)')
    try:
        get_package_prefix('rviz2')
        pytest.skip('RViz2 is installed here')
    except PackageNotFoundError:
        pass
    result = subprocess.run([_ros2(), 'launch', 'symlabel_ros', 'symlabel.launch.py',
                             'rviz:=true'], capture_output=True, text=True, timeout=120)
    output = result.stdout + result.stderr
    assert result.returncode != 0, output
    assert 'RViz2 is not installed' in output, output
    assert 'process started' not in output, output


def test_the_parameter_file_holds_every_node_parameter_at_its_default():
    from symlabel_ros.ros.node import RUN_TIME_PARAMETERS, START_UP_PARAMETERS
    parameters = parameter_dict_from_yaml_file(str(CONFIG), use_wildcard=True,
                                               target_nodes=['/symlabel'])
    for name, default, _, _ in START_UP_PARAMETERS + RUN_TIME_PARAMETERS:
        assert name in parameters, f'config/symlabel.yaml lacks {name}'
        value = parameter_value_to_python(parameters[name].value)
        assert (list(value) if isinstance(value, (list, tuple)) else value) == (
            list(default) if isinstance(default, tuple) else default), name
