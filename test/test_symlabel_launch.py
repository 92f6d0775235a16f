# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Launch test of launch/symlabel.launch.py (launch_testing, as colcon test runs it).

The installed launch file starts the node on the bundled model and the guard on its
forecast; symlabel_replay plays the bundled clip as two persons on the same topic. The
test waits for every output topic, and after shutdown checks that every process exited
cleanly. Without launch_testing (no PyPI
wheel) the module is skipped; test_node.py covers the same behaviour there.
"""

import os
from pathlib import Path
import unittest

from ament_index_python.packages import get_package_share_directory
from diagnostic_msgs.msg import DiagnosticArray
import pytest
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Float64, String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

REASON = ('launch_testing is not installed (no PyPI wheel); runs under colcon test on a '
          'ROS 2 install')
for _module in ('launch_testing', 'launch_ros', 'launch_testing_ros'):
    pytest.importorskip(_module, reason=REASON)

# After the skip: these exist on a ROS 2 install only.
from launch import LaunchDescription  # noqa: E402, I100
from launch.actions import IncludeLaunchDescription  # noqa: E402
from launch.launch_description_sources import PythonLaunchDescriptionSource  # noqa: E402
from launch_ros.actions import Node  # noqa: E402
import launch_testing.actions  # noqa: E402
import launch_testing.asserts  # noqa: E402
from launch_testing_ros import WaitForTopics  # noqa: E402

OUTPUTS = [
    ('/symlabel/forecast/points', PointCloud2),
    ('/symlabel/forecast/trajectory', MultiDOFJointTrajectory),
    ('/symlabel/labels', String),
    ('/symlabel/markers', MarkerArray),
    ('/diagnostics', DiagnosticArray),
    ('/symlabel_guard/speed_scale', Float64),
    ('/symlabel_guard/state', String),
]


@pytest.mark.launch_test
def generate_test_description():
    # The launched processes and WaitForTopics below inherit this process's environment:
    # the caller's ROS_DOMAIN_ID (under pytest, the run's own: test/domains.py).
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    launch_file = Path(get_package_share_directory('symlabel_ros'), 'launch',
                       'symlabel.launch.py')
    return LaunchDescription([
        IncludeLaunchDescription(
            PythonLaunchDescriptionSource(str(launch_file)),
            launch_arguments={'skeletons': '/skeletons', 'horizon': '0.5',
                              'rviz': 'false', 'guard': 'true'}.items()),
        Node(package='symlabel_ros', executable='symlabel_replay', output='screen',
             arguments=['--persons', '2', '--loop', '--wait', '30'],
             remappings=[('skeletons', '/skeletons')]),
        launch_testing.actions.ReadyToTest(),
    ])


class TestOutputs(unittest.TestCase):

    def test_every_output_topic_publishes(self):
        # Start-up imports torch and the history needs a second of input: allow a minute.
        with WaitForTopics(OUTPUTS, timeout=60.0) as waiter:
            self.assertEqual(waiter.topics_not_received(), set())


@launch_testing.post_shutdown_test()
class TestShutdown(unittest.TestCase):

    def test_exit_codes(self, proc_info):
        launch_testing.asserts.assertExitCodes(proc_info)
