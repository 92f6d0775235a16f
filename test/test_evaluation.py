# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The baselines, the protocols and ``symlabel_eval`` on the real CMU test split."""

from dataclasses import dataclass
import json
from pathlib import Path

import numpy as np
import pytest

from symlabel_ros import dataset, evaluation
from symlabel_ros.evaluation import methods as methods_module

# The project's reference numbers (mm, mean over actions of the per-action means, 363
# windows of the default protocol): the evaluation must reproduce them to 0.1 mm. They
# moved by at most 0.8 mm (366 windows before) when the loader began to drop the rest
# pose that opens every CMU file (mocap.without_rest_pose).
TARGETS = {
    'zero_velocity': {
        'world': [77.5, 152.6, 288.0, 347.0, 463.5, 779.5],
        'local': [29.9, 56.3, 93.4, 104.9, 117.9, 116.8],
    },
    'constant_velocity': {
        'world': [34.1, 85.8, 209.0, 269.8, 380.6, 669.4],
        'local': [22.9, 56.7, 134.2, 174.2, 248.6, 403.5],
    },
}


def _linear_motion(persons=3, frames=50, seed=0):
    """Make skeletons move at a constant velocity (each its own); return the law too."""
    rng = np.random.default_rng(seed)
    pose = rng.normal(size=(persons, 1, 17, 3))
    velocity = rng.normal(scale=0.02, size=(persons, 1, 1, 3))

    def at(k):
        return pose + velocity * np.asarray(k)[None, :, None, None]
    return at(np.arange(frames)), at, velocity


def test_constant_velocity_is_exact_on_constant_velocity_motion():
    history, at, _ = _linear_motion()
    for n in (1, 5):
        f = evaluation.ConstantVelocity(n).forecast(history, 30)
        np.testing.assert_allclose(f.poses, at(np.arange(50, 80)), atol=1e-12)
        np.testing.assert_allclose(f.times, np.arange(1, 31) * 0.02)


def test_zero_velocity_lags_by_the_distance_travelled():
    history, at, velocity = _linear_motion()
    f = evaluation.ZeroVelocity().forecast(history, 20)
    np.testing.assert_allclose(f.poses, np.repeat(history[:, -1:], 20, axis=1))
    speed = np.linalg.norm(velocity[:, 0, 0], axis=-1)           # per person, m/frame
    err = np.linalg.norm(f.poses - at(np.arange(50, 70)), axis=-1).mean(-1)
    np.testing.assert_allclose(err, speed[:, None] * np.arange(1, 21)[None])


def test_constant_velocity_uses_the_mean_of_the_last_steps():
    history = np.zeros((1, 8, 17, 3))
    history[0, :, :, 0] = np.array([0, 0, 0, 0, 1, 2, 3, 10.0])[:, None]
    one = evaluation.ConstantVelocity(1).forecast(history, 2).poses[0, :, 0, 0]
    five = evaluation.ConstantVelocity(5).forecast(history, 2).poses[0, :, 0, 0]
    np.testing.assert_allclose(one, [17.0, 24.0])                # v = 10 - 3
    np.testing.assert_allclose(five, [12.0, 14.0])               # v = (10 - 0) / 5
    with pytest.raises(ValueError, match='6 are needed'):
        evaluation.ConstantVelocity(5).forecast(history[:, :5], 2)
    with pytest.raises(ValueError):
        evaluation.ConstantVelocity(0)


@pytest.fixture(scope='module')
def test_sequences(cmu_root):
    return dataset.load_cmu(cmu_root, 'test')


def test_protocol_window_counts(test_sequences):
    count = {name: len(evaluation.protocol_windows(test_sequences, p))
             for name, p in evaluation.PROTOCOLS.items()}
    assert count['strided'] == 363
    assert count['8'] == 8 * 5 and count['256'] == 256 * 5
    # 250-frame windows: only jumping (869 frames) and washwindow (1147) are that long.
    assert count['long'] == (869 - 250) // 10 + 1 + (1147 - 250) // 10 + 1


