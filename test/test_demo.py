# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""`make demo`: the real node on the bundled clip, summary and picture."""

import json
import subprocess
import sys


def test_demo_runs_the_node_and_reports(tmp_path):
    # On this run's DDS domain (conftest.py): the environment is inherited.
    result = subprocess.run([sys.executable, '-m', 'symlabel_ros.ros.demo', '--output',
                             str(tmp_path)], capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    measured = json.loads((tmp_path / 'summary.json').read_text())
    assert measured['inputs_published'] == 90
    assert measured['forecasts_received'] > 0
    assert measured['persons_forecast'] == [1, 2]
    assert any(name.startswith('walking') for name in measured['labels_seen'])
    assert measured['mpjpe_mm']['1000']['mean'] < 400, \
        'a walker is forecast far better than standing still (1.3 m)'
    assert 'forecasts received:' in result.stdout  # the printed summary
    assert (tmp_path / 'demo.png').stat().st_size > 10_000
