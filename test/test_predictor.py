# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The Predictor seam: bundled weights, frames, errors."""

import numpy as np
import pytest
import torch

from symlabel_ros import dataset
from symlabel_ros.predictor import BUNDLED_MODEL, ModelFileError, Predictor


@pytest.fixture(scope='module')
def predictor():
    return Predictor.load()


@pytest.fixture(scope='module')
def walking(cmu_root):
    (seq,) = [s for s in dataset.load_cmu(cmu_root, 'test') if s.name == 'walking_1']
    return seq.joints


def _rotate_z(x, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return x @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T


def test_bundled_model_describes_itself(predictor):
    assert BUNDLED_MODEL.is_file()
    assert predictor.history_frames == 50 and 0 <= predictor.default_warmup < 50
    assert 'walking' in predictor.label_names and 'standing' in predictor.label_names


def test_forecast_shapes_and_times(predictor, walking):
    out = predictor.forecast(walking[None, :80], 50)
    assert out.poses.shape == (1, 50, 17, 3)
    assert out.labels.shape == (1, 50)
    assert out.label_probs.shape == (1, 50, len(predictor.label_names))
    assert out.observed_labels.shape == (1, 50)
    np.testing.assert_allclose(out.label_probs.sum(-1), 1.0, atol=1e-5)
    np.testing.assert_allclose(out.times[:3], [0.02, 0.04, 0.06])


def test_same_forecast_in_a_shifted_and_rotated_world(predictor, walking):
    history = walking[None, :50]
    moved = _rotate_z(history, 2.5) + np.array([4.0, -2.0, 0.0])
    a = predictor.forecast(history, 50)
    b = predictor.forecast(moved, 50)
    np.testing.assert_allclose(_rotate_z(a.poses, 2.5) + np.array([4.0, -2.0, 0.0]), b.poses,
                               atol=1e-4)
    assert np.array_equal(a.labels, b.labels)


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