def test_symlabel_eval_reproduces_the_baseline_targets(cmu_root, tmp_path, capsys):
    out = tmp_path / 'eval.json'
    rc = evaluation.main(['--data', str(cmu_root), '--split', 'test', '--json', str(out),
                          '--methods', 'zero_velocity,constant_velocity',
                          '--markdown', str(tmp_path / 'eval.md'),
                          '--plot', str(tmp_path / 'errors.png'),
                          '--examples', str(tmp_path / 'examples.png')])
    assert rc == 0
    report = json.loads(out.read_text())
    assert report['horizons_ms'] == [80, 160, 320, 400, 560, 1000]
    assert report['protocol'] == 'strided' and report['windows'] == 363
    assert set(report['methods']) == set(TARGETS)
    for name, target in TARGETS.items():
        for frame, values in target.items():
            np.testing.assert_allclose(report['methods'][name][frame], values, atol=0.05,
                                       err_msg=f'{name} {frame}')
    per_action = report['methods']['zero_velocity']['per_action']
    assert set(per_action) == {'basketball', 'jumping', 'soccer', 'walking', 'washwindow'}
    mean = np.mean([v['world'] for v in per_action.values()], axis=0)
    np.testing.assert_allclose(report['methods']['zero_velocity']['world'], mean, atol=1e-3)
    assert 'labels' not in report
    text = (tmp_path / 'eval.md').read_text()
    assert '| zero_velocity | 77.5 | 152.6 |' in text
    assert '| constant_velocity | 22.9 | 56.7 |' in text
    for png in ('errors.png', 'examples.png'):
        assert (tmp_path / png).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_a_method_scored_again_keeps_the_others_of_an_earlier_report(cmu_root, tmp_path):
    earlier = tmp_path / 'earlier.json'
    common = ['--data', str(cmu_root), '--split', 'test', '--protocol', 'long']
    assert evaluation.main(common + ['--methods', 'zero_velocity,constant_velocity',
                                     '--json', str(earlier)]) == 0
    again = tmp_path / 'again.json'
    assert evaluation.main(common + ['--methods', 'zero_velocity', '--keep', str(earlier),
                                     '--json', str(again)]) == 0
    before, after = (json.loads(path.read_text()) for path in (earlier, again))
    assert after['methods'] == before['methods']
    # Another stride scores other windows: their errors cannot stand side by side.
    assert evaluation.main(common + ['--methods', 'zero_velocity', '--stride', '20',
                                     '--keep', str(earlier)]) == 2
    with pytest.raises(SystemExit):
        evaluation.main(['--data', str(cmu_root), '--protocol', 'robust',
                         '--keep', str(earlier)])


class _ScriptedScheme:
    """Labels walking files 0 everywhere and cannot label the other actions."""

    def label_sequence(self, seq):
        if seq.action != 'walking':
            raise ValueError('not in the vocabulary')
        return np.zeros(len(seq.joints), dtype=int)


@dataclass
class _LabelledForecast:
    poses: np.ndarray
    labels: np.ndarray
    observed_labels: np.ndarray


class _LabellingPredictor:
    """A Predictor stand-in: constant-velocity poses, every label ``label``."""

    history_frames = 25
    label_names = ('walking', 'other')
    label_scheme = _ScriptedScheme()

    def __init__(self, label):
        self.label = label
        self.calls = []

    def forecast(self, history, horizon_frames, warmup=None):
        self.calls.append(len(history))
        poses = evaluation.ConstantVelocity(5).forecast(history, horizon_frames).poses
        persons = len(history)
        return _LabelledForecast(poses, np.full((persons, horizon_frames), self.label),
                                 np.full((persons, self.history_frames), self.label))


