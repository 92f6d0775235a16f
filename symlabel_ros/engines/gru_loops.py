# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The compiled GRU loops of gru_loops.c, called through ctypes.

setup.py builds gru_loops.c into ``symlabel_ros/engines/_gru_loops*.so`` (a plain shared library
with no Python API, so ctypes loads it). ``load()`` returns None where it was not built
(no C compiler); numpy_net.py then runs the same loops in numpy (``NumpyLoops``, which
has this module's interface).
"""

import ctypes
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path
from typing import Optional

import numpy as np

_INT, _PTR = ctypes.c_int, ctypes.c_void_p
VECTOR = 8  # gru_loops.c steps the gates eight at a time: hidden sizes are multiples
# Above this hidden size the weights outgrow the L2 cache, and numpy's BLAS streams them
# faster than these loops: paper-sized network, 1 person, 38 vs 29 ms per forecast
# (`symlabel_bench --sections predictor --models default,paper --threads 1` at commit
# e6c5527, before this limit; the paper rows now run the numpy loops on both paths).
MAX_HIDDEN = 256
_SIGNATURES = {
    'gru_run': [_INT] * 3 + [_PTR] * 5,
    'gru_decode_labels': [_INT] * 5 + [_PTR] * 8,
    'gru_generate': [_INT] * 4 + [_PTR] * 12,
}


def _f32(array: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(array, np.float32)


def _ptr(array: np.ndarray) -> int:
    """Return the address of a float32 C-contiguous array (C reads it as such)."""
    if array.dtype != np.float32 or not array.flags.c_contiguous:
        raise ValueError(f'gru_loops takes C-contiguous float32 arrays, not {array.dtype} '
                         f'{"C" if array.flags.c_contiguous else "non-C"}-ordered')
    # Through the buffer protocol: several times cheaper than array.ctypes.data, and a
    # forecast passes about 45 arrays. Read-only or empty arrays have no writable buffer.
    try:
        return ctypes.addressof(ctypes.c_char.from_buffer(array))
    except (TypeError, ValueError):
        return array.ctypes.data


class GruLoops:
    """The three loops; arguments are float32 arrays in numpy_net.py's layouts."""

    def __init__(self, library: ctypes.CDLL):
        for name, argtypes in _SIGNATURES.items():
            function = getattr(library, name)
            function.argtypes, function.restype = argtypes, None
        self._lib = library

    def run(self, gates_in: np.ndarray, w_hidden: np.ndarray, b_hidden: np.ndarray,
            state: np.ndarray) -> np.ndarray:
        """Gru.run: projected inputs [B, T, 3h] from state [B, h]; the final state."""
        gates_in, state = _f32(gates_in), np.array(state, np.float32)
        batch, steps, h = gates_in.shape[0], gates_in.shape[1], state.shape[1]
        scratch = np.empty(batch * 3 * h, np.float32)
        self._lib.gru_run(batch, steps, h, _ptr(gates_in), _ptr(w_hidden), _ptr(b_hidden),
                          _ptr(state), _ptr(scratch))
        return state

    def decode_labels(self, table: np.ndarray, w_hidden: np.ndarray, b_hidden: np.ndarray,
                      head_w: np.ndarray, head_b: np.ndarray, state: np.ndarray,
                      logits: np.ndarray) -> np.ndarray:
        """
        Run steps 1.. of the free-running label decoder; logits[:, 0] must be set.

        table [L, 3h]: input gates of each label; the head reads the first
        head_w.shape[0] state values. Writes logits [B, steps, L] in place (float32,
        contiguous); returns the final state.
        """
        state = np.array(state, np.float32)
        (batch, steps, labels), h = logits.shape, state.shape[1]
        scratch = np.empty(batch * 3 * h, np.float32)
        self._lib.gru_decode_labels(batch, steps, h, labels, head_w.shape[0], _ptr(table),
                                    _ptr(w_hidden), _ptr(b_hidden), _ptr(head_w),
                                    _ptr(head_b), _ptr(state), _ptr(logits), _ptr(scratch))
        return state

    def generate(self, w_hidden: np.ndarray, b_hidden: np.ndarray, w_pose: np.ndarray,
                 w_move: np.ndarray, label_gates: np.ndarray, head_w: np.ndarray,
                 head_b: np.ndarray, prev: np.ndarray, before: np.ndarray,
                 state: np.ndarray) -> np.ndarray:
        """f_G's free-running loop (NumpyNet.generate): the poses [B, steps, dim]."""
        label_gates = _f32(label_gates)
        prev, before = np.array(prev, np.float32), np.array(before, np.float32)
        state = np.array(state, np.float32)
        (batch, steps, _), (h, dim) = label_gates.shape, head_w.shape
        out = np.empty((batch, steps, dim), np.float32)
        scratch = np.empty(batch * (6 * h + dim), np.float32)
        self._lib.gru_generate(batch, steps, h, dim, _ptr(w_hidden), _ptr(b_hidden),
                               _ptr(w_pose), _ptr(w_move), _ptr(label_gates), _ptr(head_w),
                               _ptr(head_b), _ptr(prev), _ptr(before), _ptr(state),
                               _ptr(out), _ptr(scratch))
        return out


def library_path() -> Optional[Path]:
    """Return the library beside this file if setup.py built it, else None."""
    here = Path(__file__).resolve().parent
    for suffix in EXTENSION_SUFFIXES:
        path = here / f'_gru_loops{suffix}'
        if path.exists():
            return path
    return None


def supports(loops: Optional[GruLoops], hidden_sizes) -> bool:
    """Whether the loops are built and are the faster for GRUs of these sizes."""
    return loops is not None and all(size % VECTOR == 0 and size <= MAX_HIDDEN
                                     for size in hidden_sizes)


def load() -> Optional[GruLoops]:
    """Return the compiled loops, or None where the library was not built."""
    path = library_path()
    if path is None:
        return None
    return GruLoops(ctypes.CDLL(str(path)))
