# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""How test windows are drawn: the protocols of ``symlabel_eval``."""

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from symlabel_ros import dataset
from symlabel_ros.metrics import HORIZONS_MS, LONG_HORIZONS_MS
from symlabel_ros.resample import RATE_HZ

OBSERVED_FRAMES = 50
SCALE_NOTE = ("CMU-Mocap at 1 ASF unit = 0.0254/0.45 m (not the literature's 70 mm "
              'scale), global translation kept')
H36M_SCALE_NOTE = 'Human3.6M in its own millimetres, global translation kept'


def scale_note(root) -> str:
    """Return the units note of the reports on a data root."""
    return H36M_SCALE_NOTE if dataset.is_h36m(root) else SCALE_NOTE


@dataclass(frozen=True)
class Protocol:
    """How windows are drawn from the test sequences and what is reported."""

    name: str
    future_frames: int
    horizons_ms: Tuple[int, ...]
    npss_ranges_s: Tuple[Tuple[float, float], ...]
    stride: int = 10
    per_action: Optional[int] = None
    seed: int = 0
    observed_frames: int = OBSERVED_FRAMES

    @property
    def length(self) -> int:
        return self.observed_frames + self.future_frames

    @property
    def description(self) -> str:
        seconds = self.future_frames / RATE_HZ
        if self.per_action is None:
            how = f'every window at stride {self.stride}'
        else:
            how = f'{self.per_action} random windows per action (seed {self.seed})'
        return (f'{self.observed_frames} observed + {self.future_frames} future frames '
                f'({seconds:g} s) at {RATE_HZ:g} Hz, {how}')


PROTOCOLS = {
    'strided': Protocol('strided', 50, HORIZONS_MS, ((0.0, 1.0),)),
    '8': Protocol('8', 50, HORIZONS_MS, ((0.0, 1.0),), per_action=8),
    '256': Protocol('256', 50, HORIZONS_MS, ((0.0, 1.0),), per_action=256),
    'long': Protocol('long', 200, LONG_HORIZONS_MS, ((0.0, 1.0), (1.0, 2.0), (2.0, 4.0))),
    'robust': Protocol('robust', 50, HORIZONS_MS, ((0.0, 1.0),)),
    'collision': Protocol('collision', 50, (1000,), ()),
}


def protocol_windows(sequences: Sequence[dataset.Sequence50],
                     protocol: Protocol) -> List[dataset.Window]:
    """Return the windows of a protocol over the sequences."""
    if protocol.per_action is None:
        return dataset.strided_windows(sequences, protocol.length, protocol.stride)
    return dataset.random_windows(sequences, protocol.length, protocol.per_action,
                                  seed=protocol.seed)
