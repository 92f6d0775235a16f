# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Data sets as 50 Hz canonical sequences: file splits, windows, evaluation protocols."""

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from symlabel_ros import mocap
from symlabel_ros.resample import RATE_HZ, resample

# Folders whose files count as another action (the extra walking trials).
ACTION_ALIASES = {'walking_extra': 'walking'}
SPLITS = ('train', 'validation', 'test')
VALIDATION_SHARE = 0.15
# The CMU data of a development checkout, relative to the repository root (where make and
# the README's commands run; make's DATA); every command takes --data instead.
DEFAULT_CMU_ROOT = '../shared/data/cmu_mocap'
# How far apart in y copies of a clip played as several persons stand (symlabel_replay,
# symlabel_bag make, symlabel_bench's crowds), metres.
PERSON_SPACING_M = 1.5


@dataclass
class Sequence50:
    """One file's motion on the canonical skeleton at 50 Hz, [F, 17, 3] metres."""

    joints: np.ndarray
    name: str
    action: str
    labels: Optional[np.ndarray] = None


@dataclass(frozen=True)
class Window:
    """A window of a sequence: observed frames start..start+observed, then future."""

    sequence: int
    start: int


def clip_to_50hz(clip: mocap.Clip) -> np.ndarray:
    """Resample a clip to 50 Hz from its first frame (t = 0, 0.02, ... s)."""
    segments = resample(clip.times, clip.joints, RATE_HZ, max_gap=np.inf)
    return segments[0].joints


def list_files(root, split: str) -> List[Path]:
    """Motion files of a split; validation is held out of train by file."""
    if split not in SPLITS:
        raise ValueError(f'unknown split {split!r}; use one of {SPLITS}')
    root = Path(root)
    if split == 'test':
        return sorted(root.glob('test/*/*.txt'))
    files = []
    for folder in sorted(p for p in (root / 'train').iterdir() if p.is_dir()):
        action_files = sorted(folder.glob('*.txt'))
        held = _validation_count(len(action_files))
        chosen = action_files[len(action_files) - held:] if split == 'validation' \
            else action_files[:len(action_files) - held]
        files.extend(chosen)
    return files


def _validation_count(num_files: int) -> int:
    if num_files < 3:
        return 0
    return max(1, int(round(VALIDATION_SHARE * num_files)))


def action_of(path: Path) -> str:
    folder = path.parent.name
    return ACTION_ALIASES.get(folder, folder)


# No joint of these actions moves 0.3 m in one 50 Hz frame (15 m/s, faster than any kick
# or throw here): a step that long is a capture glitch (knees, ankles or the neck jumping
# in some train and validation files; test_dataset checks that none is left).
MAX_JOINT_STEP_M = 0.3


def clean_segments(joints: np.ndarray) -> List[np.ndarray]:
    """Split 50 Hz joints [F, 17, 3] at capture glitches into the motion between them."""
    steps = np.linalg.norm(np.diff(joints, axis=0), axis=-1).max(axis=1)
    cuts = np.flatnonzero(steps > MAX_JOINT_STEP_M) + 1
    return [part for part in np.split(joints, cuts) if len(part) > 1]


def load_cmu(root, split: str, by_folder: bool = False) -> List[Sequence50]:
    """
    All sequences of a CMU-Mocap split at 50 Hz.

    A file with capture glitches gives one sequence per clean stretch between them
    (named ``file``, ``file:2``, ...); the test files have none. The action is the
    folder's alias (walking_extra is walking), or with ``by_folder`` the folder's name.
    """
    tree = mocap.cmu_tree(root)
    sequences = []
    for path in list_files(root, split):
        action = path.parent.name if by_folder else action_of(path)
        clip = mocap.load_expmap(path, tree, action)
        for k, part in enumerate(clean_segments(clip_to_50hz(clip))):
            name = path.stem if k == 0 else f'{path.stem}:{k + 1}'
            sequences.append(Sequence50(part, name, clip.action))
    return sequences


def strided_windows(sequences: Sequence[Sequence50], length: int,
                    stride: int) -> List[Window]:
    """Every window of ``length`` frames at ``stride``, from frame 0 of each sequence."""
    return [Window(i, start)
            for i, seq in enumerate(sequences)
            for start in range(0, len(seq.joints) - length + 1, stride)]


def random_windows(sequences: Sequence[Sequence50], length: int, per_action: int,
                   seed: int = 0) -> List[Window]:
    """``per_action`` random windows for each action (without replacement if possible)."""
    rng = np.random.default_rng(seed)
    by_action: Dict[str, List[Window]] = {}
    for window in strided_windows(sequences, length, 1):
        by_action.setdefault(sequences[window.sequence].action, []).append(window)
    chosen = []
    for action in sorted(by_action):
        pool = by_action[action]
        picks = rng.choice(len(pool), per_action, replace=per_action > len(pool))
        chosen.extend(pool[i] for i in sorted(picks))
    return chosen


def window_array(sequences: Sequence[Sequence50], windows: Sequence[Window],
                 length: int) -> np.ndarray:
    """Stack windows into an array [N, length, 17, 3]."""
    return np.stack([sequences[w.sequence].joints[w.start:w.start + length]
                     for w in windows])
