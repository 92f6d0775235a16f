# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The core is ROS-free: only ``symlabel_ros/ros/`` imports rclpy or ROS messages.

Training, evaluation, data loading and the benchmark's timings must run where ROS is not
installed. Two checks: no core file names rclpy, a message package or the ROS layer in
an import (the benchmark's command may import the ROS layer inside the functions that
run the node, nowhere else), and importing every core module leaves rclpy unloaded.
"""

import ast
from pathlib import Path
import subprocess
import sys

PACKAGE = Path(__file__).resolve().parents[1] / 'symlabel_ros'
ROS_LAYER = PACKAGE / 'ros'
# Core modules allowed to import the ROS layer inside a function (when they run the node).
LAZY_ROS_IMPORTS = {'bench/cli.py', 'bench/compare.py'}


def core_files():
    return sorted(p for p in PACKAGE.rglob('*.py') if ROS_LAYER not in p.parents)


def _imports(tree):
    """Yield (module name, at module level) of every import in a module."""
    top = set(map(id, tree.body))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, id(node) in top
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names = [node.module] + [f'{node.module}.{a.name}' for a in node.names]
            for name in names:
                yield name, id(node) in top


def _is_ros(name: str) -> bool:
    first = name.split('.')[0]
    return first in ('rclpy', 'rosidl_runtime_py', 'rosbag2_py', 'launch', 'launch_ros') \
        or first.endswith('_msgs')


def test_no_core_module_imports_ros():
    found = []
    for path in core_files():
        relative = path.relative_to(PACKAGE).as_posix()
        for name, top_level in _imports(ast.parse(path.read_text())):
            layer = name == 'symlabel_ros.ros' or name.startswith('symlabel_ros.ros.')
            if _is_ros(name) or (layer and (top_level or relative not in LAZY_ROS_IMPORTS)):
                found.append(f'{relative}: {name}')
    assert not found, 'ROS imported outside symlabel_ros/ros/: ' + ', '.join(found)


def test_importing_the_core_loads_no_rclpy():
    modules = ['symlabel_ros.' + p.relative_to(PACKAGE).with_suffix('').as_posix()
               .replace('/', '.').removesuffix('.__init__') for p in core_files()
               if p.name != '__main__.py']  # `python -m` entry points run when imported
    code = ('import importlib, sys\n'
            f'for name in {modules!r}:\n'
            '    importlib.import_module(name)\n'
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'rclpy'))\n")
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=240)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]', result.stdout
