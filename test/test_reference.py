# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Every inference path computes the reference forecast (symlabel_ros/model/reference.py).

Both engines (numpy, the default on the CPU, with its GRU loops compiled or in numpy, and
torch) must compute what the eager reference path computes, to float32 rounding
(float32.py: a tolerance of the CPU's arithmetic, not of one machine's BLAS kernels),
well under a millimetre: for the bundled model and for random networks of other sizes,
on real motion. That is the CMU test files where the data set is, else the bundled demo
clip (real CMU walking) turned, moved and mirrored: the test never skips for want of data.
"""

from conftest import CMU_ROOT
import float32
import numpy as np
import pytest

from symlabel_ros import dataset
from symlabel_ros.augment import turn_about_z
from symlabel_ros.data import load_demo_clip
from symlabel_ros.model.reference import (numpy_loops_predictor, PAPER_SIZES,
                                          random_predictor, reference_predictor,
                                          SMALL_SIZES, torch_predictor)
from symlabel_ros.predictor import BUNDLED_MODEL, Predictor
from symlabel_ros.skeleton import mirror


def bundled_clip_windows() -> np.ndarray:
    """Observed 50-frame windows of the bundled clip, stride 5, turned 4 ways, mirrored."""
    joints = dataset.clip_to_50hz(load_demo_clip())
    base = [joints[start:start + 50] for start in range(0, len(joints) - 50, 5)]
    out = [turn_about_z(w, np.radians(degrees), [k, -k, 0.0])
           for k, degrees in enumerate((0, 90, 180, 270)) for w in base]
    return np.stack(out + [mirror(w) for w in out])


@pytest.fixture(scope='module')
def windows():
    """Observed windows of every CMU test file (stride 60) or, without them, of the clip."""
    if not (CMU_ROOT / 'test').is_dir():
        return bundled_clip_windows()
    out = [s.joints[start:start + 50] for s in dataset.load_cmu(CMU_ROOT, 'test')
           for start in range(0, len(s.joints) - 50, 60)]
    return np.stack(out)


@pytest.fixture(scope='module')
def predictors():
    out = {'paper_random': random_predictor(PAPER_SIZES),
           'small_no_labels': random_predictor({'tcn_channels': 32}, use_labels=False),
           'small_soft_labels': random_predictor({**SMALL_SIZES, 'soft_labels': True})}
    if BUNDLED_MODEL.is_file():
        out['bundled'] = Predictor.load()
    return out


def test_the_fallback_windows_fill_the_batches_and_give_the_same_function(predictors):
    # What the parity test runs on where the CMU data set is missing.
    chosen = bundled_clip_windows()
    assert len(chosen) >= 128
    predictor = predictors['bundled']
    after = predictor.forecast(chosen[:64], 50, 24)
    before = reference_predictor(predictor).forecast(chosen[:64], 50, 24)
    metres = max(1.0, float(np.abs(before.poses).max()))
    float32.assert_close(after.poses, before.poses,
                         float32.tolerance(metres, predictor.history_frames + 50), 'poses (m)')
    float32.assert_equal(after.labels, before.labels, 'future labels')


@pytest.mark.parametrize('engine', ['numpy', 'numpy_loops', 'torch'])
@pytest.mark.parametrize('name, horizon, warmup', [
    ('bundled', 50, 24), ('bundled', 200, 24), ('bundled', 25, 0), ('bundled', 10, 1),
    ('bundled', 1, 24), ('paper_random', 50, 24), ('small_no_labels', 50, 24),
    ('small_no_labels', 10, 1), ('small_no_labels', 1, 0), ('small_soft_labels', 50, 24),
    ('small_soft_labels', 10, 1)])
def test_optimised_forecast_is_the_reference_function(windows, predictors, name, horizon,
                                                      warmup, engine):
    if name not in predictors:
        pytest.fail(f'no bundled model at {BUNDLED_MODEL}: the package ships one')
    predictor = predictors[name]
    if engine == 'torch':
        predictor = torch_predictor(predictor)
    if engine == 'numpy_loops':
        predictor = numpy_loops_predictor(predictor)
    assert predictor.engine == engine.split('_')[0]
    # compiled loops up to hidden size 256 (gru_loops.MAX_HIDDEN): not the paper's sizes
    assert predictor.compiled_loops == (engine == 'numpy' and name != 'paper_random')
    reference = reference_predictor(predictor)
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
