# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Every console script answers --help with its usage and exits, starting nothing."""

from importlib.metadata import distribution
import subprocess
import sys

import pytest

SCRIPTS = sorted((e.name, e.value) for e in distribution('symlabel_ros').entry_points
                 if e.group == 'console_scripts')


def test_the_package_has_its_console_scripts():
    assert {'symlabel_node', 'symlabel_replay', 'symlabel_bag', 'symlabel_demo',
            'symlabel_bench'} <= {name for name, _ in SCRIPTS}


@pytest.mark.parametrize('name, target', SCRIPTS)
def test_help_prints_usage_and_exits(name, target):
    module, function = target.split(':')
    code = f'import sys; from {module} import {function} as main; sys.exit(main())'
    result = subprocess.run([sys.executable, '-c', code, '--help'], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'usage:' in result.stdout, result.stdout
    assert '[INFO]' not in result.stdout + result.stderr, 'it started a node'
