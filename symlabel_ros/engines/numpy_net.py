# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
CPU inference of a trained SymLabelNet in numpy: the same forecast, several times faster.

A forecast is about 300 sequential GRU steps on small matrices (1 to 8 persons). Each
torch op costs several microseconds of dispatch, which made up most of the time, and
torch's matrix-vector products are slower than numpy's on this class of CPU. Here every
step is a handful of numpy calls on float32 arrays, with the input projections of the
encoders computed for all frames at once.

The sequential loops run compiled (gru_loops.c) where setup.py built it, and in numpy
otherwise; both do the same float32 math.

``NumpyNet(net)`` copies the weights of a ``network.SymLabelNet``; training and GPU
inference keep using the torch modules, whose forecast this one matches to float32
rounding (test_reference). A NumpyNet holds numpy arrays only: this module imports
torch only to copy weights, so that a process that unpickles one stays light
(``engines.process``).
"""

from typing import List, NamedTuple, Optional, Sequence, TYPE_CHECKING

import numpy as np

from symlabel_ros.engines import gru_loops

if TYPE_CHECKING:
    from torch import nn

    from symlabel_ros.model.network import SymLabelNet


def _array(tensor) -> np.ndarray:
    return tensor.detach().cpu().numpy().astype(np.float32)


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * np.tanh(0.5 * x) + 0.5  # one ufunc call fewer than 1 / (1 + exp(-x))


COMPILED_LOOPS = gru_loops.load()


class Gru(NamedTuple):
    """One nn.GRU layer: input weights [in, 3h] and bias, hidden weights [h, 3h] and bias."""

    w_in: np.ndarray
    b_in: np.ndarray
    w_hidden: np.ndarray
    b_hidden: np.ndarray

    @classmethod
    def of(cls, gru: 'nn.GRU') -> 'Gru':
        return cls(_array(gru.weight_ih_l0).T.copy(), _array(gru.bias_ih_l0),
                   _array(gru.weight_hh_l0).T.copy(), _array(gru.bias_hh_l0))

    def project(self, inputs: np.ndarray) -> np.ndarray:
        """Input gates of every frame at once: [..., in] -> [..., 3h]."""
        return inputs @ self.w_in + self.b_in

    def step(self, gates_in: np.ndarray, state: np.ndarray) -> np.ndarray:
        """nn.GRU's update (gates r, z, n) from projected inputs [B, 3h] and state [B, h]."""
        h = state.shape[-1]
        gates_hidden = state @ self.w_hidden + self.b_hidden
        rz = _sigmoid(gates_in[:, :2 * h] + gates_hidden[:, :2 * h])
        new = np.tanh(gates_in[:, 2 * h:] + rz[:, :h] * gates_hidden[:, 2 * h:])
        return new + rz[:, h:] * (state - new)

    def run(self, gates_in: np.ndarray, state: np.ndarray) -> np.ndarray:
        """Run over projected inputs [B, T, 3h] from ``state`` [B, h]; the final state."""
        for k in range(gates_in.shape[1]):
            state = self.step(gates_in[:, k], state)
        return state

    def zeros(self, batch: int) -> np.ndarray:
        return np.zeros((batch, self.w_hidden.shape[0]), np.float32)


class NumpyLoops:
    """
    The three sequential loops of a forecast in numpy, with gru_loops.GruLoops' interface.

    They run where the compiled loops were not built (or do not take the sizes), and are
    the compiled loops' reference.
    """

    @staticmethod
    def run(gates_in: np.ndarray, w_hidden: np.ndarray, b_hidden: np.ndarray,
            state: np.ndarray) -> np.ndarray:
        """Run a GRU over projected inputs [B, T, 3h] from state [B, h]; the final state."""
        return Gru(None, None, w_hidden, b_hidden).run(gates_in, state)

    @staticmethod
    def decode_labels(table: np.ndarray, w_hidden: np.ndarray, b_hidden: np.ndarray,
                      head_w: np.ndarray, head_b: np.ndarray, state: np.ndarray,
                      logits: np.ndarray) -> np.ndarray:
        """
        Fill logits[:, 1:], each step fed the previous argmax's input gates (table [L, 3h]).

        The head [h_head, L] reads the first h_head state values; returns the final state.
        """
        gru, width = Gru(None, None, w_hidden, b_hidden), head_w.shape[0]
        for k in range(1, logits.shape[1]):
            state = gru.step(table[logits[:, k - 1].argmax(-1)], state)
            logits[:, k] = state[:, :width] @ head_w + head_b
        return state

    @staticmethod
    def generate(w_hidden: np.ndarray, b_hidden: np.ndarray, w_pose: np.ndarray,
                 w_move: np.ndarray, label_gates: np.ndarray, head_w: np.ndarray,
                 head_b: np.ndarray, prev: np.ndarray, before: np.ndarray,
                 state: np.ndarray) -> np.ndarray:
        """f_G free-running: poses [B, steps, dim], each step fed the previous pose and move."""
        gru = Gru(None, None, w_hidden, b_hidden)
        out = np.empty((len(prev), label_gates.shape[1], head_w.shape[1]), np.float32)
        for k in range(label_gates.shape[1]):
            gates = prev @ w_pose + (prev - before) @ w_move + label_gates[:, k]
            state = gru.step(gates, state)
            before, prev = prev, prev + (state @ head_w + head_b)
            out[:, k] = prev
        return out


