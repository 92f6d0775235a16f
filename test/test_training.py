# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Training on real data: the loss goes down, checkpoints resume, the model file loads."""

import float32
import numpy as np
import pytest
import torch

from symlabel_ros import dataset, labels, model_card, skeleton, training
from symlabel_ros.model.network import SymLabelNet
from symlabel_ros.predictor import Predictor

TINY = {'batch_size': 8, 'tcn_channels': 16, 'forecaster_hidden': 16,
        'label_encoder_hidden': 8, 'pose_encoder_hidden': 16, 'speeds': [1.0], 'threads': 1}


def test_time_scaling_changes_speed_not_path(cmu_root):
    (seq,) = [s for s in dataset.load_cmu(cmu_root, 'test') if s.name == 'walking_1']
    fast = training.time_scaled(seq.joints, 1.25)
    assert abs(len(fast) - len(seq.joints) / 1.25) <= 1
    np.testing.assert_allclose(fast[0], seq.joints[0])
    assert np.abs(fast[-1] - seq.joints[-1]).max() < 0.05


def test_a_short_run_lowers_the_loss_on_real_data(cmu_root):
    torch.manual_seed(0)
    sequences = [s for s in dataset.load_cmu(cmu_root, 'validation') if s.action == 'walking']
    cfg = training.TrainConfig(**TINY)
    scheme = labels.LabelScheme.create('kinematic')
    sampler = training.WindowSampler(sequences, scheme, cfg, np.random.default_rng(0))
    inputs, targets, ids = sampler.batch()
    assert inputs.shape == (8, 50, 51) and targets.shape == (8, 100, 51)
    assert ids.shape == (8, 100)
    net = SymLabelNet(cfg.net_config(scheme.num_labels))
    optimizer = torch.optim.Adam(net.parameters(), 3e-3)
    first, _ = training.training_loss(net, inputs, targets, ids, cfg)
    for _ in range(40):
        loss, parts = training.training_loss(net, inputs, targets, ids, cfg)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    assert loss.item() < 0.7 * first.item()
    assert set(parts) == {'pose', 'f_L', 'f_F'}


def test_batches_see_other_bodies_noise_and_idle_people_and_learn_clean_targets(cmu_root):
    sequences = [s for s in dataset.load_cmu(cmu_root, 'validation') if s.action == 'walking']
    scheme = labels.LabelScheme.create('kinematic')
    cfg = training.TrainConfig(**{**TINY, 'batch_size': 32}, body_scale_range=[0.6, 1.2],
                               bone_scale=0.15, joint_offset_m=0.025, tilt_max_deg=5.0,
                               jitter_max_m=0.02, jitter_share=1.0, idle_share=0.5)
    sampler = training.WindowSampler(sequences, scheme, cfg, np.random.default_rng(0))
    inputs, targets, ids = (x.numpy() for x in sampler.batch())
    # Noise on the observed frames the network sees, never on what it should produce.
    noise = np.abs(inputs - targets[:, :cfg.history]).max(axis=(1, 2))
    # At most a few centimetres, larger for small bodies seen at the reference size.
    assert np.all(noise > 0.0) and np.all(noise < 0.3)
    motion = np.abs(np.diff(targets, axis=1)).max(axis=(1, 2))
    still = motion < 0.01
    assert 0.2 < still.mean() < 0.8, 'about half the windows are idle people'
    # Idle people are labelled as the labeler sees them: not walking.
    walking = scheme.label_names.index('walking')
    assert (ids[still] != walking).mean() > 0.9


def test_mirroring_doubles_the_clips(cmu_root):
    sequences = [s for s in dataset.load_cmu(cmu_root, 'validation') if s.action == 'walking']
    scheme = labels.LabelScheme.create('kinematic')
    cfg = training.TrainConfig(**{**TINY, 'mirror': False})
    plain = training.WindowSampler(sequences, scheme, cfg, np.random.default_rng(0))
    cfg = training.TrainConfig(**{**TINY, 'mirror': True})
    both = training.WindowSampler(sequences, scheme, cfg, np.random.default_rng(0))
    assert len(both.clips) == 2 * len(plain.clips)
    np.testing.assert_allclose(both.clips[1], skeleton.mirror(both.clips[0]), atol=1e-6)


