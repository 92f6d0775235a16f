# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The model's reference forward pass, and the same model on each of its paths.

``reference_forecast`` is the forecast as the network computed it before any speed-up:
eager torch, one ``nn.GRU`` call per step. Every faster path must compute the same
function: the torch engine (``SymLabelNet.forecast``), the numpy engine (``NumpyNet``)
with its GRU loops in numpy or compiled. The parity test (test_reference.py) checks them
against it, and ``symlabel_bench`` times them side by side ('before', 'torch', 'numpy',
'after'). ``random_predictor`` makes a Predictor of any size with random weights, for
both, where no trained model of that size exists.
"""

from typing import Dict, Optional

import torch

from symlabel_ros.labels import LabelScheme
from symlabel_ros.model.network import NetConfig, SymLabelNet
from symlabel_ros.predictor import Predictor

HISTORY_FRAMES = 50  # of a model without a template: the bundled models' t and w
WARMUP = 24
# Sizes of random networks (NetConfig fields) beside the bundled model's: the paper's
# (above the compiled loops' limit: the numpy loops run them) and a half-width network.
PAPER_SIZES = {'tcn_channels': 256, 'forecaster_hidden': 512,
               'label_encoder_hidden': 256, 'pose_encoder_hidden': 512}
SMALL_SIZES = {'tcn_channels': 32, 'forecaster_hidden': 64,
               'label_encoder_hidden': 32, 'pose_encoder_hidden': 128}


def reference_forecast(net: SymLabelNet, poses: torch.Tensor, future: int, warmup: int):
    """
    Forecast as the network did before the speed-up: eager, one ``nn.GRU`` call a step.

    Returns what ``SymLabelNet.forecast`` returns: future poses (warm-up frames cut),
    observed label logits, future label logits.
    """
    with torch.inference_mode():
        num_labels = net.cfg.num_labels
        observed_logits = net.labeler(poses)
        past = torch.nn.functional.one_hot(observed_logits.argmax(-1), num_labels).float()
        fc = net.forecaster
        state = fc.encode(poses, past)
        prev, steps = past[:, -1:], []
        for _ in range(future):
            out, state = fc.decoder(prev, state)
            step = fc.head(out)
            steps.append(step)
            prev = torch.nn.functional.one_hot(step.argmax(-1), num_labels).to(step.dtype)
        future_logits = torch.cat(steps, 1)
        labels = net.label_inputs(torch.cat([observed_logits, future_logits], 1))
        gen = net.generator
        t = poses.shape[1]
        state = gen.initial_state(poses, labels)
        outputs = []
        if warmup > 0:
            prev = poses[:, t - warmup - 1:t - 1]
            before = poses[:, t - warmup - 2:t - warmup - 1] if t - warmup >= 2 else None
            out, state = gen.cell(gen._inputs(prev, before, labels[:, t - warmup:t]), state)
            outputs.append(prev + gen.head(out))
        before, prev = poses[:, t - 2:t - 1], poses[:, t - 1:t]
        for k in range(future):
            out, state = gen.cell(gen._inputs(prev, before, labels[:, t + k:t + k + 1]),
                                  state)
            before, prev = prev, prev + gen.head(out)
            outputs.append(prev)
        return torch.cat(outputs, 1)[:, warmup:], observed_logits, future_logits


class ReferenceNet:
    """A network whose ``forecast`` is ``reference_forecast`` (same weights)."""

    def __init__(self, net: SymLabelNet):
        self.net = net
        self.cfg = net.cfg

    def forecast(self, poses, future: int, warmup: int, future_labels=None):
        if future_labels is not None:
            raise ValueError('the reference path has no labels oracle (future_labels)')
        return reference_forecast(self.net, poses, future, warmup)


def torch_predictor(predictor: Predictor) -> Predictor:
    """Return a Predictor of the same model on the torch engine (SymLabelNet.forecast)."""
    return Predictor(predictor.net, predictor.meta, predictor.device, engine='torch')


def numpy_loops_predictor(predictor: Predictor) -> Predictor:
    """Return a Predictor of the same model on the numpy engine, its loops in numpy."""
    return Predictor(predictor.net, predictor.meta, predictor.device, compiled_loops=False)


def reference_predictor(predictor: Predictor) -> Predictor:
    """Return a Predictor of the same model that forecasts on the reference path."""
    reference = torch_predictor(predictor)
    reference.net = ReferenceNet(predictor.net)
    return reference


def random_net(sizes: Dict, scheme: Optional[LabelScheme] = None, use_labels: bool = True,
               seed: int = 0) -> SymLabelNet:
    """
    Make a network of the given sizes (NetConfig fields) with random weights.

    f_G's head is drawn at a realistic scale (std 0.01): left at zero, as a fresh
    network's, it would forecast standing still and hide differences between the paths.
    """
    scheme = scheme or LabelScheme.create('kinematic')
    torch.manual_seed(seed)
    net = SymLabelNet(NetConfig(num_labels=len(scheme.label_names), use_labels=use_labels,
                                **sizes))
    torch.nn.init.normal_(net.generator.head.weight, std=0.01)
    return net


def random_predictor(sizes: Dict, use_labels: bool = True, seed: int = 0,
                     template: Optional[Predictor] = None) -> Predictor:
    """
    Make a Predictor of a random network; label scheme, t and w of ``template`` if given.

    Without a template: the kinematic labels, t = 50 and w = 24 of the bundled models.
    """
    scheme = template.label_scheme if template else LabelScheme.create('kinematic')
    net = random_net(sizes, scheme, use_labels, seed)
    meta = {'history_frames': template.history_frames if template else HISTORY_FRAMES,
            'default_warmup': template.default_warmup if template else WARMUP,
            'label_names': scheme.label_names, 'label_scheme': scheme.state_dict()}
    return Predictor(net, meta)
