# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""`make demo`: the real node on the bundled clip, summary and picture."""

import os
import re
import subprocess
import sys


def test_demo_runs_the_node_and_reports(tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID='23', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    result = subprocess.run([sys.executable, '-m', 'symlabel_ros.ros.demo', '--output',
                             str(tmp_path)], env=env, capture_output=True, text=True,
                            timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    out = result.stdout
    assert 'inputs published:     90 MarkerArray messages' in out
    forecasts = int(re.search(r'forecasts received:\s+(\d+) point clouds for persons '
                              r'\[1, 2\]', out).group(1))
    assert forecasts > 0
    assert 'labels seen:          ' in out and 'walking' in out
    error_1s = float(re.search(r'1000 ms:\s+([\d.]+) mm', out).group(1))
    assert error_1s < 400, 'a walker is forecast far better than standing still (1.3 m)'
    assert (tmp_path / 'demo.png').stat().st_size > 10_000