def test_train_resume_and_model_file(cmu_root, tmp_path, capsys):
    cfg = training.TrainConfig(**TINY, data=str(cmu_root), adam_epochs=1, sgd_epochs=1,
                               steps_per_epoch=2, output=str(tmp_path / 'model.pt'),
                               checkpoint=str(tmp_path / 'ck.pt'))
    training.train(cfg)
    out = capsys.readouterr().out
    assert 'epoch 1/2 adam' in out and 'epoch 2/2 sgd' in out
    predictor = Predictor.load(tmp_path / 'model.pt')
    assert predictor.label_names == labels.KINEMATIC_LABELS
    assert predictor.training_info['config']['steps_per_epoch'] == 2
    cfg.adam_epochs = 2
    training.train(cfg, resume=True)
    assert 'resumed from' in capsys.readouterr().out


def test_every_training_seed_gets_the_same_clusters(cmu_root):
    # A seed comparison must compare networks, not label sets: the k-means fit takes
    # cluster_seed, not the training seed.
    train = dataset.load_cmu(cmu_root, 'train')[:6]
    schemes = [training.initial_model(training.TrainConfig(
        **TINY, label_scheme='clusters', clusters=8, seed=seed), train)[1] for seed in (0, 3)]
    np.testing.assert_array_equal(*(s.clusters.centres for s in schemes))
    other = training.initial_model(training.TrainConfig(
        **TINY, label_scheme='clusters', clusters=8, cluster_seed=3), train)[1]
    assert not np.array_equal(other.clusters.centres, schemes[0].clusters.centres)


def test_training_on_validation_too_keeps_the_last_epoch(cmu_root, tmp_path, capsys,
                                                         monkeypatch):
    validate = training.validate
    errors = iter([90.0, 95.0, 99.0] * 2)  # validation is best after the first epoch

    def worsening(*args):
        return {**validate(*args), 'mpjpe_mean_mm': next(errors)}

    monkeypatch.setattr(training, 'validate', worsening)
    cfg = training.TrainConfig(**TINY, data=str(cmu_root), adam_epochs=3, sgd_epochs=0,
                               steps_per_epoch=1, output=str(tmp_path / 'model.pt'),
                               checkpoint=str(tmp_path / 'ck.pt'))
    training.train(cfg)
    held_out = int(capsys.readouterr().out.split(' training clips')[0].split()[-1])
    assert Predictor.load(tmp_path / 'model.pt').training_info['best_epoch'] == 1
    cfg.train_on_validation, cfg.checkpoint = True, str(tmp_path / 'ck2.pt')
    training.train(cfg)
    assert int(capsys.readouterr().out.split(' training clips')[0].split()[-1]) > held_out
    assert Predictor.load(tmp_path / 'model.pt').training_info['best_epoch'] == 3


def test_weight_average_follows_the_steps_with_a_ramped_decay():
    net = SymLabelNet(training.TrainConfig(**TINY).net_config(4))
    start = {k: v.clone() for k, v in net.state_dict().items()}
    average = training.WeightAverage(net, decay=0.9)
    with torch.no_grad():
        for p in net.parameters():
            p.add_(1.0)
    average.update(net)  # share 1 - 2/11 of the step: the start weights fade fast
    average.update(net)  # share 1 - 3/12
    moved = 1.0 - (2 / 11) * (3 / 12)
    name = next(n for n, _ in net.named_parameters())
    torch.testing.assert_close(average.weights[name], start[name] + moved)
    for _ in range(100):  # the ramp ends at the decay itself
        average.update(net)
    assert average.steps == 102
    torch.testing.assert_close(average.network(net).state_dict()[name], start[name] + 1.0)


def test_training_keeps_the_averaged_weights_across_a_resume(cmu_root, tmp_path, capsys):
    cfg = training.TrainConfig(**TINY, data=str(cmu_root), adam_epochs=1, sgd_epochs=1,
                               steps_per_epoch=2, weight_average_decay=0.99,
                               train_on_validation=True, output=str(tmp_path / 'model.pt'),
                               checkpoint=str(tmp_path / 'ck.pt'))
    training.train(cfg)
    assert '(last step: mean' in capsys.readouterr().out
    cfg.sgd_epochs = 2
    training.train(cfg, resume=True)
    state = torch.load(tmp_path / 'ck.pt', weights_only=False)
    assert state['average']['steps'] == 6  # the resumed run went on from step 4
    saved = torch.load(tmp_path / 'model.pt', weights_only=False)['state_dict']  # last epoch
    name = next(iter(saved))
    torch.testing.assert_close(saved[name], state['average']['weights'][name])
    assert not torch.equal(saved[name], state['net'][name])  # not the last step's weights
    info = Predictor.load(tmp_path / 'model.pt').training_info
    assert 'last_step_mpjpe_mean_mm' in info['history'][-1]
    # A run started without the average gets one from where it is resumed with it.
    cfg.weight_average_decay, cfg.sgd_epochs, cfg.checkpoint = 0.0, 1, str(tmp_path / 'c2.pt')
    training.train(cfg)
    assert torch.load(tmp_path / 'c2.pt', weights_only=False)['average'] is None
    cfg.weight_average_decay, cfg.sgd_epochs = 0.99, 2
    training.train(cfg, resume=True)
    assert torch.load(tmp_path / 'c2.pt', weights_only=False)['average']['steps'] == 2


