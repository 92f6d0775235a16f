# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Training of the symbolic-label forecaster (``symlabel_train``).

Adam then SGD, as in the paper; ground-truth one-hot labels are fed to f_F and f_G;
left/right mirroring and time scaling multiply the little CMU data there is, and random
bodies, joint placements, tilts, tracker noise and idle people (``augment``) stand in
for the people and trackers CMU does not hold. Progress goes to stdout, a checkpoint is
written every epoch, and ``--resume`` picks it up.
"""

import argparse
from dataclasses import asdict, dataclass, field, fields, MISSING
import json
from pathlib import Path
import time
from typing import List, Optional

import numpy as np
import torch

from symlabel_ros import augment, dataset, labels as label_schemes, skeleton
from symlabel_ros.body import forecast_to_world, PersonFrame
from symlabel_ros.network import label_loss, NetConfig, pose_loss, SymLabelNet
from symlabel_ros.predictor import save_model
from symlabel_ros.resample import RATE_HZ, resample


@dataclass
class TrainConfig:
    """Everything a training run depends on; a YAML file or flags override it."""

    data: str = dataset.DEFAULT_CMU_ROOT
    output: str = 'symlabel_ros/models/default.pt'
    checkpoint: str = 'checkpoints/last.pt'
    label_scheme: str = 'kinematic'
    clusters: int = 8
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
    seed: int = 0
    threads: int = 2
    tcn_channels: int = 64
    forecaster_hidden: int = 128
    label_encoder_hidden: int = 64
    pose_encoder_hidden: int = 256

    @property
    def epochs(self) -> int:
        return self.adam_epochs + self.sgd_epochs

    def net_config(self, num_labels: int) -> NetConfig:
        return NetConfig(num_labels, self.tcn_channels, 5, self.forecaster_hidden,
                         self.label_encoder_hidden, self.pose_encoder_hidden,
                         self.use_labels)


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
        self.length = cfg.history + cfg.future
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
        Network inputs [B, t, 51], targets [B, t + future, 51] and labels [B, t + future].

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
        frame.rigid.yaw += np.where(any_heading, self.rng.uniform(-np.pi, np.pi, len(picks)),
                                    jitter)
        inputs = frame.to_model(noisy[:, :t]).reshape(len(picks), t, -1)
        targets = frame.to_model(clean).reshape(len(picks), self.length, -1)
        return (torch.from_numpy(inputs.astype(np.float32)),
                torch.from_numpy(targets.astype(np.float32)), torch.from_numpy(ids).long())


def generator_labels(net: SymLabelNet, inputs, ids, cfg: TrainConfig) -> torch.Tensor:
    """Labels fed to f_G: ground truth, or for a share of windows the network's own."""
    if cfg.predicted_label_share <= 0.0:
        return ids
    with torch.no_grad():
        observed = net.labeler(inputs).argmax(-1)
        future = net.forecaster.forecast(inputs, net.onehot(observed), cfg.future)
        predicted = torch.cat([observed, future.argmax(-1)], 1)
    chosen = torch.rand(len(ids), 1) < cfg.predicted_label_share
    return torch.where(chosen, predicted, ids)


def training_loss(net: SymLabelNet, inputs, targets, ids, cfg: TrainConfig):
    """
    Sum of the three losses; f_F and f_G are fed one-hot labels (generator_labels).

    ``inputs`` are the observed frames as the network sees them (noisy), ``targets``
    the clean frames it should re-estimate (warm-up) and forecast.
    """
    t, w = cfg.history, cfg.warmup
    onehot = net.onehot(ids)
    fed = generator_labels(net, inputs, ids, cfg)
    generated = net.generator(inputs, onehot if fed is ids else net.onehot(fed),
                              cfg.future, w)
    parts = {
        'pose': pose_loss(generated, targets[:, t - w:]),
        'f_L': label_loss(net.labeler(inputs), ids[:, :t]),
        'f_F': label_loss(net.forecaster.forward_teacher(inputs, onehot[:, :t],
                                                         onehot[:, t:]), ids[:, t:]),
    }
    return sum(parts.values()), {k: v.item() for k, v in parts.items()}


def validation_windows(sequences, scheme, cfg: TrainConfig):
    """World-frame validation windows [N, t + future, 17, 3] at a stride of 10, labels."""
    length = cfg.history + cfg.future
    windows = dataset.strided_windows(sequences, length, 10)
    ids = [scheme.label_sequence(s) for s in sequences]
    labels = np.stack([ids[w.sequence][w.start:w.start + length] for w in windows])
    return dataset.window_array(sequences, windows, length), labels


