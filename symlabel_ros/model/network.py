# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The networks of the symbolic-label method (Tanke, Weber, Gall).

f_L labels observed frames (a dilated causal TCN), f_F forecasts future labels (GRU
encoder-decoder), and f_G generates future poses (a GRU whose initial state comes from
e_L over past + future labels and e_P over past poses), starting w frames early.

Poses are flattened [B, frames, 51] vectors in metres in the model frame. f_G predicts
per-frame displacements, which keeps long forecasts smooth and eases learning.

The free-running loops of d_F and f_G run as ``torch.gru_cell`` steps on the ``nn.GRU``
weights: the same arithmetic as calling the GRU one step at a time, without its per-call
overhead; training runs them with autograd. CPU inference runs a numpy copy of the
trained weights (``symlabel_ros.engines``).
"""

from dataclasses import asdict, dataclass

import torch
from torch import nn
import torch.nn.functional as F

POSE_DIM = 17 * 3
# Per-frame displacements are about 2 cm at walking speed: scale them to the poses' range.
VELOCITY_SCALE = 10.0


def with_velocity(poses: torch.Tensor, before: torch.Tensor = None) -> torch.Tensor:
    """
    Concatenate poses [B, n, 51] with their scaled per-frame displacements.

    ``before`` is the pose preceding the first one; without it the first displacement
    is zero.
    """
    previous = poses[:, :1] if before is None else before
    shifted = torch.cat([previous, poses[:, :-1]], 1)
    return torch.cat([poses, VELOCITY_SCALE * (poses - shifted)], -1)


def decode_labels(state: torch.Tensor, label: torch.Tensor, eye: torch.Tensor,
                  w_ih: torch.Tensor, w_hh: torch.Tensor, b_ih: torch.Tensor,
                  b_hh: torch.Tensor, w_out: torch.Tensor, b_out: torch.Tensor,
                  steps: int) -> torch.Tensor:
    """
    Run d_F free: future label logits [B, steps, L] from the encoder state [B, h].

    Each step feeds back the one-hot argmax of the previous one (``eye`` is the L x L
    identity), starting from ``label`` [B], the last observed label. The step is the
    arithmetic of a one-layer ``nn.GRU`` on its own weights (``torch.gru_cell``).
    """
    logits = []
    for _ in range(steps):
        state = torch.gru_cell(eye[label], state, w_ih, w_hh, b_ih, b_hh)
        step = F.linear(state, w_out, b_out)
        logits.append(step)
        label = step.argmax(-1)
    if steps == 0:
        return state.new_zeros(state.shape[0], 0, b_out.shape[0])
    return torch.stack(logits, 1)


def generate_poses(state: torch.Tensor, prev: torch.Tensor, before: torch.Tensor,
                   labels: torch.Tensor, w_ih: torch.Tensor, w_hh: torch.Tensor,
                   b_ih: torch.Tensor, b_hh: torch.Tensor, w_out: torch.Tensor,
                   b_out: torch.Tensor, steps: int) -> torch.Tensor:
    """
    Run f_G free: ``steps`` poses [B, steps, 51] after ``prev`` [B, 51].

    ``before`` is the pose preceding ``prev``, ``labels`` [B, steps, L or 0] the label
    of each generated frame. Each step takes the previous output, its scaled
    displacement and the label, and adds the head's displacement to the previous pose.
    """
    outputs = []
    for k in range(steps):
        inputs = torch.cat([prev, VELOCITY_SCALE * (prev - before), labels[:, k]], -1)
        state = torch.gru_cell(inputs, state, w_ih, w_hh, b_ih, b_hh)
        before = prev
        prev = prev + F.linear(state, w_out, b_out)
        outputs.append(prev)
    if steps == 0:
        return prev.new_zeros(prev.shape[0], 0, prev.shape[-1])
    return torch.stack(outputs, 1)


@dataclass
class NetConfig:
    """Sizes of the networks; the paper's are 256 / 512 / 256 / 512."""

    num_labels: int
    tcn_channels: int = 64
    tcn_layers: int = 5
    forecaster_hidden: int = 128
    label_encoder_hidden: int = 64
    pose_encoder_hidden: int = 256
    use_labels: bool = True
    # f_G (e_L and its cell) fed the label distributions, the softmax of f_L's and f_F's
    # logits, instead of their one-hot argmax (the paper's); f_F's decoder still feeds
    # back its own argmax. A distribution says how sure the labels are.
    soft_labels: bool = False

    def to_dict(self) -> dict:
        return asdict(self)


class PoseLabeler(nn.Module):
    """f_L: causal TCN, kernel 3, dilations 1, 2, 4, ... -> per-frame label logits."""

    def __init__(self, cfg: NetConfig):
        super().__init__()
        width = cfg.tcn_channels
        self.match = nn.Conv1d(POSE_DIM, width, 1)
        self.layers = nn.ModuleList(
            nn.Conv1d(POSE_DIM if i == 0 else width, width, 3, dilation=2 ** i)
            for i in range(cfg.tcn_layers))
        self.head = nn.Conv1d(width, cfg.num_labels, 1)

    def forward(self, poses: torch.Tensor) -> torch.Tensor:
        """Poses [B, t, 51] -> logits [B, t, L]; frame k sees frames <= k only."""
        x = poses.transpose(1, 2)
        for i, conv in enumerate(self.layers):
            residual = self.match(x) if i == 0 else x
            x = torch.relu(conv(F.pad(x, (2 * conv.dilation[0], 0)))) + residual
        return self.head(x).transpose(1, 2)