def test_generator_labels_are_the_truth_or_the_networks_own(cmu_root):
    torch.manual_seed(0)
    sequences = [s for s in dataset.load_cmu(cmu_root, 'validation') if s.action == 'walking']
    scheme = labels.LabelScheme.create('kinematic')
    cfg = training.TrainConfig(**TINY)
    inputs, _, ids = training.WindowSampler(sequences, scheme, cfg,
                                            np.random.default_rng(0)).batch()
    net = SymLabelNet(cfg.net_config(scheme.num_labels)).eval()
    truth = net.onehot(ids)
    assert torch.equal(training.generator_labels(net, inputs, ids, cfg), truth)  # the paper's
    cfg.predicted_label_share = 1.0
    own = training.generator_labels(net, inputs, ids, cfg)
    _, observed, future = net.forecast(inputs, cfg.future, cfg.warmup)
    np.testing.assert_array_equal(own[:, :cfg.history].argmax(-1), observed.argmax(-1))
    np.testing.assert_array_equal(own[:, cfg.history:].argmax(-1), future.argmax(-1))
    assert set(own.unique().tolist()) == {0.0, 1.0}   # one-hot
    cfg.predicted_label_share = 0.5
    mixed = training.generator_labels(net, inputs, ids, cfg)
    rows = [torch.equal(mixed[i], truth[i]) or torch.equal(mixed[i], own[i])
            for i in range(len(ids))]
    assert all(rows) and 0 < sum(torch.equal(m, t) for m, t in zip(mixed, truth)) < len(ids)
    # Soft labels: f_L's and f_F's distributions, what inference feeds f_G.
    cfg.predicted_label_share, net.cfg.soft_labels = 1.0, True
    soft = training.generator_labels(net, inputs, ids, cfg)
    torch.testing.assert_close(soft, torch.cat([observed, future], 1).softmax(-1))
    assert torch.equal(soft.argmax(-1), own.argmax(-1)) and soft.max() < 1.0
    # Label dropout: some windows' labels say nothing (uniform on every frame), the
    # others are as without it.
    cfg.label_dropout = 0.5
    dropped = training.generator_labels(net, inputs, ids, cfg)
    uniform = torch.full_like(soft[0], 1.0 / scheme.num_labels)
    blank = [torch.equal(dropped[i], uniform) for i in range(len(ids))]
    assert 0 < sum(blank) < len(ids)
    assert all(torch.allclose(dropped[i], soft[i]) for i in range(len(ids)) if not blank[i])


def test_label_forecaster_stage_trains_f_F_alone_on_a_model_file(cmu_root, tmp_path, capsys):
    torch.manual_seed(0)
    base = tmp_path / 'base.pt'
    training.train(training.TrainConfig(**TINY, data=str(cmu_root), adam_epochs=1,
                                        sgd_epochs=0, steps_per_epoch=1, output=str(base),
                                        checkpoint=str(tmp_path / 'base_ck.pt')))
    stage = training.TrainConfig(**{**TINY, 'forecaster_hidden': 64}, data=str(cmu_root),
                                 stage='label_forecaster', init=str(base), adam_epochs=1,
                                 sgd_epochs=1, steps_per_epoch=2, adam_lr=1e-2,
                                 forecaster_past='labeler', forecaster_free_share=0.5,
                                 transition_weight=5.0, label_future=60,
                                 weight_average_decay=0.99, output=str(tmp_path / 'f_F.pt'),
                                 checkpoint=str(tmp_path / 'f_F_ck.pt'))
    training.train(stage)
    assert 'stage label_forecaster from' in capsys.readouterr().out
    before = Predictor.load(base).net.state_dict()
    after = Predictor.load(tmp_path / 'f_F.pt')  # loadable: format and checksum hold
    assert after.label_names == labels.KINEMATIC_LABELS
    for name, value in after.net.state_dict().items():
        assert torch.equal(value, before[name]) != name.startswith('forecaster.'), name
    info = after.training_info
    assert info['config']['stage'] == 'all' and info['config']['adam_epochs'] == 1
    (record,) = info['stages']
    assert record['stage'] == 'label_forecaster' and record['config']['label_future'] == 60
    assert record['config']['forecaster_hidden'] == 16  # the sizes are the file's
    assert record['init_weights_sha256'] == Predictor.load(base).meta['weights_sha256']
    assert len(record['history']) == 2 and 'transition_recall' in record['validation']