class Stack:
    """
    Independent GRUs stepped as one: block-diagonal hidden weights, gates grouped.

    One step of the stack costs the elementwise calls of one GRU instead of one set per
    member, which is most of a step's time at these sizes. The state is the members'
    states side by side; their input gates go in through ``gates``.
    """

    def __init__(self, members: Sequence[Gru]):
        sizes = [m.w_hidden.shape[0] for m in members]
        total, starts = sum(sizes), np.cumsum([0] + sizes)
        w_hidden = np.zeros((total, 3 * total), np.float32)
        b_hidden = np.zeros(3 * total, np.float32)
        order = []  # for each stacked gate column, its column in the members' gates side by side
        for gate in range(3):
            for j, (member, size) in enumerate(zip(members, sizes)):
                own = slice(gate * size, (gate + 1) * size)
                stacked = slice(gate * total + starts[j], gate * total + starts[j] + size)
                w_hidden[starts[j]:starts[j + 1], stacked] = member.w_hidden[:, own]
                b_hidden[stacked] = member.b_hidden[own]
                order.extend(range(3 * starts[j] + own.start, 3 * starts[j] + own.stop))
        self.cell = Gru(None, None, w_hidden, b_hidden)
        self.order = np.array(order)
        self.parts = [slice(starts[j], starts[j + 1]) for j in range(len(members))]

    def gates(self, gates: Sequence[np.ndarray]) -> np.ndarray:
        """Stack the members' input gates [..., 3 h_j] into the stack's layout."""
        return np.ascontiguousarray(np.concatenate(gates, -1)[..., self.order])

    def split(self, state: np.ndarray) -> List[np.ndarray]:
        return [state[:, part] for part in self.parts]


class Linear(NamedTuple):
    """A linear layer (or a 1x1 convolution) as weights [in, out] and bias."""

    weight: np.ndarray
    bias: np.ndarray

    @classmethod
    def of(cls, layer: 'nn.Module') -> 'Linear':
        weight = _array(layer.weight)
        return cls(weight.reshape(weight.shape[0], -1).T.copy(), _array(layer.bias))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return x @ self.weight + self.bias


class CausalConv(NamedTuple):
    """A kernel-3 dilated causal Conv1d as one matrix over the three taps [3 * in, out]."""

    weight: np.ndarray
    bias: np.ndarray
    dilation: int

    @classmethod
    def of(cls, conv: 'nn.Conv1d') -> 'CausalConv':
        weight = _array(conv.weight)  # [out, in, 3]: taps t - 2d, t - d, t
        return cls(weight.transpose(2, 1, 0).reshape(-1, weight.shape[0]).copy(),
                   _array(conv.bias), conv.dilation[0])

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """[B, t, in] -> [B, t, out]; frame k sees frames <= k (zeros before the first)."""
        t, d = x.shape[1], self.dilation
        padded = np.concatenate([np.zeros((x.shape[0], 2 * d, x.shape[2]), x.dtype), x], 1)
        taps = np.concatenate([padded[:, :t], padded[:, d:d + t], padded[:, 2 * d:]], -1)
        return taps @ self.weight + self.bias


def softmax(logits: np.ndarray) -> np.ndarray:
    """Softmax over the last axis (label logits -> distributions)."""
    exp = np.exp(logits - logits.max(-1, keepdims=True))
    return exp / exp.sum(-1, keepdims=True)


def _with_velocity(poses: np.ndarray, scale: float,
                   before: Optional[np.ndarray] = None) -> np.ndarray:
    """network.with_velocity on numpy arrays (``scale``: network.VELOCITY_SCALE)."""
    previous = poses[:, :1] if before is None else before
    shifted = np.concatenate([previous, poses[:, :-1]], 1)
    return np.concatenate([poses, scale * (poses - shifted)], -1)


