# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Shapes, causality, warm-up and losses of the networks."""

import float32
import pytest
import torch

from symlabel_ros.model.network import (label_loss, LabelForecaster, NetConfig, pose_loss,
                                        PoseGenerator, PoseLabeler, SymLabelNet)
from symlabel_ros.model.reference import reference_forecast

CFG = NetConfig(num_labels=5, tcn_channels=16, forecaster_hidden=24,
                label_encoder_hidden=8, pose_encoder_hidden=16)


def _poses(batch=3, frames=40):
    return torch.randn(batch, frames, 51, generator=torch.Generator().manual_seed(0))


def test_labeler_shapes_and_causality():
    labeler = PoseLabeler(CFG)
    poses = _poses()
    logits = labeler(poses)
    assert logits.shape == (3, 40, 5)
    changed = poses.clone()
    changed[:, 30:] += 1.0
    # Frames before 30 never see frames from 30 on: a streaming labeler.
    assert torch.allclose(labeler(changed)[:, :30], logits[:, :30])
    assert not torch.allclose(labeler(changed)[:, 30:], logits[:, 30:])


def test_receptive_field_is_about_65_frames():
    labeler = PoseLabeler(CFG)
    poses = _poses(1, 120)
    base = labeler(poses)[0, -1]
    early = poses.clone()
    early[:, :120 - 63] += 5.0
    assert torch.allclose(labeler(early)[0, -1], base)
    late = poses.clone()
    late[:, 120 - 63] += 5.0
    assert not torch.allclose(labeler(late)[0, -1], base)


def test_forecaster_teacher_and_free_running():
    forecaster = LabelForecaster(CFG)
    net = SymLabelNet(CFG)
    past = net.onehot(torch.randint(0, 5, (3, 40)))
    future = net.onehot(torch.randint(0, 5, (3, 25)))
    assert forecaster.forward_teacher(_poses(), past, future).shape == (3, 25, 5)
    assert forecaster.forecast(_poses(), past, 60).shape == (3, 60, 5)


@pytest.mark.parametrize('warmup', [0, 1, 24])
def test_generator_warmup_reestimates_observed_frames(warmup):
    gen = PoseGenerator(CFG)
    poses = _poses()
    labels = SymLabelNet(CFG).onehot(torch.randint(0, 5, (3, 40 + 10)))
    out = gen(poses, labels, 10, warmup)
    assert out.shape == (3, warmup + 10, 51)
    # With an untrained (zero) output layer every frame repeats its input pose: the
    # warm-up outputs are the observed poses, the forecast holds the last one.
    if warmup:
        assert torch.allclose(out[:, :warmup], poses[:, 40 - warmup - 1:39])
    assert torch.allclose(out[:, -1], poses[:, -1])


def test_generator_without_labels_ignores_them():
    gen = PoseGenerator(NetConfig(**{**CFG.to_dict(), 'use_labels': False}))
    torch.nn.init.normal_(gen.head.weight, std=0.1)
    net = SymLabelNet(CFG)
    a = gen(_poses(), net.onehot(torch.zeros(3, 50, dtype=torch.long)), 10, 4)
    b = gen(_poses(), net.onehot(torch.full((3, 50), 4)), 10, 4)
    assert torch.equal(a, b)


def test_graft_forecasts_as_the_generator_without_labels_until_trained():
    torch.manual_seed(0)
    source = PoseGenerator(NetConfig(**{**CFG.to_dict(), 'use_labels': False}))
    torch.nn.init.normal_(source.head.weight, std=0.1)
    grafted = PoseGenerator(CFG)
    grafted.graft(source)
    net = SymLabelNet(CFG)
    walking = net.onehot(torch.zeros(3, 50, dtype=torch.long))
    with torch.no_grad():
        expected = source(_poses(), walking, 10, 4)
        # The recurrences over 40 observed and 14 generated frames; the grafted cell sums
        # over more (zero) terms, in another order.
        limit = float32.tolerance(max(1.0, expected.abs().max().item()), 54 * (102 + 24))
        for labels in (walking, net.onehot(torch.randint(0, 5, (3, 50)))):
            float32.assert_close(grafted(_poses(), labels, 10, 4), expected, limit, 'poses')
    # One step of training gives the labels a say: the forecast now depends on them.
    optimizer = torch.optim.SGD(grafted.parameters(), 0.1)
    moving = _poses() + torch.linspace(0, 1, 40)[None, :, None]
    pose_loss(grafted(_poses(), walking, 10, 4)[:, -10:], moving[:, -10:]).backward()
    optimizer.step()
    with torch.no_grad():
        a = grafted(_poses(), walking, 10, 4)
        b = grafted(_poses(), net.onehot(torch.full((3, 50), 4)), 10, 4)
    assert not torch.allclose(a, b, atol=1e-5)


