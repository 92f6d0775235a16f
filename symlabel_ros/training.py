# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Training of the symbolic-label forecaster (``symlabel_train``).

Adam then SGD, as in the paper; ground-truth one-hot labels are fed to f_F and f_G;
left/right mirroring and time scaling multiply the little CMU data there is, and random
bodies, joint placements, tilts, tracker noise and idle people (``augment``) stand in
for the people and trackers CMU does not hold. Progress goes to stdout, a checkpoint is
written every epoch, and ``--resume`` picks it up.

``--stage label_forecaster --init MODEL`` trains f_F alone on top of a model file, the
other networks frozen (``config/train_label_forecaster.yaml``): with f_L's labels as its
past, the decoder fed its own argmax as at inference, and label changes weighted
(``forecaster_*``, ``transition_weight``), it stops merely repeating the last label.
``--stage pose_generator --init MODEL`` then trains f_G alone (e_L, e_P and the pose
decoder), f_L and f_F frozen, fed the labels that f_F now forecasts.
"""

import argparse
from dataclasses import asdict, dataclass, field, fields, MISSING, replace
import json
from pathlib import Path
import time
from typing import List, Optional

import numpy as np
import torch

from symlabel_ros import augment, dataset, labels as label_schemes, skeleton
from symlabel_ros.body import PersonFrame
from symlabel_ros.metrics import label_forecast_scores, mpjpe
from symlabel_ros.model.model_file import save_model
from symlabel_ros.model.network import label_loss, NetConfig, pose_loss, SymLabelNet
from symlabel_ros.predictor import Predictor
from symlabel_ros.resample import RATE_HZ, resample


LABEL_FORECASTER = 'label_forecaster'
POSE_GENERATOR = 'pose_generator'
EVERY_NETWORK = 'all'
STAGES = (EVERY_NETWORK, LABEL_FORECASTER, POSE_GENERATOR)
FORECASTER_PAST = ('truth', 'labeler')


@dataclass
class TrainConfig:
    """Everything a training run depends on; a YAML file or flags override it."""

    data: str = dataset.DEFAULT_CMU_ROOT   # a CMU-Mocap or Human3.6M root (dataset.load)
    output: str = 'symlabel_ros/models/default.pt'
    checkpoint: str = 'checkpoints/last.pt'
    label_scheme: str = 'kinematic'
    clusters: int = 8
    # The k-means fit's seed (the cluster label schemes), apart from ``seed``: every seed of
    # a comparison is then trained on one set of clusters (k = 8 and 16 find other optima
    # from other seeds, even with the fit's ten restarts).
    cluster_seed: int = 0
    use_labels: bool = True
    history: int = 50
    future: int = 50
    warmup: int = 24
    batch_size: int = 64
    adam_epochs: int = 24
    sgd_epochs: int = 3
    steps_per_epoch: int = 150
    adam_lr: float = 5e-4
    sgd_lr: float = 1e-4
    speeds: List[float] = field(default_factory=lambda: [0.85, 1.0, 1.15])
    mirror: bool = True
    yaw_jitter_deg: float = 10.0
    # Share of windows seen from a random heading: the person then moves in any
    # direction relative to the frame, so forecasts follow the observed path (people
    # also walk backwards and sideways) instead of assuming forward motion.
    any_heading_share: float = 0.0
    # Action weights: 0 samples windows uniformly, 1 gives every action the same share.
    action_balance: float = 0.5
    # Share of windows whose f_G is fed the network's own labels (f_L's argmax on the
    # observed frames, f_F's free-running forecast after them) instead of the ground
    # truth: what f_G sees at inference. 0 is the paper's training (DESIGN.md).
    predicted_label_share: float = 0.0
    # f_G fed the network's labels as distributions (NetConfig.soft_labels); the stage
    # pose_generator sets it on the model file it trains, the other stages keep the file's.
    soft_labels: bool = False
    # Share of windows whose f_G is fed no information in its labels: a uniform
    # distribution over the labels on every frame (past and future), so that it learns
    # to carry the pose from the poses too and cannot lean on the labels alone (tried in
    # the pose_generator stage, not kept: docs/MODEL.md: the pose generator).
    label_dropout: float = 0.0
    # pose_generator stage: a model file without labels whose f_G (e_P, the cell, the
    # head) the stage starts from, the labels wired in at zero (PoseGenerator.graft), so
    # that f_G learns what the labels add to a pose model that does without them.
    generator_from: str = ''
    # Bodies and trackers CMU does not hold (augment.augment_windows): an overall scale,
    # each bone scaled by up to +-bone_scale, hip / shoulder / spine / head points moved
    # (standard deviation joint_offset_m), a tilt of up to tilt_max_deg; tracker noise
    # of up to jitter_max_m on the observed frames of a jitter_share of the windows; an
    # idle_share of windows turned into people standing idle (swaying idle_sway_m).
    body_scale_range: List[float] = field(default_factory=lambda: [1.0, 1.0])
    bone_scale: float = 0.0
    joint_offset_m: float = 0.0
    tilt_max_deg: float = 0.0
    jitter_max_m: float = 0.0
    jitter_share: float = 0.0
    idle_share: float = 0.0
    idle_sway_m: float = 0.005
    # Train on the validation files too, once the schedule was chosen with them held out:
    # the last epoch's model is kept, since validation then measures fit, not generalisation.
    train_on_validation: bool = False
    # Decay of an exponential moving average of the weights, taken after every step;
    # the average is validated and saved instead of the last step's weights. 0: off.
    weight_average_decay: float = 0.0
    # What f_F learns from (both stages; the defaults are the paper's training). Past
    # labels fed to its encoder and first decoder step: 'truth' (ground truth) or
    # 'labeler' (f_L's argmax, what f_F gets at inference).
    forecaster_past: str = 'truth'
    # Share of windows whose decoder runs free, fed the argmax of its own previous step
    # as at inference, instead of the true previous label (scheduled sampling).
    forecaster_free_share: float = 0.0
    # Free-running windows fed a label drawn from f_F's softmax instead of its argmax.
    forecaster_sample: bool = False
    # Cross-entropy weight of the windows whose true label changes within the label
    # future (1: every window alike; the frames of a window share its weight).
    transition_weight: float = 1.0
    # Weight of a per-window binary cross entropy on "the label changes within the label
    # future", whose probability is the largest over the steps of 1 - p(last past label).
    change_bce_weight: float = 0.0
    # Future frames f_F is trained to forecast (0: ``future``); more than ``future``
    # lengthens the training windows for f_F's loss alone.
    label_future: int = 0
    # 'all' trains every network from scratch. 'label_forecaster' starts from the model
    # file ``init`` and trains f_F alone: f_L, e_L, e_P and f_G stay frozen, and the label
    # scheme, history and warm-up come from that file; the last epoch is kept.
    # 'pose_generator' does the same for f_G (e_L, e_P, the pose decoder), f_L and f_F
    # frozen: f_G learns from the labels of the f_F it will be fed.
    stage: str = 'all'
    init: str = ''
    seed: int = 0
    threads: int = 2
    tcn_channels: int = 64
    forecaster_hidden: int = 128
    label_encoder_hidden: int = 64
    pose_encoder_hidden: int = 256

    @property
    def epochs(self) -> int:
        return self.adam_epochs + self.sgd_epochs

    @property
    def label_frames(self) -> int:
        """Future frames of f_F's loss."""
        return self.label_future or self.future

    def check(self) -> None:
        """Refuse settings that cannot train, before any data is loaded."""
        if self.stage not in STAGES:
            raise SystemExit(f'unknown stage {self.stage!r}; use one of {", ".join(STAGES)}')
        if self.stage != EVERY_NETWORK and not self.init:
            raise SystemExit(f'stage {self.stage} needs --init, the model file to start '
                             'from')
        if self.generator_from and self.stage != POSE_GENERATOR:
            raise SystemExit(f'generator_from is a setting of stage {POSE_GENERATOR}')
        if self.forecaster_past not in FORECASTER_PAST:
            raise SystemExit(f'unknown forecaster_past {self.forecaster_past!r}; use one '
                             f'of {", ".join(FORECASTER_PAST)}')

    def net_config(self, num_labels: int) -> NetConfig:
        return NetConfig(num_labels, self.tcn_channels, 5, self.forecaster_hidden,
                         self.label_encoder_hidden, self.pose_encoder_hidden,
                         self.use_labels, self.soft_labels)


