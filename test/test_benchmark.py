# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The benchmark runs and writes its reports (the engines' parity: test_reference.py).

The benchmark runs on tiny settings (no timing is asserted: the machine is shared).
"""

import json

from domains import domain
import float32

from symlabel_ros import benchmark

# Where the benchmark's walkers are, at most (m): the scale of its rounding.
BENCH_MAGNITUDE_M = 10.0


def test_benchmark_predictor_and_accuracy_write_json_and_markdown(cmu_root, tmp_path):
    out_json, out_md = tmp_path / 'bench.json', tmp_path / 'bench.md'
    rc = benchmark.main(['--sections', 'predictor,accuracy', '--data', str(cmu_root),
                         '--models', 'default,paper', '--persons', '1,2', '--horizons', '1',
                         '--threads', '1', '--repeats', '3', '--reference-repeats', '2',
                         '--eval-stride', '200', '--json', str(out_json),
                         '--markdown', str(out_md)])
    assert rc == 0
    results = json.loads(out_json.read_text())
    rows = results['predictor']['rows']
    assert {(r['model'], r['path'], r['persons']) for r in rows} == {
        (m, p, n) for m in ('default', 'paper')
        for p in ('before', 'torch', 'numpy', 'after')
        for n in (1, 2)}
    assert all(r['n'] == (3 if r['path'] in ('after', 'numpy') else 2) for r in rows)
    limit = float32.tolerance(BENCH_MAGNITUDE_M, 50 + 50)  # history and 1 s of frames
    for model, entry in results['predictor']['same_function'].items():
        difference = entry['max_abs_pose_difference_m']
        assert difference <= limit, f'{model}: {difference:.4g} m > tolerance {limit:.4g} m'
        assert entry['labels_equal'], model
    accuracy = results['accuracy']['report']
    assert 'zero_velocity' in accuracy['methods']
    assert len(accuracy['methods']['zero_velocity']['world']) == len(accuracy['horizons_ms'])
    text = out_md.read_text()
    assert '## Predictor' in text and '## Accuracy' in text and 'speed-up' in text


def test_benchmark_node_run_writes_figures(cmu_root, tmp_path):
    out_json, out_md = tmp_path / 'bench.json', tmp_path / 'bench.md'
    rc = benchmark.main(['--sections', 'node', '--data', str(cmu_root), '--persons', '2',
                         '--seconds', '3', '--domain-id', str(domain()),
                         '--node-threads', '1',
                         '--json', str(out_json), '--markdown', str(out_md)])
    assert rc == 0
    (run,) = json.loads(out_json.read_text())['node']['runs']
    assert run['persons'] == 2 and run['inputs_published'] == 150
    assert run['forecast_messages'] > 0, run
    for key in ('forecasts_per_s', 'node_cpu_percent', 'node_rss_mb',
                'latency_to_publication'):
        assert key in run, run
    # From the node's 1 Hz diagnostics: a stalled machine may send none in 3 s.
    if 'diagnostics_last' in run:
        assert run['skipped_forecasts'] >= 0, run
    assert '## Node end to end' in out_md.read_text()