@pytest.mark.parametrize('use_labels, soft_labels', [(True, False), (True, True),
                                                     (False, True)])
def test_pose_generator_stage_trains_f_G_alone_on_a_model_file(cmu_root, tmp_path, capsys,
                                                               use_labels, soft_labels):
    torch.manual_seed(0)
    base = tmp_path / 'base.pt'
    training.train(training.TrainConfig(**TINY, data=str(cmu_root), adam_epochs=1,
                                        sgd_epochs=0, steps_per_epoch=1, output=str(base),
                                        use_labels=use_labels,
                                        checkpoint=str(tmp_path / 'base_ck.pt')))
    stage = training.TrainConfig(**TINY, data=str(cmu_root), stage='pose_generator',
                                 init=str(base), adam_epochs=1, sgd_epochs=0,
                                 steps_per_epoch=2, adam_lr=1e-2, predicted_label_share=1.0,
                                 soft_labels=soft_labels, label_dropout=0.5 * use_labels,
                                 output=str(tmp_path / 'f_G.pt'),
                                 checkpoint=str(tmp_path / 'f_G_ck.pt'))
    training.train(stage)
    assert 'stage pose_generator from' in capsys.readouterr().out
    before = Predictor.load(base).net.state_dict()
    after = Predictor.load(tmp_path / 'f_G.pt')
    # The stage sets how f_G takes its labels (a model without labels takes none).
    assert after.net.cfg.soft_labels == (soft_labels and use_labels)
    assert after.training_info['stages'][0]['config']['soft_labels'] == after.net.cfg.soft_labels
    for name, value in after.net.state_dict().items():
        assert torch.equal(value, before[name]) != name.startswith('generator.'), name
    (record,) = after.training_info['stages']
    assert record['stage'] == 'pose_generator' and set(record['history'][0]) >= {'pose'}
    assert 'f_F' not in record['history'][0]   # f_L and f_F are not trained, nor scored
    card = model_card._schedule(after.training_info, after)
    blanked = "f_G's labels blanked (a uniform distribution) in 50% of windows"
    assert (blanked in card) == use_labels
    # The stage refuses a file that went through it, as the f_F stage does.
    again = training.TrainConfig(**{**vars(stage), 'init': str(tmp_path / 'f_G.pt')})
    with pytest.raises(SystemExit, match='already went through stage pose_generator'):
        training.train(again)


def test_pose_generator_stage_can_start_f_G_from_a_model_without_labels(cmu_root, tmp_path):
    torch.manual_seed(0)
    files = {}
    for name, use_labels in (('labels', True), ('no_labels', False)):
        files[name] = str(tmp_path / f'{name}.pt')
        training.train(training.TrainConfig(**TINY, data=str(cmu_root), adam_epochs=1,
                                            sgd_epochs=0, steps_per_epoch=1,
                                            use_labels=use_labels, output=files[name],
                                            checkpoint=str(tmp_path / f'{name}_ck.pt')))
    # At a learning rate of 0 the stage's output is the graft itself.
    stage = training.TrainConfig(**TINY, data=str(cmu_root), stage='pose_generator',
                                 init=files['labels'], generator_from=files['no_labels'],
                                 adam_epochs=1, sgd_epochs=0, steps_per_epoch=1, adam_lr=0.0,
                                 output=str(tmp_path / 'f_G.pt'),
                                 checkpoint=str(tmp_path / 'f_G_ck.pt'))
    training.train(stage)
    grafted, source = Predictor.load(tmp_path / 'f_G.pt'), Predictor.load(files['no_labels'])
    poses = torch.as_tensor(dataset.load_cmu(cmu_root, 'validation')[0].joints[:50],
                            dtype=torch.float32).reshape(1, 50, 51)
    expected = source.net.forecast(poses, 25, 4)[0]
    # 50 observed and 29 generated frames; the grafted cell sums over more (zero) terms.
    float32.assert_close(grafted.net.forecast(poses, 25, 4)[0], expected,
                         float32.tolerance(max(1.0, expected.abs().max().item()),
                                           79 * (102 + 24)), 'poses')
    before = Predictor.load(files['labels']).net.state_dict()
    for name, value in grafted.net.state_dict().items():
        if not name.startswith('generator.'):   # f_L and f_F are the labels model's
            assert torch.equal(value, before[name]), name
    (record,) = grafted.training_info['stages']
    assert record['generator_from_weights_sha256'] == source.meta['weights_sha256']
    assert record['config']['generator_from'] == files['no_labels']
    card = model_card._schedule(grafted.training_info, grafted)
    assert f"f_G without labels of weights {source.meta['weights_sha256'][:12]}" in card
    for wrong, message in (({'generator_from': files['labels']}, 'without labels'),
                           ({'stage': 'all'}, 'setting of stage pose_generator')):
        with pytest.raises(SystemExit, match=message):
            training.train(training.TrainConfig(**{**vars(stage), **wrong}))