def time_scaled(joints: np.ndarray, speed: float) -> np.ndarray:
    """Play the motion ``speed`` times faster, resampled to 50 Hz."""
    if speed == 1.0:
        return joints
    times = np.arange(len(joints)) / RATE_HZ / speed
    return resample(times, joints, RATE_HZ, max_gap=np.inf)[0].joints


def _labels_for(scheme, sequence, joints: np.ndarray) -> np.ndarray:
    """Frame labels of an augmented copy: from its joints, or the file's labels stretched."""
    if scheme.from_joints:
        return scheme.label(joints)
    ids = scheme.label_sequence(sequence)
    return ids[np.round(np.linspace(0, len(ids) - 1, len(joints))).astype(int)]


class WindowSampler:
    """Random training windows from augmented copies of the sequences, with labels."""

    def __init__(self, sequences, scheme, cfg: TrainConfig, rng: np.random.Generator):
        self.length = cfg.history + max(cfg.future, cfg.label_frames)
        self.cfg, self.rng, self.scheme = cfg, rng, scheme
        self.clips, self.labels, actions = [], [], []
        for seq in sequences:
            for speed in cfg.speeds:
                for mirrored in ([False, True] if cfg.mirror else [False]):
                    joints = time_scaled(seq.joints, speed)
                    joints = skeleton.mirror(joints) if mirrored else joints
                    if len(joints) >= self.length:
                        self.clips.append(joints.astype(np.float32))
                        self.labels.append(_labels_for(scheme, seq, joints))
                        actions.append(seq.action)
        counts = np.array([len(c) - self.length + 1 for c in self.clips], dtype=float)
        # An action with n windows gets a share of n ** (1 - action_balance).
        per_action = {a: counts[np.array(actions) == a].sum() for a in set(actions)}
        weight = np.array([counts[i] / per_action[a] ** cfg.action_balance
                           for i, a in enumerate(actions)])
        self.clip_weights = weight / weight.sum()
        self.counts = counts.astype(int)

    def batch(self):
        """
        Network inputs [B, t, 51], targets [B, t + n, 51] and labels [B, t + n].

        n is the longer of ``future`` and the label future.

        Inputs are the observed frames with tracker noise, targets the clean frames,
        both in the person frame of the noisy observation (as at inference).
        """
        cfg, t = self.cfg, self.cfg.history
        picks = self.rng.choice(len(self.clips), cfg.batch_size, p=self.clip_weights)
        starts = [self.rng.integers(self.counts[i]) for i in picks]
        joints = np.stack([self.clips[i][s:s + self.length] for i, s in zip(picks, starts)])
        ids = np.stack([self.labels[i][s:s + self.length] for i, s in zip(picks, starts)])
        clean, still = augment.augment_windows(joints.astype(float), t, cfg, self.rng)
        if self.scheme.from_joints:
            for i in np.flatnonzero(still):
                ids[i] = self.scheme.label(clean[i])
        noisy = augment.noisy_history(clean, t, cfg, self.rng)
        frame = PersonFrame.from_history(noisy[:, :t])
        jitter = self.rng.uniform(-1, 1, len(picks)) * np.radians(cfg.yaw_jitter_deg)
        any_heading = self.rng.random(len(picks)) < cfg.any_heading_share
        frame.rigid = frame.rigid.turned(
            np.where(any_heading, self.rng.uniform(-np.pi, np.pi, len(picks)), jitter))
        inputs = frame.to_model(noisy[:, :t]).reshape(len(picks), t, -1)
        targets = frame.to_model(clean).reshape(len(picks), self.length, -1)
        return (torch.from_numpy(inputs.astype(np.float32)),
                torch.from_numpy(targets.astype(np.float32)), torch.from_numpy(ids).long())


