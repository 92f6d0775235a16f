# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The bundled demo clip: 3 s of real CMU walking (test split) and the CMU tree.

See README.md here for its origin and CMU's acknowledgement.
"""

from pathlib import Path

from symlabel_ros import mocap

DATA_DIR = Path(__file__).resolve().parent
DEMO_CLIP = DATA_DIR / 'walking_1.txt'


def load_cmu_clip(path, action: str = '') -> mocap.Clip:
    """Load a CMU expmap file (117 columns, 120 Hz) with the bundled CMU tree."""
    return mocap.load_expmap(path, mocap.cmu_tree(DATA_DIR), action)


def load_demo_clip() -> mocap.Clip:
    """Load the bundled demo clip on the canonical skeleton (metres, REP 103, 120 Hz)."""
    return load_cmu_clip(DEMO_CLIP, 'walking')