class LabelForecaster(nn.Module):
    """f_F: GRU encoder over poses + labels, GRU decoder emitting future label logits."""

    def __init__(self, cfg: NetConfig):
        super().__init__()
        self.encoder = nn.GRU(2 * POSE_DIM + cfg.num_labels, cfg.forecaster_hidden,
                              batch_first=True)
        self.decoder = nn.GRU(cfg.num_labels, cfg.forecaster_hidden, batch_first=True)
        self.head = nn.Linear(cfg.forecaster_hidden, cfg.num_labels)

    def encode(self, poses, labels_onehot):
        _, state = self.encoder(torch.cat([with_velocity(poses), labels_onehot], -1))
        return state

    def forward_teacher(self, poses, past_onehot, future_onehot):
        """Training: decoder inputs are the ground-truth previous labels."""
        state = self.encode(poses, past_onehot)
        inputs = torch.cat([past_onehot[:, -1:], future_onehot[:, :-1]], 1)
        out, _ = self.decoder(inputs, state)
        return self.head(out)

    def forward_sampled(self, poses, past_onehot, future_labels, free, sample=False):
        """
        Training with scheduled sampling: future label logits [B, steps, L].

        Windows where ``free`` [B] (bool) is set run the decoder as at inference, fed the
        argmax of its own previous step (``sample``: a label drawn from its softmax); the
        others are fed the true previous label ``future_labels`` [B, steps] (ids), as in
        ``forward_teacher``. The fed label passes no gradient; the state does.
        """
        state = self.encode(poses, past_onehot)[0]
        eye = torch.eye(past_onehot.shape[-1], dtype=past_onehot.dtype,
                        device=past_onehot.device)
        weights = _gru_weights(self.decoder)
        label = past_onehot[:, -1].argmax(-1)
        logits = []
        for k in range(future_labels.shape[1]):
            state = torch.gru_cell(eye[label], state, *weights)
            step = self.head(state)
            logits.append(step)
            own = (torch.multinomial(step.detach().softmax(-1), 1)[:, 0] if sample
                   else step.detach().argmax(-1))
            label = torch.where(free, own, future_labels[:, k])
        return torch.stack(logits, 1)

    def forecast(self, poses, past_onehot, steps: int):
        """Inference: each step feeds back the argmax of the previous one."""
        state = self.encode(poses, past_onehot)
        eye = torch.eye(past_onehot.shape[-1], dtype=past_onehot.dtype,
                        device=past_onehot.device)
        return decode_labels(state[0], past_onehot[:, -1].argmax(-1), eye,
                             *_gru_weights(self.decoder), self.head.weight, self.head.bias,
                             steps)