def generator_labels(net: SymLabelNet, inputs, ids, cfg: TrainConfig) -> torch.Tensor:
    """
    Return f_G's label inputs [B, T, L]: ground truth one-hot, or the network's own.

    A ``predicted_label_share`` of windows gets the labels of f_L and f_F as inference
    feeds them (``SymLabelNet.label_inputs``), the others the ground truth; then a
    ``label_dropout`` share of windows gets a uniform distribution instead.
    """
    fed = net.onehot(ids)
    if not net.cfg.use_labels:
        return fed
    if cfg.predicted_label_share > 0.0:
        with torch.no_grad():
            observed = net.labeler(inputs)
            future = net.forecaster.forecast(inputs, net.onehot(observed.argmax(-1)),
                                             cfg.future)
            predicted = net.label_inputs(torch.cat([observed, future], 1))
        chosen = torch.rand(len(ids), 1) < cfg.predicted_label_share
        fed = torch.where(chosen[..., None], predicted, fed)
    if cfg.label_dropout > 0.0:
        dropped = torch.rand(len(ids), 1, 1) < cfg.label_dropout
        fed = torch.where(dropped, torch.full_like(fed, 1.0 / fed.shape[-1]), fed)
    return fed


def forecaster_loss(net: SymLabelNet, inputs, ids, cfg: TrainConfig) -> torch.Tensor:
    """
    f_F's cross entropy over the label future, as ``cfg`` says to train it.

    The defaults are the paper's: the true past labels, the decoder fed the true previous
    labels, every frame alike. ``forecaster_past``, ``forecaster_free_share`` and
    ``transition_weight`` move training towards inference and towards the windows where
    repeating the last label is wrong.
    """
    t, steps = cfg.history, cfg.label_frames
    future = ids[:, t:t + steps]
    if cfg.forecaster_past == 'labeler':
        with torch.no_grad():
            past = net.onehot(net.labeler(inputs).argmax(-1))
    else:
        past = net.onehot(ids[:, :t])
    if cfg.forecaster_free_share > 0.0:
        free = torch.rand(len(ids)) < cfg.forecaster_free_share
        logits = net.forecaster.forward_sampled(inputs, past, future, free,
                                                cfg.forecaster_sample)
    else:
        logits = net.forecaster.forward_teacher(inputs, past, net.onehot(future))
    changes = (future != ids[:, t - 1:t]).any(1)
    if cfg.transition_weight == 1.0:
        loss = label_loss(logits, future)
    else:
        weight = torch.where(changes, cfg.transition_weight, 1.0)
        frames = torch.nn.functional.cross_entropy(logits.transpose(1, 2), future,
                                                   reduction='none')
        loss = (frames.mean(1) * weight).sum() / weight.sum()
    if cfg.change_bce_weight > 0.0:
        loss = loss + cfg.change_bce_weight * change_loss(logits, ids[:, t - 1], changes)
    return loss