class NumpyNet:
    """The forecast of SymLabelNet.forecast, on numpy copies of its weights."""

    def __init__(self, net: 'SymLabelNet', compiled: bool = True):
        from symlabel_ros.model.network import VELOCITY_SCALE  # imports torch: only to copy
        self.velocity_scale = VELOCITY_SCALE
        labeler, forecaster, generator = net.labeler, net.forecaster, net.generator
        # The compiled loops where they were built; compiled=False keeps numpy's.
        sizes = [forecaster.encoder.hidden_size, generator.pose_encoder.hidden_size,
                 generator.cell.hidden_size]
        if generator.use_labels:
            sizes.append(generator.label_encoder.hidden_size)
        self.compiled = compiled and gru_loops.supports(COMPILED_LOOPS, sizes)
        self.num_labels = net.cfg.num_labels
        self.use_labels = generator.use_labels
        self.soft_labels = net.cfg.soft_labels
        self.match = Linear.of(labeler.match)
        self.tcn = [CausalConv.of(conv) for conv in labeler.layers]
        self.tcn_head = Linear.of(labeler.head)
        self.label_encoder_f = Gru.of(forecaster.encoder)
        self.label_decoder = Gru.of(forecaster.decoder)
        self.label_head = Linear.of(forecaster.head)
        self.pose_encoder = Gru.of(generator.pose_encoder)
        self.label_encoder_g = Gru.of(generator.label_encoder) if self.use_labels else None
        self.cell = Gru.of(generator.cell)
        self.pose_head = Linear.of(generator.head)
        # Input gates of every label (one-hot inputs): a table lookup per step.
        self.eye = eye = np.eye(self.num_labels, dtype=np.float32)
        self.decoder_gates = self.label_decoder.project(eye)
        # f_G's input weights split into pose, scaled displacement and label parts, so
        # that the free-running loop needs no concatenation.
        dim = self.pose_head.weight.shape[1]
        self.cell_pose = self.cell.w_in[:dim]
        self.cell_move = self.velocity_scale * self.cell.w_in[dim:2 * dim]
        self.cell_label = self.cell.w_in[2 * dim:]
        if self.use_labels:
            self.label_encoder_gates = self.label_encoder_g.project(eye)
        if self.use_labels and not self.compiled:  # the numpy loops' stacks (see encode)
            self.encoders = Stack([self.label_encoder_f, self.label_encoder_g])
            self.label_stack = Stack([self.label_decoder, self.label_encoder_g])
            self.stacked_label_gates = self.label_stack.gates(
                [self.decoder_gates, self.label_encoder_gates])

    @property
    def loops(self):
        """Return the compiled loops or NumpyLoops (a property: ctypes libraries do not pickle)."""
        return COMPILED_LOOPS if self.compiled else NumpyLoops

    def _run(self, gru: Gru, gates_in: np.ndarray, state: np.ndarray) -> np.ndarray:
        return self.loops.run(gates_in, gru.w_hidden, gru.b_hidden, state)

    def label_poses(self, poses: np.ndarray) -> np.ndarray:
        """f_L: poses [B, t, 51] -> observed label logits [B, t, L]."""
        x = poses
        for i, conv in enumerate(self.tcn):
            residual = self.match(x) if i == 0 else x
            x = np.maximum(conv(x), 0.0) + residual
        return self.tcn_head(x)

    def encode(self, moving: np.ndarray, past: np.ndarray, generator_past: np.ndarray):
        """
        Run f_F's encoder over ``past`` (one-hot), e_P, and e_L over ``generator_past``.

        In numpy e_L, the smallest, runs stacked with f_F's encoder (one step's calls for
        both); e_P alone (stacking it as well costs more in zero blocks than it saves
        from four persons on). The compiled loops cost by the multiply, not by the call:
        there each GRU runs alone. Returns their final states (e_L's is None without
        labels).
        """
        encoder = self.pose_encoder
        pose_state = self._run(encoder, encoder.project(moving), encoder.zeros(len(moving)))
        encoder = self.label_encoder_f
        gates = encoder.project(np.concatenate([moving, past], -1))
        if not self.use_labels:
            return self._run(encoder, gates, encoder.zeros(len(past))), pose_state, None
        label_gates = self.label_encoder_g.project(generator_past)
        if self.compiled:
            label_encoder = self.label_encoder_g
            return (self._run(encoder, gates, encoder.zeros(len(past))), pose_state,
                    self._run(label_encoder, label_gates, label_encoder.zeros(len(past))))
        stack = self.encoders
        gates = stack.gates([gates, label_gates])
        state = self._run(stack.cell, gates, stack.cell.zeros(len(past)))
        state, label_state = stack.split(state)
        return state, pose_state, label_state

    def forecast_labels(self, state: np.ndarray, label_state: Optional[np.ndarray],
                        last: np.ndarray, steps: int):
        """
        Run d_F free from f_F's encoder state, each step fed the previous argmax.

        e_L goes on over the forecast labels: in numpy one step behind d_F and stacked
        with it, compiled after it (each GRU alone, as in ``encode``), and after it too
        where it takes the label distributions. Returns the future label logits
        [B, steps, L] and e_L's final state.
        """
        decoder, encoder, head = self.label_decoder, self.label_encoder_g, self.label_head
        logits = np.empty((len(state), steps, self.num_labels), np.float32)
        if steps == 0:
            return logits, label_state
        state = decoder.step(self.decoder_gates[last], state)
        logits[:, 0] = head(state)
        if label_state is None or self.compiled or self.soft_labels:
            self._decode(decoder, self.decoder_gates, state, logits)  # d_F alone, then e_L
            if label_state is not None:
                label_state = self._run(encoder, self._label_gates(logits), label_state)
            return logits, label_state
        stack = self.label_stack
        both = self._decode(stack.cell, self.stacked_label_gates,
                            np.concatenate([state, label_state], -1), logits)
        label_state = both[:, stack.parts[1]]
        last = logits[:, -1].argmax(-1)
        return logits, encoder.step(self.label_encoder_gates[last], label_state)

    def label_inputs(self, logits: np.ndarray) -> np.ndarray:
        """f_G's label inputs from logits [..., L]: distributions or one-hot argmax."""
        return softmax(logits) if self.soft_labels else self.eye[logits.argmax(-1)]

    def _label_gates(self, logits: np.ndarray) -> np.ndarray:
        """e_L's input gates of label logits [B, T, L] (one-hot: a table lookup)."""
        if self.soft_labels:
            return self.label_encoder_g.project(softmax(logits))
        return self.label_encoder_gates[logits.argmax(-1)]

    def _decode(self, gru: Gru, table: np.ndarray, state: np.ndarray,
                logits: np.ndarray) -> np.ndarray:
        """Fill logits[:, 1:], each step fed the previous argmax; d_F's head on the first part."""
        head = self.label_head
        return self.loops.decode_labels(table, gru.w_hidden, gru.b_hidden, head.weight,
                                        head.bias, state, logits)

    def generate(self, poses: np.ndarray, labels: np.ndarray, state: np.ndarray,
                 future: int, warmup: int) -> np.ndarray:
        """f_G: w warm-up steps on observed poses, then ``future`` free-running ones."""
        t, cell, head = poses.shape[1], self.cell, self.pose_head
        if not self.use_labels:
            labels = labels[..., :0]
        if warmup > 0:
            before = poses[:, t - warmup - 2:t - warmup - 1] if t - warmup >= 2 else None
            moving = _with_velocity(poses[:, t - warmup - 1:t - 1], self.velocity_scale,
                                    before)
            inputs = np.concatenate([moving, labels[:, t - warmup:t]], -1)
            state = self._run(cell, cell.project(inputs), state)
        # The labels' share of every step's input gates is one product before the loop.
        label_gates = labels[:, t:t + future] @ self.cell_label + cell.b_in
        return self.loops.generate(cell.w_hidden, cell.b_hidden, self.cell_pose, self.cell_move,
                                   label_gates, head.weight, head.bias, poses[:, t - 1],
                                   poses[:, t - 2], state)

    def forecast(self, poses: np.ndarray, future: int, warmup: int):
        """
        Forecast end to end, as SymLabelNet.forecast does, on float32 arrays.

        Returns (poses [B, future, 51], observed label logits [B, t, L], future label
        logits [B, future, L]).
        """
        poses = np.ascontiguousarray(poses, np.float32)
        observed_logits = self.label_poses(poses)
        observed_labels = observed_logits.argmax(-1)
        moving = _with_velocity(poses, self.velocity_scale)
        past = self.eye[observed_labels]   # f_F's encoder takes one-hot labels
        generator_past = self.label_inputs(observed_logits)
        forecaster_state, pose_state, label_state = self.encode(moving, past, generator_past)
        future_logits, label_state = self.forecast_labels(
            forecaster_state, label_state, observed_labels[:, -1], future)
        labels = np.concatenate([generator_past, self.label_inputs(future_logits)], 1)
        state = pose_state if label_state is None else np.concatenate(
            [label_state, pose_state], -1)  # p = [v_L, v_P]
        return (self.generate(poses, labels, state, future, warmup), observed_logits,
                future_logits)
