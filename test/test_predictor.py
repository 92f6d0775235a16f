# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The Predictor seam: bundled weights, frames, errors."""

import copy
import dataclasses

import numpy as np
import pytest
import torch

from symlabel_ros import augment, body, dataset, predictor as predictor_module
from symlabel_ros.augment import turn_about_z
from symlabel_ros.evaluation import robustness, scoring
from symlabel_ros.evaluation.methods import forecast_batched
from symlabel_ros.evaluation.protocols import PROTOCOLS
from symlabel_ros.predictor import BUNDLED_MODEL, ModelFileError, Predictor


@pytest.fixture(scope='module')
def predictor():
    return Predictor.load()


@pytest.fixture(scope='module')
def walking(cmu_root):
    (seq,) = [s for s in dataset.load_cmu(cmu_root, 'test') if s.name == 'walking_1']
    return seq.joints


def test_bundled_model_describes_itself(predictor):
    assert BUNDLED_MODEL.is_file()
    assert predictor.history_frames == 50 and 0 <= predictor.default_warmup < 50
    assert 'standing' in predictor.label_names
    assert any(name.startswith('walking') for name in predictor.label_names)


def test_forecast_shapes_and_times(predictor, walking):
    out = predictor.forecast(walking[None, :80], 50)
    assert out.poses.shape == (1, 50, 17, 3)
    assert out.labels.shape == (1, 50)
    assert out.label_probs.shape == (1, 50, len(predictor.label_names))
    assert out.observed_labels.shape == (1, 50)
    np.testing.assert_allclose(out.label_probs.sum(-1), 1.0, atol=1e-5)
    np.testing.assert_allclose(out.times[:3], [0.02, 0.04, 0.06])


@pytest.mark.parametrize('yaw, shift', [(2.5, (4.0, -2.0, 0.0)), (0.0, (0.0, 0.0, -0.9)),
                                        (-1.0, (1.0, 3.0, 1.5))])
def test_same_forecast_in_a_moved_turned_or_raised_frame(predictor, walking, yaw, shift):
    """A table-mounted arm's base_link (floor at -0.9 m) or a mocap room: same forecast."""
    history = walking[None, :50]
    a = predictor.forecast(history, 50)
    b = predictor.forecast(turn_about_z(history, yaw, shift), 50)
    np.testing.assert_allclose(turn_about_z(a.poses, yaw, shift), b.poses, atol=1e-4)
    assert np.array_equal(a.labels, b.labels)


@pytest.mark.parametrize('scale', [0.6, 1.2])
def test_a_child_or_a_tall_adult_gets_the_scaled_forecast(predictor, walking, scale):
    history = walking[None, :50]
    about = augment.anchor(history, 49)
    a = predictor.forecast(history, 50)
    b = predictor.forecast(augment.scale_body(history, scale, about), 50)
    np.testing.assert_allclose(augment.scale_body(a.poses, scale, about), b.poses, atol=1e-4)


def test_forecast_keeps_the_persons_bones_at_every_horizon(predictor, walking):
    factors = np.random.default_rng(0).uniform(0.85, 1.15, (1, 16))
    history = augment.scale_bones(walking[None, :50], factors)
    out = predictor.forecast(history, 200)
    assert np.isfinite(out.poses).all()
    error = np.abs(body.bone_vectors(out.poses)[1] / body.person_bones(history)[:, None] - 1)
    assert error.mean(-1).max() < 0.01, 'bone lengths within 1 % up to 4 s'
    assert (out.poses[..., body.ANKLES, 2].min() >= body.lowest_ankle(history).min() - 1e-9)


def test_a_person_standing_still_stays_put(predictor, walking):
    still = augment.hold_still(walking[None, :100], 60, 0.003, np.random.default_rng(0))
    out = predictor.forecast(still[:, :50], 50)
    moved = np.linalg.norm(out.poses - still[:, 49:50], axis=-1).mean(-1)[0]
    assert moved[3] < 0.005 and moved[-1] < 0.025, (
        f'a still person forecast to move {1000 * moved[3]:.1f} mm at 80 ms, '
        f'{1000 * moved[-1]:.1f} mm at 1 s')


