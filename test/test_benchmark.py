# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The benchmark runs and writes its reports; the optimised forecast is the same function.

The benchmark runs on tiny settings (no timing is asserted: the machine is shared). Both
inference engines (numpy, the default on the CPU, with its GRU loops compiled or in numpy,
and torch) must compute what the eager reference path computes, on real CMU windows, to
float32 rounding (float32.py: a tolerance of the CPU's arithmetic, not of one machine's
BLAS kernels), well under a millimetre.
"""

import json

from domains import domain
import float32
import numpy as np
import pytest
import torch

from symlabel_ros import benchmark, dataset
from symlabel_ros.labels import LabelScheme
from symlabel_ros.network import NetConfig, SymLabelNet
from symlabel_ros.predictor import BUNDLED_MODEL, Predictor

# Where the benchmark's walkers are, at most (m): the scale of its rounding.
BENCH_MAGNITUDE_M = 10.0


@pytest.fixture(scope='module')
def windows(cmu_root):
    """Observed 50-frame windows of every CMU test file, stride 60 frames."""
    out = [s.joints[start:start + 50] for s in dataset.load_cmu(cmu_root, 'test')
           for start in range(0, len(s.joints) - 50, 60)]
    return np.stack(out)


def _random_predictor(sizes, use_labels=True, seed=0):
    scheme = LabelScheme.create('kinematic')
    torch.manual_seed(seed)
    net = SymLabelNet(NetConfig(num_labels=len(scheme.label_names), use_labels=use_labels,
                                **sizes))
    torch.nn.init.normal_(net.generator.head.weight, std=0.01)
    meta = {'history_frames': 50, 'default_warmup': 24, 'label_names': scheme.label_names,
            'label_scheme': scheme.state_dict()}
    return Predictor(net, meta)


@pytest.fixture(scope='module')
def predictors():
    out = {'paper_random': _random_predictor(benchmark.PAPER_SIZES),
           'small_no_labels': _random_predictor({'tcn_channels': 32}, use_labels=False)}
    if BUNDLED_MODEL.is_file():
        out['bundled'] = Predictor.load()
    return out


@pytest.mark.parametrize('engine', ['numpy', 'numpy_loops', 'torch'])
@pytest.mark.parametrize('name, horizon, warmup', [
    ('bundled', 50, 24), ('bundled', 200, 24), ('bundled', 25, 0), ('bundled', 10, 1),
    ('bundled', 1, 24), ('paper_random', 50, 24), ('small_no_labels', 50, 24),
    ('small_no_labels', 10, 1), ('small_no_labels', 1, 0)])
def test_optimised_forecast_is_the_reference_function(windows, predictors, name, horizon,
                                                      warmup, engine):
    if name not in predictors:
        pytest.skip(f'no bundled model at {BUNDLED_MODEL}')
    predictor = predictors[name]
    if engine == 'torch':
        predictor = benchmark.torch_predictor(predictor)
    if engine == 'numpy_loops':
        predictor = benchmark.numpy_loops_predictor(predictor)
    assert predictor.engine == engine.split('_')[0]
    # compiled loops up to hidden size 256 (gru_loops.MAX_HIDDEN): not the paper's sizes
    assert predictor.compiled_loops == (engine == 'numpy' and name != 'paper_random')
    reference = benchmark.reference_predictor(predictor)
    chosen = windows if horizon <= 50 else windows[::4]
    # Batches as the evaluation makes them, and single persons as the node often has.
    for batch in (chosen[:64], chosen[64:128], chosen[5:6]):
        if not len(batch):
            continue
        after = predictor.forecast(batch, horizon, warmup)
        before = reference.forecast(batch, horizon, warmup)
        # The recurrences run over the observed frames, then the forecast ones.
        steps = predictor.history_frames + horizon
        metres = max(1.0, float(np.abs(before.poses).max()))
        float32.assert_close(after.poses, before.poses, float32.tolerance(metres, steps),
                             f'poses (m) of {len(batch)} windows')
        float32.assert_equal(after.labels, before.labels, 'future labels')
        float32.assert_equal(after.observed_labels, before.observed_labels, 'observed labels')
        float32.assert_close(after.label_probs, before.label_probs,
                             float32.tolerance(1.0, steps), 'label probabilities')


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