def test_graft_refuses_generators_it_cannot_join():
    without = NetConfig(**{**CFG.to_dict(), 'use_labels': False})
    with pytest.raises(ValueError, match='without labels'):
        PoseGenerator(CFG).graft(PoseGenerator(CFG))
    with pytest.raises(ValueError, match='without labels'):
        PoseGenerator(without).graft(PoseGenerator(without))
    wider = NetConfig(**{**without.to_dict(), 'pose_encoder_hidden': 32})
    with pytest.raises(ValueError, match='16 and 32 units'):
        PoseGenerator(CFG).graft(PoseGenerator(wider))


def test_soft_labels_feed_f_G_the_label_distributions():
    torch.manual_seed(0)
    hard = SymLabelNet(CFG)
    torch.nn.init.normal_(hard.generator.head.weight, std=0.1)
    soft = SymLabelNet(NetConfig(**{**CFG.to_dict(), 'soft_labels': True}))
    soft.load_state_dict(hard.state_dict())
    poses = _poses(2, 50)
    by_hand = hard.labeler(poses).softmax(-1)
    torch.testing.assert_close(soft.label_inputs(hard.labeler(poses)), by_hand)
    hard_out, observed, future = hard.forecast(poses, 30, 24)
    soft_out, soft_observed, soft_future = soft.forecast(poses, 30, 24)
    # f_L and f_F are the same networks; only what f_G takes differs.
    assert torch.equal(observed, soft_observed) and torch.equal(future, soft_future)
    assert not torch.allclose(hard_out, soft_out, atol=1e-4)
    labels = torch.cat([observed, future], 1).softmax(-1)
    state = soft.generator.initial_state(poses, labels)
    torch.testing.assert_close(
        soft.generator.generate(poses, labels, state, 30, 24, keep_warmup=False), soft_out)


def test_end_to_end_forecast_shapes():
    net = SymLabelNet(CFG)
    poses, observed, future = net.forecast(_poses(2, 50), 30, 24)
    assert poses.shape == (2, 30, 51) and observed.shape == (2, 50, 5)
    assert future.shape == (2, 30, 5)


def test_losses_by_hand():
    pred = torch.zeros(1, 2, 6)
    target = torch.tensor([[[3.0, 4.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]]])
    # Per-joint distances 5, 0, 2, 0 -> mean 1.75 (eq. 10).
    assert pose_loss(pred, target).item() == pytest.approx(1.75)
    logits = torch.tensor([[[0.0, 0.0]]])
    assert label_loss(logits, torch.tensor([[1]])).item() == pytest.approx(0.693147, 1e-5)


def test_generator_trains_through_the_free_running_loop():
    gen = PoseGenerator(CFG)
    torch.nn.init.normal_(gen.head.weight, std=0.1)
    labels = SymLabelNet(CFG).onehot(torch.randint(0, 5, (3, 40 + 10)))
    out = gen(_poses(), labels, 10, 4)
    out.pow(2).mean().backward()
    assert gen.cell.weight_hh_l0.grad.abs().sum() > 0
    assert gen.label_encoder.weight_hh_l0.grad.abs().sum() > 0
    with torch.no_grad():  # inference runs the same loop without autograd
        assert torch.allclose(gen(_poses(), labels, 10, 4), out, atol=1e-6)


def test_inference_follows_weight_changes():
    # The free-running loops read the modules' weights at each call: changes must show.
    net = SymLabelNet(CFG).eval()
    torch.nn.init.normal_(net.generator.head.weight, std=0.1)
    poses = _poses(2, 50)
    first = net.forecast(poses, 20, 8)[0]
    with torch.no_grad():
        net.generator.label_encoder.weight_hh_l0.mul_(2.0)
        net.forecaster.decoder.bias_hh_l0.add_(0.5)
    changed = net.forecast(poses, 20, 8)[0]
    assert not torch.allclose(first, changed)
    assert torch.allclose(changed, reference_forecast(net, poses, 20, 8)[0], atol=1e-5)