def change_loss(logits, last, changes) -> torch.Tensor:
    """
    Binary cross entropy of "the label changes within the forecast", one per window.

    ``logits`` [B, steps, L] of f_F's decoder, ``last`` [B] the last past label (ids),
    ``changes`` [B] (bool) whether the true label future holds another label. A window's
    probability of a change is the largest over its steps of 1 - p(``last``).
    """
    stay = logits.softmax(-1).gather(-1, last[:, None, None].expand(-1, logits.shape[1], 1))
    change = (1.0 - stay[..., 0]).amax(1).clamp(1e-6, 1.0 - 1e-6)
    return torch.nn.functional.binary_cross_entropy(change, changes.to(change.dtype))


def training_loss(net: SymLabelNet, inputs, targets, ids, cfg: TrainConfig):
    """
    Sum of the losses of the stage; f_F and f_G are fed one-hot labels.

    ``inputs`` are the observed frames as the network sees them (noisy), ``targets``
    the clean frames it should re-estimate (warm-up) and forecast. The
    label_forecaster stage has f_F's loss alone, the pose_generator stage f_G's.
    """
    if cfg.stage == LABEL_FORECASTER:
        part = forecaster_loss(net, inputs, ids, cfg)
        return part, {'f_F': part.item()}
    t, w = cfg.history, cfg.warmup
    fed = generator_labels(net, inputs, ids[:, :t + cfg.future], cfg)
    generated = net.generator(inputs, fed, cfg.future, w)
    parts = {'pose': pose_loss(generated, targets[:, t - w:t + cfg.future])}
    if cfg.stage != POSE_GENERATOR:
        parts['f_L'] = label_loss(net.labeler(inputs), ids[:, :t])
        parts['f_F'] = forecaster_loss(net, inputs, ids, cfg)
    return sum(parts.values()), {k: v.item() for k, v in parts.items()}