def test_forecaster_loss_options(cmu_root):
    torch.manual_seed(0)
    sequences = [s for s in dataset.load_cmu(cmu_root, 'validation') if s.action == 'soccer']
    scheme = labels.LabelScheme.create('kinematic')
    cfg = training.TrainConfig(**TINY, label_future=70)
    inputs, _, ids = training.WindowSampler(sequences, scheme, cfg,
                                            np.random.default_rng(0)).batch()
    assert ids.shape == (8, 120)  # windows as long as the label future
    ids[:4, cfg.history:] = ids[:4, cfg.history - 1:cfg.history]  # no change in these
    net = SymLabelNet(cfg.net_config(scheme.num_labels))
    plain = training.forecaster_loss(net, inputs, ids, cfg)
    # Scheduled sampling with no free window is teacher forcing.
    cfg.forecaster_free_share = 1e-9
    torch.testing.assert_close(training.forecaster_loss(net, inputs, ids, cfg), plain)
    # Free running decodes as at inference.
    past = net.onehot(ids[:, :cfg.history])
    free = net.forecaster.forward_sampled(inputs, past, ids[:, cfg.history:],
                                          torch.ones(len(ids), dtype=torch.bool))
    torch.testing.assert_close(free, net.forecaster.forecast(inputs, past, 70))
    cfg.forecaster_free_share, cfg.transition_weight = 0.0, 1.0 + 1e-9
    torch.testing.assert_close(training.forecaster_loss(net, inputs, ids, cfg), plain)
    changes = (ids[:, cfg.history:] != ids[:, cfg.history - 1:cfg.history]).any(1)
    assert changes[4:].all() and not changes[:4].any()
    cfg.transition_weight = 1e6  # only the changing windows count
    logits = net.forecaster.forward_teacher(inputs, past, net.onehot(ids[:, cfg.history:]))
    expected = torch.nn.functional.cross_entropy(
        logits[changes].transpose(1, 2), ids[changes, cfg.history:])
    torch.testing.assert_close(training.forecaster_loss(net, inputs, ids, cfg), expected,
                               rtol=1e-4, atol=1e-4)
    # Sampling from the softmax feeds other labels than the argmax, not other logits first.
    torch.manual_seed(1)
    sampled = net.forecaster.forward_sampled(inputs, past, ids[:, cfg.history:],
                                             torch.ones(len(ids), dtype=torch.bool), True)
    torch.testing.assert_close(sampled[:, 0], free[:, 0])
    assert not torch.allclose(sampled, free)
    # The change loss: a window changes when some step leaves the last label.
    cfg.transition_weight, cfg.change_bce_weight = 1.0, 1.0
    last = ids[:, cfg.history - 1]
    torch.testing.assert_close(training.forecaster_loss(net, inputs, ids, cfg),
                               plain + training.change_loss(logits, last, changes))
    certain = torch.full_like(logits, -30.0)
    certain.scatter_(-1, ids[:, cfg.history:, None], 30.0)  # the truth, sure of itself
    assert training.change_loss(certain, last, changes) < 1e-4
    assert changes.any() and not changes.all()
    repeating = torch.full_like(logits, -30.0)   # sure that nothing changes
    repeating.scatter_(-1, last[:, None, None].expand(-1, logits.shape[1], 1), 30.0)
    assert training.change_loss(repeating, last, changes) > 1.0  # the changes it missed
    assert training.change_loss(repeating[~changes], last[~changes], changes[~changes]) < 1e-4
    with pytest.raises(SystemExit, match='needs --init'):
        training.TrainConfig(stage='label_forecaster').check()
