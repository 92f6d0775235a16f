# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``symlabel_bench`` runs its sections and the soak, and writes its reports.

Everything runs on tiny settings and no timing is asserted (the machine is shared): the
figures are the benchmark's to print. The node runs on this run's DDS domains
(domains.py), fed CMU walking where the data set is and the bundled clip elsewhere. The
engines' parity with the reference forward pass is test_reference.py's.
"""

import json

from conftest import CMU_ROOT
from domains import domain
import float32
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from visualization_msgs.msg import MarkerArray

from symlabel_ros.bench import cli, compare, motion, report
from symlabel_ros.ros import messages
from symlabel_ros.ros.node_bench import cloud_stamp_and_width, K4aBytes
from symlabel_ros.ros.node_process import NodeProcess

# Where the benchmark's walkers are, at most (m): the scale of its rounding.
BENCH_MAGNITUDE_M = 20.0


def test_benchmark_predictor_and_accuracy_write_json_and_markdown(cmu_root, tmp_path):
    out_json, out_md = tmp_path / 'bench.json', tmp_path / 'bench.md'
    rc = cli.main(['--sections', 'predictor,guard,accuracy', '--data', str(cmu_root),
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
    assert [r['persons'] for r in results['guard']['rows']] == [1, 2]
    accuracy = results['accuracy']['report']
    assert 'zero_velocity' in accuracy['methods']
    assert len(accuracy['methods']['zero_velocity']['world']) == len(accuracy['horizons_ms'])
    text = out_md.read_text()
    assert '## Predictor' in text and '## Accuracy' in text and 'speed-up' in text
    assert '## Guard' in text


def test_a_comparison_takes_each_case_s_median_over_rounds_and_its_ratio():
    def results(one_ms, eight_ms):
        return compare.case_medians({'rows': [
            {'persons': 1, 'horizon_s': 1.0, 'median_ms': one_ms},
            {'persons': 8, 'horizon_s': 4.0, 'median_ms': eight_ms}]})
    baseline = [results(10.0, 1.0), results(30.0, 1.2), results(11.0, 0.9)]
    current = [results(12.0, 0.5), results(11.0, 0.4), results(13.0, 0.6)]
    rows = {row['case']: row for row in compare.compare(baseline, current)}
    one = rows['forecast persons=1 horizon=1s']
    assert (one['baseline'], one['current']) == (11.0, 12.0), 'medians, not means'
    assert one['ratio'] == 12.0 / 11.0
    assert one['baseline_range'] == [10.0, 30.0] and one['current_range'] == [11.0, 13.0]
    assert rows['forecast persons=8 horizon=4s']['ratio'] == 0.5
    text = compare.markdown(list(rows.values()), 3, 'revision abc')
    assert 'Median ratio over 2 cases: 0.795' in text and '| 1.091 |' in text
    assert '| 11.000 (10.000-30.000) | 12.000 (11.000-13.000) |' in text


def test_a_comparison_times_both_checkouts_in_turn(data_or_none, tmp_path):
    out = tmp_path / 'compare.json'
    rc = compare.main(['--baseline', str(compare.HERE), '--rounds', '2', '--persons', '1,2',
                       '--horizons', '1', '--repeats', '3', '--json', str(out),
                       '--markdown', str(tmp_path / 'compare.md'),
                       '--data', data_or_none])
    assert rc == 0
    results = json.loads(out.read_text())
    assert [len(results['runs'][side]) for side in ('baseline', 'current')] == [2, 2]
    assert [row['case'] for row in results['rows']] == [
        'forecast persons=1 horizon=1s', 'forecast persons=2 horizon=1s']
    assert all(row['ratio'] > 0 for row in results['rows'])


def test_the_input_bytes_are_the_serialised_message():
    rng = np.random.default_rng(0)
    bodies = {5: rng.normal(size=(17, 3)), 9: rng.normal(size=(17, 3)),
              123: rng.normal(size=(17, 3))}
    stamp = 1_700_000_000_123_456_789
    header = messages.make_header('depth_camera_link', 0.0)
    header.stamp.sec, header.stamp.nanosec = divmod(stamp, 1_000_000_000)
    wanted = serialize_message(messages.k4a_markers(header, bodies))
    # Decoded, not byte for byte: rclpy leaves CDR's alignment padding uninitialised, so
    # two serialisations of one message may differ there.
    data = K4aBytes(3).message(stamp, bodies)
    assert deserialize_message(data, MarkerArray) == deserialize_message(wanted, MarkerArray)
    assert len(data) == len(wanted)


def test_the_cloud_stamp_and_width_are_read_from_its_bytes():
    poses = np.zeros((2, 3, 17, 3))
    header = messages.make_header('some_frame', 12.5)
    cloud = messages.forecast_cloud(header, [4, 7], poses, np.tile([0.0, 0.02, 0.04], (2, 1)),
                                    np.zeros((2, 3), dtype=int))
    assert cloud_stamp_and_width(serialize_message(cloud)) == (12_500_000_000, cloud.width)
    assert cloud.width == 2 * 3 * 17


def test_a_crowd_replaces_one_id_at_a_time_and_keeps_each_path_smooth():
    clips, _ = motion.cmu_clips(None)  # the bundled clip
    crowd = motion.Crowd(clips, 3, churn_every=2.0)
    assert crowd.ids(0.0) == [1, 2, 3]
    assert crowd.ids(2.0) == [4, 2, 3]
    assert crowd.ids(4.5) == [4, 5, 3]
    assert crowd.ids(8.0) == [7, 5, 6]
    assert crowd.person(0, 1) == (4, 2.0)
    times = np.arange(0.0, 20.0, 1 / 30)
    frames = [crowd.frame(t) for t in times]
    for person in range(1, 10):
        path = np.stack([f[person] for f in frames if person in f])
        steps = np.linalg.norm(np.diff(path[:, 0], axis=0), axis=-1)
        assert steps.max() < 0.2, f'person {person} jumps {steps.max():.2f} m'
        # Centred over its life: never far from its slot's place.
        assert np.abs(path[:, 0, :2]).max() < 10.0
    # Without churn: a slot per person, each on its clip or (one clip) at another phase.
    walk = motion.Crowd(clips, 2).motion(120)
    assert walk.shape == (2, 120, 17, 3)
    assert np.allclose(walk[0, 0, 0, :2], 0.0)
    assert abs(walk[1, 0, 0, 1] - walk[0, 0, 0, 1] - 1.5) < 0.5
    assert not np.allclose(walk[1, :, 1:] - walk[1, :, :1], walk[0, :, 1:] - walk[0, :, :1])


def test_the_soak_verdict_judges_growth_after_the_first_minute():
    samples = [{'t_s': t, 'rss_mb': rss, 'phantom_persons_max': 0, 'inference_restarts': 0}
               for t, rss in ((10, 290.0), (60, 300.0), (120, 303.0), (180, 302.0))]
    result = {'config': {'seconds': 180}, 'samples': samples, 'node_alive_at_end': True}
    verdict = report.soak_verdict(result)
    assert verdict['rss']['max_growth_mb'] == 3.0 and verdict['rss']['met']
    assert verdict['phantoms']['met'] and verdict['met']
    samples[2]['phantom_persons_max'] = 1
    assert not report.soak_verdict(result)['met']
    short = report.soak_verdict({'config': {'seconds': 15}, 'samples': samples[:1],
                                 'node_alive_at_end': True})
    assert not short['rss']['judged']


@pytest.fixture(scope='module')
def data_or_none():
    """Name the CMU data set where it is, else a folder without it (the bundled clip)."""
    return str(CMU_ROOT) if CMU_ROOT.is_dir() else 'no_data_here'


def test_benchmark_node_rows_with_every_output_subscribed(data_or_none, tmp_path):
    out_json, out_md = tmp_path / 'bench.json', tmp_path / 'bench.md'
    rc = cli.main(['--sections', 'node', '--data', data_or_none, '--persons', '2',
                   '--rates', '50', '--seconds', '3', '--domain-id', str(domain(0)),
                   '--node-threads', '1', '--json', str(out_json), '--markdown', str(out_md)])
    assert rc == 0
    (run,) = json.loads(out_json.read_text())['node']['runs']
    assert run['persons'] == 2 and run['rate_hz'] == 50 and run['inputs_published'] == 150
    assert run['forecast_messages'] > 0, run
    for key in ('forecasts_per_s', 'node_cpu_percent', 'node_rss_mb', 'latency_to_receipt',
                'latency_to_publication', 'skipped_forecasts', 'forecast_age_median_ms',
                'inference_restarts'):
        assert run.get(key) is not None, (key, run)  # None: the node did not report it
    # Every output subscribed: the node builds the ones it builds only for a subscriber.
    rates = run['output_messages_per_s']
    assert rates['trajectory'] > 0 and rates['markers'] > 0 and rates['labels'] > 0, rates
    assert '## Node end to end' in out_md.read_text()


def test_a_short_soak_samples_and_finds_no_phantom_person(data_or_none, tmp_path):
    out_json, out_md = tmp_path / 'soak.json', tmp_path / 'soak.md'
    rc = cli.main(['--soak', '15', '--persons', '2', '--churn-every', '3',
                   '--sample-every', '5', '--data', data_or_none,
                   '--domain-id', str(domain(1)),
                   '--json', str(out_json), '--markdown', str(out_md)])
    assert rc == 0
    result = json.loads(out_json.read_text())
    samples = result['samples']
    assert len(samples) >= 3, samples
    assert result['ids_published'] >= 2 + 15 // 3 - 1
    assert result['node_alive_at_end']
    assert all(s['rss_mb'] > 0 for s in samples), samples
    reported = [s for s in samples if s['tracked_persons_max'] is not None]
    assert reported, 'no /diagnostics in 15 s'
    for s in reported:
        assert s['tracked_persons_max'] <= s['present_persons_max'], s
        assert s['phantom_persons_max'] <= 0, s
    assert result['verdict']['phantoms']['met']
    assert not result['verdict']['rss']['judged']  # 15 s: no first minute to judge after
    assert '## Verdict' in out_md.read_text()


def test_node_figures_name_each_row_s_latency_and_cpu():
    rows = [{'persons': 1, 'rate_hz': 50.0, 'node_cpu_percent': 30.0,
             'latency_to_publication': {'median_ms': 7.5, 'p99_ms': 12.0}},
            {'persons': 4, 'rate_hz': 50.0, 'node_cpu_percent': None}]
    assert compare.node_figures(rows) == {
        'node persons=1 50Hz publication median ms': 7.5,
        'node persons=1 50Hz publication p99 ms': 12.0,
        'node persons=1 50Hz CPU %': 30.0}   # a row without figures adds none


def test_the_node_of_another_checkout_runs_from_that_checkout(tmp_path):
    # A stand-in checkout whose node only says where it runs from: the comparison must
    # start the baseline's code, not this checkout's (which -m or the editable install
    # would put first).
    node = tmp_path / 'symlabel_ros' / 'ros'
    node.mkdir(parents=True)
    (tmp_path / 'symlabel_ros' / '__init__.py').write_text('')
    (node / '__init__.py').write_text('')
    (node / 'node.py').write_text('import symlabel_ros\nprint("from", symlabel_ros.__file__)\n')
    process = NodeProcess(parameters={'horizon': 1.0}, checkout=tmp_path)
    assert process.process.wait(60) == 0
    process.stop()
    assert f'from {tmp_path}' in process.output(), process.output()


def test_a_node_comparison_runs_both_nodes_in_turn(data_or_none, tmp_path):
    out = tmp_path / 'compare.json'
    rc = compare.main(['--section', 'node', '--baseline', str(compare.HERE), '--rounds', '1',
                       '--persons', '1', '--seconds', '1', '--domain-id', str(domain(0)),
                       '--json', str(out), '--markdown', str(tmp_path / 'compare.md'),
                       '--data', data_or_none])
    assert rc == 0
    results = json.loads(out.read_text())
    cases = {row['case']: row for row in results['rows']}
    assert set(cases) == {'node persons=1 50Hz publication median ms',
                          'node persons=1 50Hz publication p99 ms', 'node persons=1 50Hz CPU %'}
    assert all(row['baseline'] > 0 and row['current'] > 0 for row in cases.values())
