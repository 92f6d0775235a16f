# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The 'process' engine: the numpy forecast in a child process, failures survived."""

import os
import signal
import threading

import numpy as np
import pytest
import torch

from symlabel_ros.engines.numpy_net import NumpyNet
from symlabel_ros.engines.process import InferenceProcess, InferenceProcessError
from symlabel_ros.model.network import NetConfig, SymLabelNet


@pytest.fixture(scope='module')
def net():
    torch.manual_seed(0)
    model = SymLabelNet(NetConfig(num_labels=6, tcn_channels=16, forecaster_hidden=32,
                                  label_encoder_hidden=8, pose_encoder_hidden=32)).eval()
    torch.nn.init.normal_(model.generator.head.weight, std=0.01)
    return NumpyNet(model)


@pytest.fixture()
def process(net):
    child = InferenceProcess(net)
    yield child
    child.close()


def poses(persons=3, seed=0):
    return np.random.default_rng(seed).normal(0, 0.3, (persons, 50, 51)).astype(np.float32)


def test_the_child_forecasts_what_the_parent_would(net, process):
    for got, expected in zip(process.forecast(poses(), 30, 8), net.forecast(poses(), 30, 8)):
        np.testing.assert_array_equal(got, expected)


def test_a_failed_request_is_reported_and_the_child_keeps_serving(process):
    with pytest.raises(InferenceProcessError, match='failed'):
        process.forecast(poses()[:, :, :50], 30, 8)  # 50 values a frame instead of 51
    assert process.forecast(poses(1), 10, 8)[0].shape == (1, 10, 51)


def test_a_dead_child_is_an_error_once_then_replaced(process):
    process.forecast(poses(1), 5, 8)
    first = process._child
    first.kill()
    first.wait()
    with pytest.raises(InferenceProcessError, match='died'):
        process.forecast(poses(1), 5, 8)
    assert process.forecast(poses(1), 5, 8)[0].shape == (1, 5, 51)
    assert process._child.pid != first.pid


def test_a_hung_child_is_killed_from_another_thread_and_replaced(process):
    process.forecast(poses(1), 5, 8)
    hung = process._child
    os.kill(hung.pid, signal.SIGSTOP)  # a child that never answers
    outcome = []

    def forecast():
        try:
            outcome.append(process.forecast(poses(1), 5, 8))
        except InferenceProcessError as error:
            outcome.append(error)
    waiting = threading.Thread(target=forecast)
    waiting.start()
    waiting.join(0.5)
    assert waiting.is_alive()  # blocked on the hung child
    assert process.kill()
    waiting.join(10.0)
    assert not waiting.is_alive() and isinstance(outcome[0], InferenceProcessError)
    assert hung.wait(10.0) is not None
    assert process.forecast(poses(1), 5, 8)[0].shape == (1, 5, 51)
    assert process.restarts == 1


def test_close_stops_the_child(net):
    child = InferenceProcess(net)
    child.forecast(poses(1), 5, 8)
    running = child._child
    child.close()
    assert running.poll() == 0