def validation_windows(sequences, scheme, cfg: TrainConfig):
    """World-frame validation windows [N, t + future, 17, 3] at a stride of 10, labels."""
    length = cfg.history + cfg.future
    windows = dataset.strided_windows(sequences, length, 10)
    ids = [scheme.label_sequence(s) for s in sequences]
    labels = np.stack([ids[w.sequence][w.start:w.start + length] for w in windows])
    return dataset.window_array(sequences, windows, length), labels


@torch.no_grad()
def validate(net: SymLabelNet, joints: np.ndarray, truth: np.ndarray, cfg: TrainConfig,
             scheme) -> dict:
    """
    End-to-end MPJPE (mm, world frame) at 1 s and over all frames, label scores.

    The forecast is the Predictor's (torch engine), as the node's would be. f_F's frame
    accuracy at 1 s and over the whole future beside repeating f_L's last label, and the
    recall and precision of the label changes it announces (``metrics.label_transitions``;
    NaN where there are none).
    """
    meta = {'history_frames': cfg.history, 'default_warmup': cfg.warmup,
            'label_names': scheme.label_names, 'label_scheme': scheme.state_dict()}
    forecast = Predictor(net, meta, engine='torch').forecast(joints[:, :cfg.history],
                                                             cfg.future, cfg.warmup)
    error = mpjpe(forecast.poses, joints[:, cfg.history:]) * 1000
    net.train()
    seen, ahead = forecast.observed_labels, forecast.labels
    true_seen, true_ahead = truth[:, :cfg.history], truth[:, cfg.history:]
    scores = label_forecast_scores(ahead, seen[:, -1], true_ahead, true_seen[:, -1], RATE_HZ)
    return {
        'mpjpe_1s_mm': float(error[:, -1].mean()),
        'mpjpe_mean_mm': float(error.mean()),
        'f_L_accuracy': float((seen == true_seen).mean()),
        'f_F_accuracy_1s': float((ahead[:, -1] == truth[:, -1]).mean()),
        'f_F_accuracy': scores['accuracy'],
        'repeat_last_accuracy': scores['repeat_last_accuracy'],
        'transition_recall': _number(scores['recall']),
        'transition_precision': _number(scores['precision']),
    }


def _number(value) -> float:
    return float('nan') if value is None else float(value)


class WeightAverage:
    """
    Exponential moving average of a network's weights (Polyak averaging).

    The average of the last few thousand steps sits nearer the middle of the minimum
    the optimiser wanders around than any single step. Its decay ramps up from 0 over
    the first steps (as in TensorFlow's ExponentialMovingAverage), so the random
    initial weights fade out quickly.
    """

    def __init__(self, net: SymLabelNet, decay: float, steps: int = 0, weights=None):
        self.decay, self.steps = decay, steps
        self.weights = weights or {k: v.detach().clone() for k, v in net.state_dict().items()}

    @torch.no_grad()
    def update(self, net: SymLabelNet):
        self.steps += 1
        share = 1.0 - min(self.decay, (1 + self.steps) / (10 + self.steps))
        for name, value in net.state_dict().items():
            self.weights[name].lerp_(value, share)

    def network(self, net: SymLabelNet) -> SymLabelNet:
        """Copy ``net`` with the averaged weights in place of its own."""
        averaged = SymLabelNet(net.cfg)
        averaged.load_state_dict(self.weights)
        return averaged

    def state(self) -> dict:
        """Return what a resume passes back to the constructor."""
        return {'steps': self.steps, 'weights': self.weights}