def test_people_held_still_keep_their_label(predictor, cmu_root, monkeypatch):
    """Poses held by the stillness gate: the labels do not announce that the person sets off."""
    windows = scoring.TestSet.build(dataset.load_cmu(cmu_root, 'test'),
                                    PROTOCOLS['strided']).observed
    still = augment.hold_still(windows, 49, 0.005, np.random.default_rng(0))
    held = body.stillness_gate(still) == 0.0
    assert held.mean() > 0.9
    out = predictor.forecast(still, 50)
    np.testing.assert_array_equal(out.labels[held],
                                  np.repeat(out.observed_labels[held, -1:], 50, axis=1))
    np.testing.assert_array_equal(out.label_probs[held],
                                  np.repeat(out.observed_label_probs[held, -1:], 50, axis=1))
    # The network alone announces starts for some of them; the poses are the same.
    monkeypatch.setattr(predictor_module, 'HOLD_LABELS_AT_GATE', -1.0)
    free = predictor.forecast(still, 50)
    assert (free.labels[held] != free.observed_labels[held, -1:]).any()
    np.testing.assert_array_equal(free.poses, out.poses)


def test_tracker_jitter_costs_at_most_a_tenth_at_one_second(predictor, cmu_root):
    """Issue 12's limit on the robust protocol's jitter row (draw 0), world frame."""
    test_set = scoring.TestSet.build(dataset.load_cmu(cmu_root, 'test'), PROTOCOLS['strided'])
    (jitter,) = [c for c in robustness.transforms() if c.name == 'jitter 15 mm (history)']
    noisy, _ = robustness.changed_windows(jitter, test_set.observed, test_set.future)

    def world_1s(observed):
        poses = forecast_batched(predictor, observed, test_set.protocol.future_frames)['poses']
        return scoring.score(poses, test_set)[0]['world'][-1]
    clean, jittered = world_1s(test_set.observed), world_1s(noisy)
    assert jittered <= 1.10 * clean, f'1 s world {jittered:.2f} mm vs {clean:.2f}'


def test_longer_history_uses_latest_frames_and_batches_agree(predictor, walking):
    one = predictor.forecast(walking[None, 30:80], 25)
    longer = predictor.forecast(walking[None, :80], 25)
    np.testing.assert_allclose(one.poses, longer.poses, atol=1e-6)
    batch = predictor.forecast(np.stack([walking[30:80], walking[90:140]]), 25)
    np.testing.assert_allclose(batch.poses[0], one.poses[0], atol=1e-4)


def test_walker_forecast_moves_forward(predictor, walking):
    out = predictor.forecast(walking[None, :50], 50)
    direction = walking[49, 0, :2] - walking[39, 0, :2]
    direction /= np.linalg.norm(direction)
    travelled = (out.poses[0, -1, 0, :2] - walking[49, 0, :2]) @ direction
    assert 0.8 < travelled < 1.8, 'a walker covers about 1.3 m in 1 s'


def test_bad_histories_say_what_is_wrong(predictor, walking):
    with pytest.raises(ValueError, match='needs 50 frames'):
        predictor.forecast(walking[None, :20], 10)
    with pytest.raises(ValueError, match=r'\[persons, frames, 17, 3\]'):
        predictor.forecast(walking[:50], 10)
    nan = walking[None, :50].copy()
    nan[0, 10, 3] = np.nan
    with pytest.raises(ValueError, match='NaN'):
        predictor.forecast(nan, 10)
    with pytest.raises(ValueError, match='warmup'):
        predictor.forecast(walking[None, :50], 10, warmup=50)


def test_bad_model_files(tmp_path):
    with pytest.raises(ModelFileError, match='not found'):
        Predictor.load(tmp_path / 'missing.pt')
    junk = tmp_path / 'junk.pt'
    junk.write_bytes(b'not a model')
    with pytest.raises(ModelFileError, match='cannot read'):
        Predictor.load(junk)
    other = tmp_path / 'other.pt'
    torch.save({'format': 'something/else'}, other)
    with pytest.raises(ModelFileError, match='is not a'):
        Predictor.load(other)


