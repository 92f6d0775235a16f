# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
CPU inference engines of a trained SymLabelNet, all with the torch forward's arithmetic.

- ``numpy_net``: ``NumpyNet``, the forecast on numpy copies of the weights;
- ``gru_loops``: its three sequential GRU loops compiled (``gru_loops.c``, built by
  setup.py, loaded with ctypes), numpy loops where it is not built;
- ``process``: ``InferenceProcess``, a NumpyNet in a child process (the node's engine).
"""