class PoseGenerator(nn.Module):
    """e_L, e_P and f_G: future poses from past poses and past + future labels."""

    def __init__(self, cfg: NetConfig):
        super().__init__()
        self.use_labels = cfg.use_labels
        label_dim = cfg.num_labels if cfg.use_labels else 0
        hidden = cfg.pose_encoder_hidden
        if cfg.use_labels:
            self.label_encoder = nn.GRU(cfg.num_labels, cfg.label_encoder_hidden,
                                        batch_first=True)
            hidden += cfg.label_encoder_hidden
        self.pose_encoder = nn.GRU(2 * POSE_DIM, cfg.pose_encoder_hidden, batch_first=True)
        self.cell = nn.GRU(2 * POSE_DIM + label_dim, hidden, batch_first=True)
        self.head = nn.Linear(hidden, POSE_DIM)
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)

    @torch.no_grad()
    def graft(self, source: 'PoseGenerator') -> None:
        """
        Take the pose part of f_G from ``source``, a generator without labels.

        e_P, the pose rows of the cell and the head become ``source``'s; what the labels
        add (their cell inputs, the e_L part of the state) is wired in at zero, so this
        generator forecasts exactly as ``source`` until training gives the labels a
        say. e_L and the cell rows of its state keep their weights.
        """
        if not self.use_labels or source.use_labels:
            raise ValueError('graft takes the pose part of a generator without labels '
                             'into one with labels')
        pose = source.pose_encoder.hidden_size
        if self.pose_encoder.hidden_size != pose:
            raise ValueError(f'pose encoders of {self.pose_encoder.hidden_size} and {pose} '
                             'units')
        self.pose_encoder.load_state_dict(source.pose_encoder.state_dict())
        label, width = self.label_encoder.hidden_size, self.cell.hidden_size
        for gate in range(3):   # r, z, n: the pose units follow the source's arithmetic
            rows = slice(gate * width + label, (gate + 1) * width)
            theirs = slice(gate * pose, (gate + 1) * pose)
            self.cell.weight_ih_l0[rows] = 0.0
            self.cell.weight_ih_l0[rows, :2 * POSE_DIM] = source.cell.weight_ih_l0[theirs]
            self.cell.weight_hh_l0[rows] = 0.0
            self.cell.weight_hh_l0[rows, label:] = source.cell.weight_hh_l0[theirs]
            self.cell.bias_ih_l0[rows] = source.cell.bias_ih_l0[theirs]
            self.cell.bias_hh_l0[rows] = source.cell.bias_hh_l0[theirs]
        self.head.weight[:] = 0.0
        self.head.weight[:, label:] = source.head.weight
        self.head.bias[:] = source.head.bias

    def initial_state(self, poses, labels_onehot):
        """Return p = [v_L, v_P]; labels_onehot covers observed and future frames."""
        _, v_p = self.pose_encoder(with_velocity(poses))
        if not self.use_labels:
            return v_p
        _, v_l = self.label_encoder(labels_onehot)
        return torch.cat([v_l, v_p], -1)

    def _inputs(self, poses, before, labels):
        """Step inputs: pose, its displacement from ``before`` and (maybe) the label."""
        moving = with_velocity(poses, before)
        return torch.cat([moving, labels], -1) if self.use_labels else moving

    def forward(self, poses, labels_onehot, future: int, warmup: int):
        """
        Generate [B, warmup + future, 51]: w re-estimated frames, then the forecast.

        poses: observed [B, t, 51]; labels_onehot: [B, t + future, L], the label of
        each generated frame. Warm-up steps take observed poses as input; forecast
        steps take the previous output.
        """
        state = self.initial_state(poses, labels_onehot)
        return self.generate(poses, labels_onehot, state, future, warmup)

    def generate(self, poses, labels_onehot, state, future: int, warmup: int,
                 keep_warmup: bool = True):
        """Run f_G from the initial state; without ``keep_warmup`` return the forecast only."""
        t = poses.shape[1]
        outputs = []
        if warmup > 0:
            prev = poses[:, t - warmup - 1:t - 1]
            before = poses[:, t - warmup - 2:t - warmup - 1] if t - warmup >= 2 else None
            inputs = self._inputs(prev, before, labels_onehot[:, t - warmup:t])
            out, state = self.cell(inputs, state)
            if keep_warmup:
                outputs.append(prev + self.head(out))
        labels = labels_onehot[:, t:t + future]
        if not self.use_labels:
            labels = labels[..., :0]
        outputs.append(generate_poses(
            state[0], poses[:, t - 1], poses[:, t - 2], labels, *_gru_weights(self.cell),
            self.head.weight, self.head.bias, future))
        return torch.cat(outputs, 1) if len(outputs) > 1 else outputs[0]


class SymLabelNet(nn.Module):
    """The whole method: f_L, f_F and the pose generator."""

    def __init__(self, cfg: NetConfig):
        super().__init__()
        self.cfg = cfg
        self.labeler = PoseLabeler(cfg)
        self.forecaster = LabelForecaster(cfg)
        self.generator = PoseGenerator(cfg)

    def onehot(self, labels: torch.Tensor) -> torch.Tensor:
        return F.one_hot(labels, self.cfg.num_labels).float()

    def label_inputs(self, logits: torch.Tensor) -> torch.Tensor:
        """f_G's label inputs from label logits [..., L]: distributions or one-hot argmax."""
        return logits.softmax(-1) if self.cfg.soft_labels else self.onehot(logits.argmax(-1))

    @torch.inference_mode()
    def forecast(self, poses: torch.Tensor, future: int, warmup: int,
                 future_labels: torch.Tensor = None):
        """
        Forecast end to end: f_L's and f_F's labels feed f_G (``label_inputs``).

        Returns (poses [B, future, 51], observed label logits [B, t, L],
        future label logits [B, future, L]). Validation and GPU inference run this;
        CPU inference runs the same arithmetic in numpy (``engines.numpy_net.NumpyNet``).
        ``future_labels`` [B, future] (ids) replace f_F's forecast: the labels oracle,
        f_G told what the person then did (their logits: 0 for the label, -1e9 others).
        """
        observed_logits = self.labeler(poses)
        if future_labels is None:
            future_logits = self.forecaster.forecast(
                poses, self.onehot(observed_logits.argmax(-1)), future)
        else:
            future_logits = (self.onehot(future_labels) - 1.0) * 1e9
        labels = self.label_inputs(torch.cat([observed_logits, future_logits], 1))
        generator = self.generator
        state = generator.initial_state(poses, labels)
        return (generator.generate(poses, labels, state, future, warmup, keep_warmup=False),
                observed_logits, future_logits)


def _gru_weights(gru: nn.GRU):
    return (gru.weight_ih_l0, gru.weight_hh_l0, gru.bias_ih_l0, gru.bias_hh_l0)


def pose_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Eq. 10: mean over frames and joints of the per-joint Euclidean distance."""
    diff = (pred - target).reshape(pred.shape[:-1] + (-1, 3))
    return diff.norm(dim=-1).mean()


def label_loss(logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """Frame-wise cross entropy."""
    return F.cross_entropy(logits.reshape(-1, logits.shape[-1]), labels.reshape(-1))