def trainable(net: SymLabelNet, cfg: TrainConfig) -> list:
    """Return the parameters the stage trains; a stage on a model file freezes the rest."""
    if cfg.stage == EVERY_NETWORK:
        return list(net.parameters())
    trained = net.forecaster if cfg.stage == LABEL_FORECASTER else net.generator
    for module in (net.labeler, net.forecaster, net.generator):
        module.requires_grad_(module is trained)
    return list(trained.parameters())


def make_optimizer(net, cfg: TrainConfig, epoch: int):
    if epoch < cfg.adam_epochs:
        return torch.optim.Adam(trainable(net, cfg), cfg.adam_lr)
    return torch.optim.SGD(trainable(net, cfg), cfg.sgd_lr, momentum=0.9)


def initial_model(cfg: TrainConfig, train_seqs):
    """
    Return the network, label scheme, training record and settings the run starts from.

    Stage 'all': a new network, a scheme made (fitted) on the training sequences, no
    record, ``cfg`` itself. Stages on a model file: network, scheme and record from the
    model file ``cfg.init``, and ``cfg`` with the file's sizes, label scheme and warm-up
    (so that the stage's record says what the file holds).
    """
    if cfg.stage == EVERY_NETWORK:
        scheme = label_schemes.LabelScheme.create(cfg.label_scheme, train_seqs,
                                                  k=cfg.clusters, seed=cfg.cluster_seed)
        return SymLabelNet(cfg.net_config(len(scheme.label_names))), scheme, None, cfg
    base = Predictor.load(cfg.init, engine='torch')
    if base.history_frames != cfg.history:
        raise SystemExit(f'{cfg.init} observes {base.history_frames} frames, the stage '
                         f'{cfg.history}: set history to {base.history_frames}')
    net = base.net.cfg
    if cfg.stage == LABEL_FORECASTER and not net.use_labels:
        raise SystemExit(f'{cfg.init} was trained without labels: its f_G ignores f_F')
    done = [s for s in base.training_info.get('stages', []) if s['stage'] == cfg.stage]
    if done:
        raise SystemExit(f'{cfg.init} already went through stage {cfg.stage} (from weights '
                         f'{done[-1]["init_weights_sha256"][:12]}): start from those weights')
    trained = base.training_info.get('config', {})
    if cfg.stage == POSE_GENERATOR:   # f_G learns here from the labels it will be fed
        base.net.cfg = net = replace(net, soft_labels=cfg.soft_labels and net.use_labels)
    record = {**base.training_info, 'init': str(cfg.init),
              'init_weights_sha256': base.meta['weights_sha256']}
    if cfg.generator_from:
        record['generator_from_weights_sha256'] = _graft(base.net, cfg)
    cfg = replace(cfg, tcn_channels=net.tcn_channels, forecaster_hidden=net.forecaster_hidden,
                  label_encoder_hidden=net.label_encoder_hidden,
                  pose_encoder_hidden=net.pose_encoder_hidden, use_labels=net.use_labels,
                  soft_labels=net.soft_labels,
                  warmup=base.default_warmup,
                  label_scheme=trained.get('label_scheme', cfg.label_scheme),
                  clusters=trained.get('clusters', cfg.clusters))
    return base.net.train(), base.label_scheme, record, cfg


def _check_labelled(scheme, sequences, root) -> None:
    """Refuse a scheme of frame-wise data set labels (h36m11) where a sequence has none."""
    if scheme.name != 'h36m11':
        return
    unlabelled = list(dict.fromkeys(s.name for s in sequences if s.labels is None))
    if unlabelled:
        raise SystemExit(f"label scheme h36m11 needs the authors' label files below {root} "
                         f'({dataset.H36M_LABEL_PREFIX}S1_walking_1.txt for S1/walking_1); '
                         f'none for {", ".join(unlabelled[:3])}'
                         + (f' and {len(unlabelled) - 3} more' if len(unlabelled) > 3 else ''))


