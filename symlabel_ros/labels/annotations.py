# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Per-file action labels and the authors' frame-wise Human3.6M labels."""

from typing import List, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros import mocap


# The authors' 11 frame-wise Human3.6M labels, in file order (skeleton.json 'labels11').
H36M_LABELS11 = (
    'kneeling', 'kneeling down', 'leaning down', 'sitting on chair', 'sitting down',
    'sitting on floor', 'squatting', 'standing', 'standing up', 'steps', 'walking',
)


def action_labels(sequences, vocabulary: Optional[Sequence[str]] = None
                  ) -> Tuple[List[np.ndarray], Tuple[str, ...]]:
    """
    Per-frame ids from each sequence's action (``Sequence50.action``).

    ``vocabulary`` defaults to the sorted set of actions; an action outside a given
    vocabulary raises ``ValueError``. Returns (one id array [F] per sequence, vocabulary).
    """
    vocab = tuple(vocabulary) if vocabulary is not None else tuple(
        sorted({s.action for s in sequences}))
    index = {name: i for i, name in enumerate(vocab)}
    out = []
    for seq in sequences:
        if seq.action not in index:
            raise ValueError(f'action {seq.action!r} of {seq.name} is not in the '
                             f'vocabulary {vocab}')
        out.append(np.full(len(seq.joints), index[seq.action], dtype=np.int64))
    return out, vocab


def h36m_frame_labels(label_ids, num_frames: Optional[int] = None,
                      num_labels: int = 11) -> np.ndarray:
    """
    Turn the authors' Human3.6M frame-wise labels into per-frame ids [F] (50 Hz).

    ``label_ids`` is a path of a label11 file (read with ``mocap.read_label_file``) or
    the ids it gave. With ``num_frames`` the length must match the motion; ids must lie
    in 0..num_labels-1.
    """
    if isinstance(label_ids, (str, bytes)) or hasattr(label_ids, '__fspath__'):
        label_ids = mocap.read_label_file(label_ids, num_labels)
    ids = np.asarray(label_ids, dtype=np.int64).reshape(-1)
    if num_frames is not None and len(ids) != num_frames:
        raise ValueError(f'{len(ids)} label frames for {num_frames} motion frames')
    if len(ids) and (ids.min() < 0 or ids.max() >= num_labels):
        raise ValueError(f'label ids must lie in 0..{num_labels - 1}')
    return ids