def test_a_model_with_cluster_labels_loads_and_labels_as_it_was_saved(tmp_path, walking):
    """The k-means scheme's state (a scalar k, PCA, centres) survives the model file."""
    from symlabel_ros import labels
    from symlabel_ros.model import model_file, network
    scheme = labels.LabelScheme.create('clusters', [walking], k=3)
    net = network.SymLabelNet(network.NetConfig(
        num_labels=3, tcn_channels=8, forecaster_hidden=8, label_encoder_hidden=8,
        pose_encoder_hidden=8))
    path = tmp_path / 'clusters.pt'
    model_file.save_model(path, net, scheme, 50, 24, {})
    loaded = Predictor.load(path).label_scheme
    assert loaded.name == 'clusters' and loaded.label_names == scheme.label_names
    np.testing.assert_array_equal(loaded.label(walking), scheme.label(walking))


def _rewritten(tmp_path, name, change):
    """Write the bundled model file with one change to tmp_path / name."""
    data = torch.load(BUNDLED_MODEL, weights_only=True)
    change(data)
    path = tmp_path / name
    torch.save(data, path)
    return path


@pytest.mark.parametrize('name, change, reason', [
    ('old.pt', lambda d: d.update(format='symlabel_ros.model/1'), 'retrain it'),
    ('incomplete.pt', lambda d: [d.pop('joint_names'), d.pop('history_frames')],
     'incomplete: no history_frames, joint_names'),
    ('flipped.pt', lambda d: d['state_dict'][next(iter(d['state_dict']))].mul_(-1.5),
     'corrupted'),
    ('no_history.pt', lambda d: d.update(history_frames=0), 'history_frames must be'),
    ('warmup.pt', lambda d: d.update(default_warmup=50), r'default_warmup must be in 0\.\.49'),
    ('labels.pt', lambda d: d.update(label_names=['standing']), '1 label names'),
])
def test_damaged_or_foreign_model_files_are_refused_with_the_reason(tmp_path, name, change,
                                                                    reason):
    path = _rewritten(tmp_path, name, change)
    with pytest.raises(ModelFileError, match=reason) as error:
        Predictor.load(path)
    assert str(path) in str(error.value)


def test_a_truncated_model_file_is_refused(tmp_path):
    truncated = tmp_path / 'truncated.pt'
    truncated.write_bytes(BUNDLED_MODEL.read_bytes()[:-5000])
    with pytest.raises(ModelFileError, match='truncated'):
        Predictor.load(truncated)


def test_the_labels_oracle_feeds_f_g_the_labels_it_is_given(predictor, walking):
    # The evaluation's labels oracle (f_G fed the true future labels): fed f_F's own
    # labels one-hot (as a model without label distributions takes them), f_G forecasts
    # what the model forecasts; fed other labels, other poses.
    net = copy.deepcopy(predictor.net)
    net.cfg = dataclasses.replace(net.cfg, soft_labels=False)
    one_hot = Predictor(net, predictor.meta, engine='torch')
    history = np.stack([walking[:50], walking[40:90]])
    own = one_hot.forecast(history, 50)
    fed = one_hot.forecast(history, 50, future_labels=own.labels)
    np.testing.assert_allclose(fed.poses, own.poses, atol=1e-5)
    np.testing.assert_array_equal(fed.labels, own.labels)
    standing = np.full_like(own.labels, predictor.label_names.index('standing'))
    told_standing = one_hot.forecast(history, 50, future_labels=standing)
    np.testing.assert_array_equal(told_standing.labels, standing)
    assert np.abs(told_standing.poses - own.poses).max() > 0.05
    for bad in (standing[:, :10], standing + 99, standing.astype(float)):
        with pytest.raises(ValueError, match='future_labels'):
            one_hot.forecast(history, 50, future_labels=bad)


@pytest.mark.parametrize('engine', ['process', 'torch'])
def test_engines_forecast_the_same(predictor, walking, engine):
    other = Predictor(predictor.net, predictor.meta, engine=engine)
    assert predictor.engine == 'numpy' and other.engine == engine
    history = walking[None, :60]
    a, b = predictor.forecast(history, 50), other.forecast(history, 50)
    other.close()
    assert np.abs(a.poses - b.poses).max() < 1e-5
    np.testing.assert_array_equal(a.labels, b.labels)
    with pytest.raises(ValueError, match='engine'):
        Predictor(predictor.net, predictor.meta, engine='onnx')