def test_labels_are_scored_against_the_models_own_scheme(test_sequences):
    right, wrong = _LabellingPredictor(0), _LabellingPredictor(1)
    result = evaluation.evaluate(test_sequences, evaluation.PROTOCOLS['strided'],
                                 {'symlabel': right, 'symlabel_no_labels': wrong,
                                  'constant_velocity': evaluation.ConstantVelocity()})
    report = result.report
    assert right.calls == [64] * 5 + [363 - 5 * 64]                # batched by 64
    assert report['labels']['observed_accuracy'] == 1.0
    assert report['labels']['forecast_accuracy_1s'] == 1.0
    # Every label is walking's and stays so: no window changes.
    assert report['labels']['transitions_1s']['windows_changing'] == 0.0
    assert report['methods']['symlabel_no_labels']['labels']['observed_accuracy'] == 0.0
    assert report['methods']['symlabel']['world'] == \
        report['methods']['constant_velocity']['world']
    assert len(report['methods']['symlabel']['npss']['local']) == 1
    assert '## Labels' in evaluation.markdown(report)


def test_long_protocol_reports_npss_per_range(test_sequences):
    protocol = evaluation.PROTOCOLS['long']
    result = evaluation.evaluate(test_sequences, protocol,
                                 {'zero_velocity': evaluation.ZeroVelocity()})
    entry = result.report['methods']['zero_velocity']
    assert result.report['npss_ranges_s'] == [[0.0, 1.0], [1.0, 2.0], [2.0, 4.0]]
    assert len(entry['world']) == len(protocol.horizons_ms) == 9
    assert len(entry['npss']['world']) == len(entry['npss']['local']) == 3
    assert all(v > 0 for v in entry['npss']['local'])


def test_missing_models_are_skipped_unless_named(tmp_path, monkeypatch):
    monkeypatch.setattr(methods_module, 'ABLATION_FILE', tmp_path / 'no_labels.pt')
    methods, skipped = evaluation.build_methods(['symlabel_no_labels', 'zero_velocity'])
    assert list(methods) == ['zero_velocity']
    assert 'no_labels.pt not bundled' in skipped['symlabel_no_labels']
    with pytest.raises(evaluation.MethodUnavailable, match='missing.pt'):
        evaluation.build_methods(['symlabel'], model=tmp_path / 'missing.pt')