def _graft(net: SymLabelNet, cfg: TrainConfig) -> str:
    """Graft the f_G of the model file ``generator_from`` into ``net``; its weights' hash."""
    source = Predictor.load(cfg.generator_from, engine='torch')
    try:
        net.generator.graft(source.net.generator)
    except ValueError as error:
        raise SystemExit(f'cannot start f_G from {cfg.generator_from}: {error}')
    return source.meta['weights_sha256']


def train(cfg: TrainConfig, resume: bool = False) -> dict:
    """Run the whole schedule; returns the final validation metrics."""
    cfg.check()
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.threads)
    rng = np.random.default_rng(cfg.seed)
    started = time.time()
    train_seqs = dataset.load(cfg.data, 'train')
    val_seqs = dataset.load(cfg.data, 'validation')
    if cfg.train_on_validation:
        train_seqs = train_seqs + val_seqs
    net, scheme, base, cfg = initial_model(cfg, train_seqs)
    _check_labelled(scheme, train_seqs + val_seqs, cfg.data)
    sampler = WindowSampler(train_seqs, scheme, cfg, rng)
    val_joints, val_labels = validation_windows(val_seqs, scheme, cfg)
    epoch, history, best = 0, [], None
    optimizer = make_optimizer(net, cfg, 0)
    average = WeightAverage(net, cfg.weight_average_decay) if cfg.weight_average_decay else None
    checkpoint = Path(cfg.checkpoint)
    if resume and checkpoint.exists():
        state = torch.load(checkpoint, weights_only=False)
        net.load_state_dict(state['net'])
        epoch, history, best = state['epoch'], state['history'], state['best']
        if average and state.get('average'):  # else the average starts here
            average = WeightAverage(net, cfg.weight_average_decay, **state['average'])
        optimizer = make_optimizer(net, cfg, epoch)
        if state['phase'] == ('adam' if epoch < cfg.adam_epochs else 'sgd'):
            optimizer.load_state_dict(state['optimizer'])
        rng = np.random.default_rng([cfg.seed, epoch])
        sampler.rng = rng
        print(f'resumed from {checkpoint} at epoch {epoch}', flush=True)
    print(f'{len(sampler.clips)} training clips, {sum(sampler.counts)} windows, '
          f'{len(val_joints)} validation windows, labels {scheme.label_names}'
          + (f'; stage {cfg.stage} from {cfg.init}' if base else ''), flush=True)
    params = trainable(net, cfg)   # once: it also freezes what the stage does not train
    while epoch < cfg.epochs:
        if epoch == cfg.adam_epochs:
            optimizer = make_optimizer(net, cfg, epoch)
        sums = {}
        epoch_start = time.time()
        for _ in range(cfg.steps_per_epoch):
            loss, parts = training_loss(net, *sampler.batch(), cfg)
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(params, 1.0)
            optimizer.step()
            if average:
                average.update(net)
            for k, v in parts.items():
                sums[k] = sums.get(k, 0.0) + v / cfg.steps_per_epoch
        epoch += 1
        kept = average.network(net) if average else net
        metrics = validate(kept, val_joints, val_labels, cfg, scheme)
        # The last step's weights too, to see what the average is worth.
        last_step = validate(net, val_joints, val_labels, cfg, scheme) if average else {}
        history.append({'epoch': epoch, **sums, **metrics,
                        **{f'last_step_{k}': v for k, v in last_step.items()},
                        'seconds': time.time() - epoch_start})
        phase = 'adam' if epoch <= cfg.adam_epochs else 'sgd'
        print(f'epoch {epoch}/{cfg.epochs} {phase} '
              + ' '.join(f'{k} {v:.4f}' for k, v in sums.items())
              + f' | val 1s {metrics["mpjpe_1s_mm"]:.1f} mm mean {metrics["mpjpe_mean_mm"]:.1f}'
              f' mm f_L {metrics["f_L_accuracy"]:.2f} f_F@1s {metrics["f_F_accuracy_1s"]:.2f}'
              f' f_F {metrics["f_F_accuracy"]:.3f} (repeat {metrics["repeat_last_accuracy"]:.3f})'
              f' changes recall {metrics["transition_recall"]:.2f} precision '
              f'{metrics["transition_precision"]:.2f}'
              + (f' (last step: mean {last_step["mpjpe_mean_mm"]:.1f} mm)' if last_step else '')
              + f' | {time.time() - epoch_start:.0f} s/epoch, {time.time() - started:.0f} s',
              flush=True)
        if (best is None or cfg.train_on_validation or cfg.stage != EVERY_NETWORK
                or metrics['mpjpe_mean_mm'] < best['metrics']['mpjpe_mean_mm']):
            best = {'epoch': epoch, 'metrics': metrics,
                    'net': {k: v.clone() for k, v in kept.state_dict().items()}}
            # A run cut short still leaves its best model behind.
            save_model(cfg.output, kept, scheme, cfg.history, cfg.warmup,
                       _run_info(cfg, best, history, base))
        checkpoint.parent.mkdir(parents=True, exist_ok=True)
        torch.save({'net': net.state_dict(), 'optimizer': optimizer.state_dict(),
                    'average': average.state() if average else None,
                    'epoch': epoch, 'phase': phase, 'history': history, 'best': best},
                   checkpoint)
    net.load_state_dict(best['net'])
    save_model(cfg.output, net, scheme, cfg.history, cfg.warmup,
               _run_info(cfg, best, history, base))
    print(f'saved {cfg.output} (best epoch {best["epoch"]}: {best["metrics"]})', flush=True)
    return best['metrics']


