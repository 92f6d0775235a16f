# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Launch the symlabel node with its parameter file; the guard and RViz2 on request.

  ros2 launch symlabel_ros symlabel.launch.py skeletons:=/body_tracking_data rviz:=true
  ros2 launch symlabel_ros symlabel.launch.py guard:=true guard_config:=my_robot.yaml

An empty input_format, joint_layout, up_axis, horizon or warmup keeps the value of the
config file (warmup: else the model's own default). rviz:=true where RViz2 is not
installed is refused before anything starts, so no node is left running without it.
"""

import os

from ament_index_python.packages import (
    get_package_prefix, get_package_share_directory, PackageNotFoundError)
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'symlabel_ros'
# Launch arguments are strings; these become typed parameter overrides when not empty.
TYPED_OVERRIDES = (('input_format', str), ('joint_layout', str), ('horizon', float),
                   ('warmup', int), ('up_axis', str))


def _arguments(share: str):
    return [
        DeclareLaunchArgument('skeletons', default_value='skeletons',
                              description='skeleton input topic (remaps skeletons)'),
        DeclareLaunchArgument('input_format', default_value='',
                              description='k4a_markers or pose_array; empty: from config'),
        DeclareLaunchArgument('joint_layout', default_value='',
                              description="a tracker's joints (zed34, zed38, coco17, ...); "
                                          'empty: from config'),
        DeclareLaunchArgument('config',
                              default_value=os.path.join(share, 'config', 'symlabel.yaml'),
                              description='parameter file of the node'),
        DeclareLaunchArgument('up_axis', default_value='',
                              description="z or auto (a camera's own frame); empty: from "
                                          'config'),
        DeclareLaunchArgument('horizon', default_value='',
                              description='seconds forecast ahead; empty: from config'),
        DeclareLaunchArgument('warmup', default_value='',
                              description='warm-up frames; empty: from config or the model'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='use /clock time (rosbag play --clock)'),
        DeclareLaunchArgument('rviz', default_value='false',
                              description='start RViz2 with config/symlabel.rviz'),
        DeclareLaunchArgument('guard', default_value='false',
                              description='start symlabel_guard on the forecast'),
        DeclareLaunchArgument('guard_config',
                              default_value=os.path.join(share, 'config', 'guard.yaml'),
                              description='parameter file of the guard (robot geometry)'),
    ]


def _overrides(context) -> dict:
    """Typed parameters from the launch arguments that were given."""
    def value(name):
        return LaunchConfiguration(name).perform(context)
    overrides = {'use_sim_time': value('use_sim_time').lower() in ('true', '1')}
    for name, cast in TYPED_OVERRIDES:
        if value(name):
            overrides[name] = cast(value(name))
    return overrides


def _require_rviz2():
    try:
        get_package_prefix('rviz2')
    except PackageNotFoundError:
        raise RuntimeError('rviz:=true, but RViz2 is not installed (apt install '
                           'ros-<distro>-rviz2, or leave rviz:=false): nothing started') from None


def _nodes(context, share: str):
    overrides = _overrides(context)
    nodes = [
        Node(package=PACKAGE, executable='symlabel_node', name='symlabel', output='screen',
             parameters=[LaunchConfiguration('config'), overrides],
             remappings=[('skeletons', LaunchConfiguration('skeletons'))]),
    ]
    if LaunchConfiguration('guard').perform(context).lower() in ('true', '1'):
        nodes.append(Node(package=PACKAGE, executable='symlabel_guard',
                          name='symlabel_guard', output='screen',
                          parameters=[LaunchConfiguration('guard_config'),
                                      {'use_sim_time': overrides['use_sim_time']}],
                          remappings=[('forecast', 'symlabel/forecast/points')]))
    if LaunchConfiguration('rviz').perform(context).lower() in ('true', '1'):
        _require_rviz2()  # before any node starts: a failed RViz would orphan the node
        nodes.append(Node(package='rviz2', executable='rviz2', name='rviz2', output='screen',
                          arguments=['-d', os.path.join(share, 'config', 'symlabel.rviz')],
                          parameters=[{'use_sim_time': overrides['use_sim_time']}]))
    return nodes


def generate_launch_description():
    share = get_package_share_directory(PACKAGE)
    return LaunchDescription(_arguments(share) + [
        OpaqueFunction(function=_nodes, kwargs={'share': share})])
