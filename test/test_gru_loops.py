# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The compiled GRU loops compute what the numpy engine's loops compute.

Each loop is run on random weights against inference.NumpyLoops, for 1 to 9
persons (the kernel works in groups of 4, 2 and 1 persons and blocks of 24, 32, 64 or 8
columns, so these sizes reach every remainder) and widths that are not multiples of the
blocks. The whole forecast of
both loop kinds is compared in test_reference. Tolerances follow from float32 arithmetic
(float32.py): a step's sums run over every input and hidden unit, so a chain of n steps
rounds n * (inputs + hidden) times; GRU states are at most 1 in magnitude.
"""

import float32
import numpy as np
import pytest
import torch

from symlabel_ros.engines import gru_loops
from symlabel_ros.engines.numpy_net import COMPILED_LOOPS, Gru, NumpyLoops, NumpyNet
from symlabel_ros.model.network import NetConfig, SymLabelNet

BATCHES = [1, 2, 3, 4, 5, 6, 7, 8, 9]


def test_setup_built_the_library():
    # Without it the node still runs, several times slower: CI must notice.
    assert gru_loops.library_path() is not None and COMPILED_LOOPS is not None


def _random(rng, *shape):
    return (rng.normal(size=shape) * 0.4).astype(np.float32)


def _gru(rng, inputs, h):
    return Gru(_random(rng, inputs, 3 * h), _random(rng, 3 * h), _random(rng, h, 3 * h),
               _random(rng, 3 * h))


@pytest.mark.parametrize('batch', BATCHES)
def test_run_is_the_numpy_loop(batch):
    rng = np.random.default_rng(batch)
    gru = _gru(rng, 7, 40)
    gates, state = _random(rng, batch, 11, 120), _random(rng, batch, 40)
    out = COMPILED_LOOPS.run(gates, gru.w_hidden, gru.b_hidden, state)
    float32.assert_close(out, NumpyLoops.run(gates, gru.w_hidden, gru.b_hidden, state),
                         float32.tolerance(1.0, 11 * 40), 'GRU states')
    assert np.abs(out - state).max() > 0.01  # it did step


@pytest.mark.parametrize('batch', BATCHES)
def test_decode_labels_feeds_back_the_argmax(batch):
    rng = np.random.default_rng(batch)
    h, labels, head_in, steps = 48, 13, 40, 9
    gru = _gru(rng, labels, h)
    table, head_w, head_b = _random(rng, labels, 3 * h), _random(rng, head_in, labels), \
        _random(rng, labels)
    state = _random(rng, batch, h)
    logits = np.zeros((batch, steps, labels), np.float32)
    logits[:, 0] = _random(rng, batch, labels)
    expected = logits.copy()
    reference = NumpyLoops.decode_labels(table, gru.w_hidden, gru.b_hidden, head_w, head_b,
                                         state, expected)
    out = COMPILED_LOOPS.decode_labels(table, gru.w_hidden, gru.b_hidden, head_w, head_b,
                                       state, logits)
    chain = steps * (labels + h + head_in)
    float32.assert_close(out, reference, float32.tolerance(1.0, chain), 'GRU states')
    float32.assert_close(logits, expected,
                         float32.tolerance(max(1.0, np.abs(expected).max()), chain), 'logits')
    assert len(np.unique(logits.argmax(-1))) > 1  # the feedback changed labels


@pytest.mark.parametrize('batch', BATCHES)
def test_generate_feeds_back_the_pose_and_its_displacement(batch):
    rng = np.random.default_rng(batch)
    h, dim, steps = 56, 51, 12
    gru = _gru(rng, 1, h)
    w_pose, w_move = _random(rng, dim, 3 * h), _random(rng, dim, 3 * h)
    head_w, head_b = _random(rng, h, dim) * 0.1, _random(rng, dim) * 0.1
    label_gates = _random(rng, batch, steps, 3 * h)
    prev, before, state = _random(rng, batch, dim), _random(rng, batch, dim), \
        _random(rng, batch, h)
    arguments = (gru.w_hidden, gru.b_hidden, w_pose, w_move, label_gates, head_w, head_b,
                 prev, before, state)
    out = COMPILED_LOOPS.generate(*arguments)
    expected = NumpyLoops.generate(*arguments)
    limit = float32.tolerance(max(1.0, np.abs(expected).max()), steps * (h + 2 * dim))
    float32.assert_close(out, expected, limit, 'poses')
    assert np.abs(np.diff(out, axis=1)).max() > 0.01  # the poses move


def test_gates_saturate_without_overflow():
    gru = Gru(None, None, np.zeros((8, 24), np.float32), np.zeros(24, np.float32))
    gates = np.full((1, 1, 24), 1e4, np.float32)
    gates[..., ::2] = -1e4
    state = np.ones((1, 8), np.float32)
    out = COMPILED_LOOPS.run(gates, gru.w_hidden, gru.b_hidden, state)
    assert np.isfinite(out).all()
    float32.assert_close(out, gru.run(gates, state), float32.tolerance(1.0, 8), 'GRU states')


def test_read_only_arrays_are_read_as_they_are():
    # Weights memory-mapped or shared read-only have no writable buffer to point at.
    rng = np.random.default_rng(0)
    gru = _gru(rng, 7, 40)
    gates, state = _random(rng, 2, 11, 120), _random(rng, 2, 40)
    locked = gru.w_hidden.copy()
    locked.setflags(write=False)
    np.testing.assert_array_equal(COMPILED_LOOPS.run(gates, locked, gru.b_hidden, state),
                                  COMPILED_LOOPS.run(gates, gru.w_hidden, gru.b_hidden, state))


def test_arrays_of_another_layout_are_refused():
    gru = Gru(None, None, np.zeros((8, 24), np.float32), np.zeros(24, np.float32))
    with pytest.raises(ValueError, match='C-contiguous float32'):
        COMPILED_LOOPS.run(np.zeros((1, 2, 24), np.float32), gru.w_hidden.T.copy().T,
                           gru.b_hidden, np.zeros((1, 8), np.float32))
    with pytest.raises(ValueError, match='C-contiguous float32'):
        COMPILED_LOOPS.run(np.zeros((1, 2, 24), np.float32), gru.w_hidden.astype(float),
                           gru.b_hidden, np.zeros((1, 8), np.float32))


def test_hidden_sizes_the_kernel_does_not_take_run_in_numpy():
    torch.manual_seed(0)
    net = SymLabelNet(NetConfig(num_labels=5, tcn_channels=8, forecaster_hidden=12,
                                label_encoder_hidden=8, pose_encoder_hidden=16)).eval()
    fallback = NumpyNet(net)  # f_F's 12 is not a multiple of 8
    assert not fallback.compiled
    poses = np.random.default_rng(0).normal(size=(2, 30, 51)).astype(np.float32) * 0.1
    with torch.no_grad():
        expected = net.forecast(torch.from_numpy(poses), 10, 4)[0].numpy()
    # the recurrences over 30 observed and 10 forecast frames, hidden sizes up to 16
    float32.assert_close(fallback.forecast(poses, 10, 4)[0], expected,
                         float32.tolerance(max(1.0, np.abs(expected).max()), 40 * (51 + 16)),
                         'poses')