@torch.no_grad()
def validate(net: SymLabelNet, joints: np.ndarray, truth: np.ndarray,
             cfg: TrainConfig) -> dict:
    """End-to-end MPJPE (mm, world frame) at 1 s and over all frames, label accuracy."""
    net.eval()
    observed = joints[:, :cfg.history]
    frame, local = PersonFrame.observe(observed)
    poses = torch.from_numpy(local.reshape(len(joints), cfg.history, -1).astype(np.float32))
    pred, observed_logits, future_logits = net.forecast(poses, cfg.future, cfg.warmup)
    world = forecast_to_world(frame, observed, local, pred.numpy().astype(float).reshape(
        len(joints), cfg.future, 17, 3))
    error = np.linalg.norm(world - joints[:, cfg.history:], axis=-1).mean(-1) * 1000
    net.train()
    return {
        'mpjpe_1s_mm': float(error[:, -1].mean()),
        'mpjpe_mean_mm': float(error.mean()),
        'f_L_accuracy': float((observed_logits.argmax(-1).numpy()
                               == truth[:, :cfg.history]).mean()),
        'f_F_accuracy_1s': float((future_logits.argmax(-1).numpy()[:, -1]
                                  == truth[:, -1]).mean()),
    }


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


def make_optimizer(net, cfg: TrainConfig, epoch: int):
    if epoch < cfg.adam_epochs:
        return torch.optim.Adam(net.parameters(), cfg.adam_lr)
    return torch.optim.SGD(net.parameters(), cfg.sgd_lr, momentum=0.9)


def train(cfg: TrainConfig, resume: bool = False) -> dict:
    """Run the whole schedule; returns the final validation metrics."""
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.threads)
    rng = np.random.default_rng(cfg.seed)
    started = time.time()
    train_seqs = dataset.load_cmu(cfg.data, 'train')
    val_seqs = dataset.load_cmu(cfg.data, 'validation')
    if cfg.train_on_validation:
        train_seqs = train_seqs + val_seqs
    scheme = label_schemes.LabelScheme.create(cfg.label_scheme, train_seqs,
                                              k=cfg.clusters, seed=cfg.seed)
    sampler = WindowSampler(train_seqs, scheme, cfg, rng)
    val_joints, val_labels = validation_windows(val_seqs, scheme, cfg)
    net = SymLabelNet(cfg.net_config(len(scheme.label_names)))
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
          f'{len(val_joints)} validation windows, labels {scheme.label_names}', flush=True)
    while epoch < cfg.epochs:
        if epoch == cfg.adam_epochs:
            optimizer = make_optimizer(net, cfg, epoch)
        sums = {}
        epoch_start = time.time()
        for _ in range(cfg.steps_per_epoch):
            loss, parts = training_loss(net, *sampler.batch(), cfg)
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
            optimizer.step()
            if average:
                average.update(net)
            for k, v in parts.items():
                sums[k] = sums.get(k, 0.0) + v / cfg.steps_per_epoch
        epoch += 1
        kept = average.network(net) if average else net
        metrics = validate(kept, val_joints, val_labels, cfg)
        # The last step's weights too, to see what the average is worth.
        last_step = validate(net, val_joints, val_labels, cfg) if average else {}
        history.append({'epoch': epoch, **sums, **metrics,
                        **{f'last_step_{k}': v for k, v in last_step.items()},
                        'seconds': time.time() - epoch_start})
        phase = 'adam' if epoch <= cfg.adam_epochs else 'sgd'
        print(f'epoch {epoch}/{cfg.epochs} {phase} '
              + ' '.join(f'{k} {v:.4f}' for k, v in sums.items())
              + f' | val 1s {metrics["mpjpe_1s_mm"]:.1f} mm mean {metrics["mpjpe_mean_mm"]:.1f}'
              f' mm f_L {metrics["f_L_accuracy"]:.2f} f_F@1s {metrics["f_F_accuracy_1s"]:.2f}'
              + (f' (last step: mean {last_step["mpjpe_mean_mm"]:.1f} mm)' if last_step else '')
              + f' | {time.time() - epoch_start:.0f} s/epoch, {time.time() - started:.0f} s',
              flush=True)
        if (best is None or cfg.train_on_validation
                or metrics['mpjpe_mean_mm'] < best['metrics']['mpjpe_mean_mm']):
            best = {'epoch': epoch, 'metrics': metrics,
                    'net': {k: v.clone() for k, v in kept.state_dict().items()}}
            # A run cut short still leaves its best model behind.
            save_model(cfg.output, kept, scheme, cfg.history, cfg.warmup,
                       _run_info(cfg, best, history))
        checkpoint.parent.mkdir(parents=True, exist_ok=True)
        torch.save({'net': net.state_dict(), 'optimizer': optimizer.state_dict(),
                    'average': average.state() if average else None,
                    'epoch': epoch, 'phase': phase, 'history': history, 'best': best},
                   checkpoint)
    net.load_state_dict(best['net'])
    save_model(cfg.output, net, scheme, cfg.history, cfg.warmup,
               _run_info(cfg, best, history))
    print(f'saved {cfg.output} (best epoch {best["epoch"]}: {best["metrics"]})', flush=True)
    return best['metrics']


def _run_info(cfg: TrainConfig, best: dict, history: list) -> dict:
    """Describe the training run for the model file."""
    return {'config': asdict(cfg), 'best_epoch': best['epoch'],
            'validation': best['metrics'], 'history': history,
            'wall_time_s': sum(h['seconds'] for h in history)}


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
