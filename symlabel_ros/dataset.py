# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Data sets as 50 Hz canonical sequences: file splits, windows, evaluation protocols.

Two layouts of a data root, told apart by their folders (``load``):

- CMU-Mocap: ``ROOT/train/<action>/<action>_<n>.txt`` and ``ROOT/test/...``, with
  ``ROOT/skeleton.json``; validation is held out of train by file.
- Human3.6M as the forecasting literature keeps it: ``ROOT/S1/walking_1.txt`` (99
  columns, 50 Hz), ``ROOT/skeleton.json`` (the format's facts, ``h36m_format`` of the
  shared data) and, anywhere below ROOT, the authors' frame-wise label files
  ``label11_S1_walking_1.txt``; split by subject (``H36M_SUBJECTS``).
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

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
# The literature trains on S1, S6, S7, S8, S9 and S11 and tests on S5; S11 is held out
# here to choose on (train_on_validation gives it back to training).
H36M_SUBJECTS = {'train': ('S1', 'S6', 'S7', 'S8', 'S9'), 'validation': ('S11',),
                 'test': ('S5',)}
H36M_LABEL_PREFIX = 'label11_'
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


def clean_bounds(joints: np.ndarray) -> List[Tuple[int, int]]:
    """Return (start, end) of the motion between capture glitches of joints [F, 17, 3]."""
    steps = np.linalg.norm(np.diff(joints, axis=0), axis=-1).max(axis=1)
    edges = [0, *(np.flatnonzero(steps > MAX_JOINT_STEP_M) + 1), len(joints)]
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b - a > 1]


def clean_segments(joints: np.ndarray) -> List[np.ndarray]:
    """Split 50 Hz joints [F, 17, 3] at capture glitches into the motion between them."""
    return [joints[a:b] for a, b in clean_bounds(joints)]


def _named_parts(name: str, joints: np.ndarray, action: str,
                 labels: Optional[np.ndarray] = None) -> List[Sequence50]:
    """One sequence per clean stretch of a file (``name``, ``name:2``, ...)."""
    return [Sequence50(joints[a:b], name if k == 0 else f'{name}:{k + 1}', action,
                       None if labels is None else labels[a:b])
            for k, (a, b) in enumerate(clean_bounds(joints))]


def is_h36m(root) -> bool:
    """Tell a Human3.6M root (subject folders) from a CMU-Mocap one (train/, test/)."""
    root = Path(root)
    subjects = {s for split in H36M_SUBJECTS.values() for s in split}
    return not (root / 'train').is_dir() and any((root / s).is_dir() for s in subjects)


def check_root(root, split: str) -> None:
    """Raise ValueError unless ``root`` holds the folders of ``split`` in either layout."""
    root = Path(root)
    if is_h36m(root):
        if not any((root / s).is_dir() for s in H36M_SUBJECTS[split]):
            raise ValueError(f'{root} is a Human3.6M folder without the {split} subjects '
                             f'{", ".join(H36M_SUBJECTS[split])}')
        return
    folder = root / ('test' if split == 'test' else 'train')
    if not folder.is_dir():
        raise ValueError(f'{root} is neither a CMU-Mocap folder ({folder} is missing) nor a '
                         'Human3.6M one (S1/, S5/, ...)')


def load(root, split: str) -> List[Sequence50]:
    """All sequences of a split of a CMU-Mocap or Human3.6M root (``is_h36m``)."""
    return load_h36m(root, split) if is_h36m(root) else load_cmu(root, split)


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
        sequences.extend(_named_parts(path.stem, clip_to_50hz(clip), clip.action))
    return sequences


def load_h36m(root, split: str) -> List[Sequence50]:
    """
    All sequences of a Human3.6M split at 50 Hz, with the authors' labels where found.

    A sequence is named ``S5/walking_1`` and its action is the file's name without the
    take (``walking``); ``labels`` holds its frame-wise label ids, or None when no
    ``label11_S5_walking_1.txt`` lies below ``root``.
    """
    if split not in SPLITS:
        raise ValueError(f'unknown split {split!r}; use one of {SPLITS}')
    root = Path(root)
    skeleton_json = root / 'skeleton.json'
    if not skeleton_json.is_file():
        raise FileNotFoundError(f'{skeleton_json} is missing: a Human3.6M root needs the '
                                "format's skeleton.json (h36m_format) beside its subjects")
    label_files = h36m_label_files(root)
    sequences = []
    for subject in H36M_SUBJECTS[split]:
        for path in sorted((root / subject).glob('*.txt')):
            if path.name.startswith(H36M_LABEL_PREFIX):   # labels kept beside the motion
                continue
            clip, labels = mocap.load_h36m_labelled(
                path, label_files.get((subject, path.stem)), skeleton_json)
            joints = clip_to_50hz(clip)
            if labels is not None:
                labels = _labels_at_50hz(labels, clip.rate, len(joints))
            sequences.extend(_named_parts(f'{subject}/{path.stem}', joints,
                                          path.stem.rsplit('_', 1)[0], labels))
    return sequences


def _labels_at_50hz(labels: np.ndarray, rate: float, frames: int) -> np.ndarray:
    """Return the label of the source frame nearest each of ``frames`` 50 Hz samples."""
    nearest = np.round(np.arange(frames) / RATE_HZ * rate).astype(int)
    return labels[np.minimum(nearest, len(labels) - 1)]


def h36m_label_files(root) -> Dict[Tuple[str, str], Path]:
    """Return the label files below ``root`` by (subject, take): ('S1', 'walking_1')."""
    found = {}
    for path in Path(root).rglob(f'{H36M_LABEL_PREFIX}*.txt'):
        subject, _, take = path.stem[len(H36M_LABEL_PREFIX):].partition('_')
        found[(subject if subject.startswith('S') else f'S{subject}', take)] = path
    return found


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