def _run_info(cfg: TrainConfig, best: dict, history: list, base: Optional[dict] = None) -> dict:
    """
    Describe the training run for the model file.

    A stage on top of a model file keeps that file's record (what trained f_L and f_G)
    and appends its own to ``stages``.
    """
    info = {'config': asdict(cfg), 'best_epoch': best['epoch'],
            'validation': best['metrics'], 'history': history,
            'wall_time_s': sum(h['seconds'] for h in history)}
    if base is None:
        return info
    own = ('init', 'init_weights_sha256', 'generator_from_weights_sha256')
    stage = {'stage': cfg.stage, **{k: base[k] for k in own if k in base}, **info}
    record = {k: v for k, v in base.items() if k not in own}
    return {**record, 'stages': list(record.get('stages', [])) + [stage]}


def load_config(path: Optional[str], overrides: dict) -> TrainConfig:
    """Defaults, then the YAML file, then command-line flags."""
    values = {}
    if path:
        import yaml
        values.update(yaml.safe_load(Path(path).read_text()) or {})
    values.update({k: v for k, v in overrides.items() if v is not None})
    known = {f.name for f in fields(TrainConfig)}
    unknown = set(values) - known
    if unknown:
        raise SystemExit(f'unknown training settings: {", ".join(sorted(unknown))}')
    return TrainConfig(**values)


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog='symlabel_train', description='Train the symbolic-label forecaster. Every '
        'setting comes from TrainConfig, then the --config YAML file, then these flags '
        "(the defaults shown are TrainConfig's; config/train.yaml sets the bundled ones).")
    parser.add_argument('--config', help='YAML file of TrainConfig fields')
    parser.add_argument('--resume', action='store_true', help='continue from checkpoint')
    for f in fields(TrainConfig):
        flag = f'--{f.name.replace("_", "-")}'
        default = f.default_factory() if f.default is MISSING else f.default
        help_text = f'(default: {default})'
        if f.name in ('speeds', 'body_scale_range'):
            parser.add_argument(flag, dest=f.name, type=float, nargs='+', help=help_text)
        elif f.type is bool or f.type == 'bool':
            parser.add_argument(flag, dest=f.name, help=help_text,
                                type=lambda s: s.lower() in ('1', 'true', 'yes'))
        else:
            kind = {'int': int, 'float': float, 'str': str}.get(
                f.type if isinstance(f.type, str) else f.type.__name__, str)
            parser.add_argument(flag, dest=f.name, type=kind, help=help_text)
    args = vars(parser.parse_args(argv))
    config, resume = args.pop('config'), args.pop('resume')
    cfg = load_config(config, args)
    print(json.dumps(asdict(cfg)), flush=True)
    train(cfg, resume)


if __name__ == '__main__':
    main()