def test_bad_arguments_exit_with_usage(tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        evaluation.main(['--data', str(tmp_path), '--json', str(tmp_path / 'x.json')])
    assert exit_info.value.code == 2
    with pytest.raises(SystemExit):
        evaluation.main(['--data', str(tmp_path), '--methods', 'oracle'])


def test_a_model_file_through_the_predictor(cmu_root, tmp_path):
    """An untrained tiny model file: the whole path through Predictor.load, with labels."""
    torch = pytest.importorskip('torch')
    from symlabel_ros import labels
    from symlabel_ros.model import model_file, network
    torch.manual_seed(0)
    scheme = labels.LabelScheme.create('kinematic')
    net = network.SymLabelNet(network.NetConfig(
        num_labels=scheme.num_labels, tcn_channels=8, forecaster_hidden=8,
        label_encoder_hidden=8, pose_encoder_hidden=8))
    model = tmp_path / 'tiny.pt'
    model_file.save_model(model, net, scheme, 50, 24, {})
    out = tmp_path / 'eval.json'
    rc = evaluation.main(['--data', str(cmu_root), '--protocol', '8', '--json', str(out),
                          '--model', str(model), '--ablation', str(model), '--batch', '16'])
    assert rc == 0
    report = json.loads(out.read_text())
    assert report['windows'] == 40
    assert list(report['methods']) == list(evaluation.ALL_METHODS)
    world = report['methods']['symlabel']['world']
    assert len(world) == 6 and np.isfinite(world).all()
    assert set(report['labels']) == {'observed_accuracy', 'forecast_accuracy_1s',
                                     'repeat_last_accuracy_1s', 'transitions_1s', 'per_action'}
    assert all(0.0 <= report['labels'][k] <= 1.0 for k in
               ('observed_accuracy', 'forecast_accuracy_1s', 'repeat_last_accuracy_1s'))
    # Each action's scores are those of its windows: weighted by windows, the whole.
    per_action = report['labels']['per_action']
    assert set(per_action) == set(report['windows_per_action'])
    for key in ('observed_accuracy', 'forecast_accuracy_1s', 'repeat_last_accuracy_1s'):
        whole = sum(per_action[a][key] * n for a, n in report['windows_per_action'].items())
        assert abs(whole / report['windows'] - report['labels'][key]) < 1e-3, key
    assert '## Labels per action' in evaluation.markdown(report)
    # The labels oracle: named only, the model's f_G fed the true future labels (none
    # of its own to score); not for the protocols that change the windows.
    rc = evaluation.main(['--data', str(cmu_root), '--protocol', '8', '--json', str(out),
                          '--model', str(model), '--methods', 'symlabel,symlabel_true_labels'])
    oracle = json.loads(out.read_text())['methods']
    assert rc == 0 and list(oracle) == ['symlabel', 'symlabel_true_labels']
    assert 'labels' in oracle['symlabel'] and 'labels' not in oracle['symlabel_true_labels']
    assert np.isfinite(oracle['symlabel_true_labels']['world']).all()
    with pytest.raises(SystemExit):
        evaluation.main(['--data', str(cmu_root), '--protocol', 'robust', '--model',
                         str(model), '--methods', 'symlabel_true_labels'])


def test_bundled_model_through_the_predictor(cmu_root, tmp_path):
    if not (evaluation.MODELS_DIR / 'default.pt').is_file():
        pytest.skip('bundled weights models/default.pt not there yet')
    out = tmp_path / 'eval.json'
    rc = evaluation.main(['--data', str(cmu_root), '--protocol', '8', '--json', str(out),
                          '--methods', 'symlabel,zero_velocity'])
    assert rc == 0
    report = json.loads(out.read_text())
    assert report['windows'] == 40
    world = report['methods']['symlabel']['world']
    assert len(world) == 6 and np.isfinite(world).all()
    if 'labels' in report:
        assert 0.0 <= report['labels']['observed_accuracy'] <= 1.0


def test_robust_protocol_changes_one_thing_at_a_time(cmu_root, tmp_path, h36m_skeleton):
    out = tmp_path / 'robust.json'
    rc = evaluation.main(['--data', str(cmu_root), '--protocol', 'robust', '--json', str(out),
                          '--methods', 'zero_velocity,constant_velocity',
                          '--h36m-skeleton', str(h36m_skeleton),
                          '--markdown', str(tmp_path / 'robust.md')])
    assert rc == 0
    report = json.loads(out.read_text())
    rows = report['changes']
    assert list(rows)[0] == 'none' and len(rows) == 21
    assert {row['kind'] for row in rows.values()} == {'none', 'frame', 'body', 'noise', 'idle',
                                                      'onset', 'rig'}
    plain = rows['none']['methods']['zero_velocity']
    np.testing.assert_allclose(plain['world'], TARGETS['zero_velocity']['world'], atol=0.05)
    ratios = report['ratios_1s']['zero_velocity']
    # Zero velocity does not care where the frame is, and scaled errors are scaled back.
    # Nor, forecast upright from the torsos (up_axis auto), whether a camera looks on.
    for change in ('floor +1.0 m', 'floor -1.0 m', 'moved 5 m, turned 90 deg',
                   'body scale 0.7', 'body scale 1.15',
                   "a camera's optical frame, 6 deg down (up_axis auto)"):
        assert abs(ratios['world'][change] - 1.0) < 1e-6, change
        assert abs(ratios['local'][change] - 1.0) < 1e-6, change
    # Jitter on the history hurts extrapolation far more than holding the last pose.
    jitter = 'jitter 15 mm (history)'
    assert report['ratios_1s']['constant_velocity']['world'][jitter] > ratios['world'][jitter]
    idle = rows['idle (held pose, 5 mm sway)']['methods']['zero_velocity']
    assert idle['world'][0] < 2.0 and idle['local'][-1] < 1e-6
    # A markerless tracker's slow error: smooth over 80 ms, centimetres over a second.
    drift = rows['idle (held pose, 2 cm sway, 10 mm slow tracker drift)']['methods']
    still = drift['zero_velocity']
    assert still['local'][-1] > 15.0 and still['world'][0] < 0.3 * still['local'][-1]
    assert '| floor -1.0 m | frame |' in (tmp_path / 'robust.md').read_text()


def test_robust_protocol_scores_the_labels_against_what_the_person_did(test_sequences):
    """Under each change f_F is scored against the motion's labels, not the tracker's view."""
    if not (evaluation.MODELS_DIR / 'default.pt').is_file():
        pytest.skip('bundled weights models/default.pt not there yet')
    methods, _ = evaluation.build_methods(['symlabel', 'zero_velocity'])
    sequences = test_sequences[:3]
    report = evaluation.evaluate_robust(sequences, methods)
    rows = report['changes']
    strided = evaluation.evaluate(sequences, evaluation.PROTOCOLS['strided'],
                                  {'symlabel': methods['symlabel']}).report
    labels = {change: row['methods']['symlabel']['labels'] for change, row in rows.items()}
    whole = {key: value for key, value in strided['labels'].items() if key != 'per_action'}
    assert labels['none'] == whole
    assert 'labels' not in rows['none']['methods']['zero_velocity']
    # Tracker noise changes what f_L sees, not what the person did: the same true changes.
    truth = labels['none']['transitions_1s']['windows_changing']
    assert truth > 0.0
    for change in ('jitter 15 mm (history)', 'each bone +-15 %', 'floor +1.0 m'):
        assert labels[change]['transitions_1s']['windows_changing'] == truth, change
    # Where the change is the motion, the truth is the changed motion's: one held pose.
    assert labels['idle (held pose, 5 mm sway)']['transitions_1s']['windows_changing'] == 0.0
    text = evaluation.robust_markdown(report)
    assert '## The labels under each change' in text
    idle = next(line for line in text.split('## The labels under each change')[1].splitlines()
                if line.startswith('| idle (held pose, 5 mm sway) | symlabel |'))
    assert '| - |' in idle and 'nan' not in text    # no change to recall: nothing to score


def test_another_draw_changes_the_random_changes_only(cmu_root):
    from symlabel_ros.evaluation import robustness
    long_enough = [s.joints[:100] for s in dataset.load_cmu(cmu_root, 'test')
                   if len(s.joints) >= 100]
    windows = np.stack(long_enough[:3])
    rows = {c.name: c for c in robustness.transforms()}
    observed, future = windows[:, :50], windows[:, 50:]
    for name, same in (('floor +1.0 m', True), ('jitter 15 mm (history)', False)):
        a, _ = robustness.changed_windows(rows[name], observed, future, seed=0)
        b, _ = robustness.changed_windows(rows[name], observed, future, seed=1)
        assert np.array_equal(a, b) == same, name


def test_a_whole_rig_changes_the_person_and_what_the_tracker_sees(cmu_root, h36m_skeleton):
    from symlabel_ros.evaluation import robustness
    windows = np.stack([s.joints[:100] for s in dataset.load_cmu(cmu_root, 'test')
                        if len(s.joints) >= 100][:4])
    observed, future = windows[:, :50], windows[:, 50:]
    (rig,) = [c for c in robustness.transforms(str(h36m_skeleton)) if c.kind == 'rig']
    assert 'H3.6M S1 body' in rig.name
    seen, truth = robustness.changed_windows(rig, observed, future)
    # The body, the tilt and the floor are the person's: the truth has them too ...
    assert truth[..., 2].min() > future[..., 2].min() + 0.7
    assert np.abs(seen[..., 2].mean() - observed[..., 2].mean()) > 0.7

    def bend(x):
        return np.linalg.norm(np.diff(x, 2, axis=1), axis=-1).mean()
    # ... the tracker's jitter is only on what the method sees.
    assert bend(seen) > 5.0 * bend(observed) and bend(truth) < 2.0 * bend(future)
    assert robustness.transforms()[-1].steps[0].name == 'each bone +-15 %'  # no H3.6M


def test_labels_against_ablation_over_seeds(tmp_path, capsys):
    """A gain counts only where every seed agrees on its sign (issue 13's seed verdict)."""
    from symlabel_ros.evaluation import seeds
    base = json.loads((Path(__file__).resolve().parents[1] / 'results' / 'eval.json')
                      .read_text())
    paths = []
    for seed, factor in enumerate((0.9, 0.95, 1.04)):   # labels 10 %, 5 % ahead, 4 % behind
        run = dict(base, methods={
            'symlabel': dict(base['methods']['symlabel'],
                             world=[100.0 * factor] * 6, local=[50.0 * 0.98] * 6),
            'symlabel_no_labels': dict(base['methods']['symlabel_no_labels'],
                                       world=[100.0] * 6, local=[50.0] * 6)})
        paths.append(tmp_path / f'seed{seed}.json')
        paths[-1].write_text(json.dumps(run))
    assert seeds.main([str(p) for p in paths] + ['--markdown', str(tmp_path / 's.md')]) == 0
    out = capsys.readouterr().out
    assert out == (tmp_path / 's.md').read_text()
    world = out.split('### World frame')[1].split('###')[0]
    local = out.split('### Pelvis-relative')[1].split('###')[0]
    row = next(line for line in world.splitlines() if line.startswith('| 1000 |'))
    assert '96.3 (90.0-104.0)' in row and '+10.0 / +5.0 / -4.0' in row
    assert 'within the seed spread' in row and '+3.7' in row
    assert 'labels ahead on every seed' in next(
        line for line in local.splitlines() if line.startswith('| 1000 |'))
    with pytest.raises(SystemExit):   # one model alone cannot be compared
        only = dict(base, methods={'symlabel': base['methods']['symlabel']})
        (tmp_path / 'only.json').write_text(json.dumps(only))
        seeds.main([str(tmp_path / 'only.json')])
    assert 'symlabel_no_labels' in capsys.readouterr().err


def test_labels_against_ablation_under_each_robust_change(tmp_path, capsys):
    """Held-out rigs and people: the labels' lead under each change, over draws."""
    from symlabel_ros.evaluation import seeds
    base = json.loads((Path(__file__).resolve().parents[1] / 'results' / 'eval_robust.json')
                      .read_text())
    paths = []
    for draw, jittered in enumerate((95.0, 101.0)):   # under jitter: 5 % ahead, 1 % behind
        report = json.loads(json.dumps(base))
        for change, row in report['changes'].items():
            methods = row['methods']
            methods['symlabel']['world'][-1] = jittered if change.startswith('jitter') else 90.0
            methods['symlabel_no_labels']['world'][-1] = 100.0
        paths.append(tmp_path / f'd{draw}.json')
        paths[-1].write_text(json.dumps(report))
    assert seeds.main(['--robust', *map(str, paths)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == ('| change | frame | labels mm | no labels mm | gain % over 2 runs '
                        '| verdict |')
    none = next(line for line in lines if line.startswith('| none | World frame |'))
    assert '+10.0 (+10.0 to +10.0) | labels ahead on every run' in none
    jitter = next(line for line in lines if line.startswith('| jitter 15 mm (history) | World'))
    assert '| 98.0 | 100.0 | +2.0 (-1.0 to +5.0) | within the run spread |' in jitter
    # One method over the runs (--method): its mean (range) under each change.
    assert seeds.main(['--robust', '--method', 'symlabel', *map(str, paths)]) == 0
    jitter = next(line for line in capsys.readouterr().out.splitlines()
                  if line.startswith('| jitter 15 mm (history) |'))
    assert jitter.startswith('| jitter 15 mm (history) | 98.0 (95.0-101.0) |')
    with pytest.raises(SystemExit):
        seeds.main(['--robust', '--method', 'symlabel_true_labels', *map(str, paths)])
    assert 'a report has no symlabel_true_labels' in capsys.readouterr().err
    with pytest.raises(SystemExit):   # a strided report is not a robust one
        seeds.main(['--robust', str(Path(__file__).resolve().parents[1] / 'results'
                                    / 'eval.json')])
    assert 'robust' in capsys.readouterr().err
    with pytest.raises(SystemExit):   # nor a robust report a strided one
        seeds.main([str(paths[0])])
    assert 'is no strided or long report' in capsys.readouterr().err


def test_a_verdict_weighted_by_windows_is_not_one_weighted_by_actions(tmp_path, capsys):
    """--by-window: an action of one window no longer weighs as much as one of three."""
    from symlabel_ros.evaluation import seeds
    base = json.loads((Path(__file__).resolve().parents[1] / 'results' / 'eval.json')
                      .read_text())

    def scores(few, many):
        per_action = {'few': {'world': [few] * 6, 'local': [few] * 6},
                      'many': {'world': [many] * 6, 'local': [many] * 6}}
        return {'world': [(few + many) / 2] * 6, 'local': [(few + many) / 2] * 6,
                'per_action': per_action, 'labels': base['methods']['symlabel']['labels']}
    run = dict(base, windows_per_action={'few': 1, 'many': 3},
               methods={'symlabel': scores(100.0, 200.0),
                        'symlabel_no_labels': scores(300.0, 100.0)})
    path = tmp_path / 'seed0.json'
    path.write_text(json.dumps(run))

    def world_1s(*flags):
        assert seeds.main([str(path), *flags]) == 0
        return next(line for line in capsys.readouterr().out.splitlines()
                    if line.startswith('| 1000 ms (strided, 1 seeds) | World frame |'))
    assert '| 150.0 | 200.0 | +25.0 | labels ahead' in world_1s()   # over actions
    assert '| 175.0 | 150.0 | -16.7 | ablation ahead' in world_1s('--by-window')
    with pytest.raises(SystemExit):
        seeds.main(['--robust', '--by-window', str(path)])
    del run['methods']['symlabel']['per_action']   # a report without per-action errors
    path.write_text(json.dumps(run))
    with pytest.raises(SystemExit):
        seeds.main([str(path), '--by-window'])
    assert 'needs the per-action errors' in capsys.readouterr().err


def test_one_method_over_seeds(tmp_path, capsys):
    """The warm-up sweep's seeds: one model per run, its mean and range over them."""
    from symlabel_ros.evaluation import seeds
    base = json.loads((Path(__file__).resolve().parents[1] / 'results' / 'eval.json')
                      .read_text())
    paths = []
    for seed, world in enumerate((230.0, 240.0, 256.0)):
        run = dict(base, methods={'symlabel': dict(base['methods']['symlabel'],
                                                   world=[world] * 6, local=[99.0] * 6)})
        paths.append(tmp_path / f'w0_seed{seed}.json')
        paths[-1].write_text(json.dumps(run))
    assert seeds.main([str(p) for p in paths] + ['--method', 'symlabel']) == 0
    row = next(line for line in capsys.readouterr().out.splitlines()
               if line.startswith('| 1000 |'))
    assert '242.0 (230.0-256.0)' in row and '230.0 / 240.0 / 256.0' in row
    assert '99.0 (99.0-99.0)' in row
    with pytest.raises(SystemExit):
        seeds.main([str(paths[0]), '--method', 'symlabel_no_labels'])
    assert 'has no symlabel_no_labels' in capsys.readouterr().err


def test_a_sweep_is_one_row_per_setting_over_its_runs(tmp_path, capsys):
    """The clusters k or warm-up w: each setting's mean and range over seeds, per split."""
    from symlabel_ros.evaluation import seeds
    base = json.loads((Path(__file__).resolve().parents[1] / 'results' / 'eval.json')
                      .read_text())

    def run(name, split, world):
        report = dict(base, split=split, methods={'symlabel': dict(
            base['methods']['symlabel'], world=[world] * 6, local=[world / 2] * 6)})
        (tmp_path / name).write_text(json.dumps(report))
        return str(tmp_path / name)
    paths = [run('k16_seed0_test.json', 'test', 300.0),
             run('k4_seed0_test.json', 'test', 200.0), run('k4_seed1_test.json', 'test', 220.0),
             run('k4_seed0_validation.json', 'validation', 100.0)]
    bundled = run('eval.json', 'test', 260.0)
    assert seeds.main(['--sweep', *paths, '--named', 'k8', bundled]) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].startswith('| setting | runs | validation 560 ms world (strided) |')
    rows = [[cell.strip() for cell in line.strip('|').split('|')]
            for line in table if line.startswith('| k = ')]
    assert [row[0] for row in rows] == ['k = 4', 'k = 8', 'k = 16']
    # k = 4: one validation run, then the two test runs' mean (range), world and local.
    assert rows[0][1:4] == ['1/2', '100.0 (100.0-100.0)', '50.0 (50.0-50.0)']
    assert rows[0][-2:] == ['210.0 (200.0-220.0)', '105.0 (100.0-110.0)']
    assert rows[1][2] == '' and rows[1][-2] == '260.0 (260.0-260.0)'
    assert rows[2][-2:] == ['300.0 (300.0-300.0)', '150.0 (150.0-150.0)']
    verdict = next(line for line in table if line.startswith('World frame at 1000 ms (test)'))
    assert 'best k = 4, 210.0 (200.0-220.0) mm' in verdict
    assert verdict.endswith('behind on every run: k = 8, k = 16.')
    # Then the verdicts on validation, where a sweep is chosen: one run of k = 4 there.
    assert next(line for line in table if line.startswith(
        'World frame at 1000 ms (validation)')).startswith(
        'World frame at 1000 ms (validation): best k = 4, 100.0 (100.0-100.0) mm')
    with pytest.raises(SystemExit):       # a run whose name does not say its setting
        seeds.main(['--sweep', bundled])


def test_a_sweep_compares_label_schemes_by_name(tmp_path, capsys):
    """gait_seedS_... beside kK_seedS_...: the schemes of issue 13 over their seeds."""
    from symlabel_ros.evaluation import seeds
    base = json.loads((Path(__file__).resolve().parents[1] / 'results' / 'eval.json')
                      .read_text())
    paths = []
    for name, world in (('gait_seed0_validation.json', 200.0),
                        ('gait_seed1_validation.json', 210.0),
                        ('k4_seed0_validation.json', 230.0)):
        report = dict(base, split='validation', methods={'symlabel': dict(
            base['methods']['symlabel'], world=[world] * 6, local=[90.0] * 6)})
        paths.append(tmp_path / name)
        paths[-1].write_text(json.dumps(report))
    assert seeds.main(['--sweep', *map(str, paths)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split('|')[1].strip() for line in out if line.startswith('| k = ')
            or line.startswith('| gait')] == ['k = 4', 'gait']
    assert next(line for line in out if line.startswith(
        'World frame at 1000 ms (validation)')).startswith(
        'World frame at 1000 ms (validation): best gait, 205.0 (200.0-210.0) mm')
