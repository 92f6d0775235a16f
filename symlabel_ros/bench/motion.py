# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Motion for the benchmark: real CMU clips, looped, as crowds of persons that come and go.

The clips are the CMU test split's (walking for the timings; every action slower than
``MAX_SPEED_M_S`` for the soak) or, where the data set is missing, the bundled demo clip
(real CMU walking), so that the benchmark runs anywhere. A ``Crowd`` holds ``persons``
people at any time, each on a clip looped to any length (each lap moved on to where the
last one ended, as ``continued`` does) and sampled at any time; with churn, one id leaves
every ``churn_every`` seconds and a new id takes its place, on another clip.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np

from symlabel_ros import dataset
from symlabel_ros.data import load_demo_clip
from symlabel_ros.resample import RATE_HZ

# A soak's persons keep near the sensor: clips faster than this on average (running)
# would take an id tens of metres away within its life.
MAX_SPEED_M_S = 2.0
# Persons that share a clip start this many frames apart in it.
PHASE_FRAMES = 37


def lap_step(joints: np.ndarray) -> np.ndarray:
    """How far a looped clip moves on each lap: its pelvis's way over the floor."""
    step = joints[-1, 0] - joints[0, 0]
    step[2] = 0.0
    return step


def continued(joints: np.ndarray, frames: int) -> np.ndarray:
    """Repeat a clip to ``frames``, each repeat moved on to where the last one ended."""
    step = lap_step(joints)
    out, shift = [], np.zeros(3)
    while sum(len(x) for x in out) < frames:
        out.append(joints + shift)
        shift = shift + step
    return np.concatenate(out)[:frames]


def cmu_clips(data, actions: Sequence[str] = ('walking',),
              max_speed: float = np.inf) -> Tuple[List[np.ndarray], str]:
    """
    50 Hz clips [F, 17, 3] of the CMU test split of ``actions`` (empty: all), and their source.

    ``max_speed``: leave out clips whose pelvis moves faster on average (m/s). Without
    the data set at ``data``: the bundled demo clip, whatever the actions.
    """
    if data is not None and (Path(data) / 'test').is_dir():
        clips = [s.joints for s in dataset.load_cmu(data, 'test')
                 if not actions or s.action in actions]
        clips = [c for c in clips if _speed(c) <= max_speed]
        if clips:
            names = ', '.join(actions) if actions else 'every action'
            return clips, f'CMU test split ({names}, {len(clips)} clips) at {data}'
    return ([dataset.clip_to_50hz(load_demo_clip())],
            f'the bundled demo clip (CMU walking; no CMU data set at {data})')


def _speed(clip: np.ndarray) -> float:
    """Average horizontal pelvis speed of a 50 Hz clip (m/s)."""
    return float(np.linalg.norm(clip[-1, 0, :2] - clip[0, 0, :2]) * RATE_HZ / len(clip))


@dataclass
class Crowd:
    """
    ``persons`` people at any time on looped clips, ``spacing`` m apart in y.

    Slot i holds one person at a time. Without churn (``churn_every`` 0) slot i is id
    ``first_id`` + i for ever, on clip i. With churn the ids are replaced in turn, one every
    ``churn_every`` s (slot 0 first): the new id starts its own clip from its first frame.
    Each clip starts at the slot's place (its pelvis over (0, spacing * i)); with churn
    a person's path is centred there over its life (persons * churn_every s), so that
    walkers stay near the sensor however long the crowd runs.
    """

    clips: Sequence[np.ndarray]
    persons: int
    churn_every: float = 0.0
    spacing: float = dataset.PERSON_SPACING_M
    first_id: int = 1

    def __post_init__(self):
        if self.persons < 1 or not len(self.clips):
            raise ValueError('a crowd needs at least one person and one clip')
        self._starts = [clip - [clip[0, 0, 0], clip[0, 0, 1], 0.0] for clip in self.clips]
        self._steps = [lap_step(clip) for clip in self._starts]

    @property
    def life(self) -> float:
        """Seconds each id stays (after the first ones): infinite without churn."""
        return self.persons * self.churn_every if self.churn_every > 0 else np.inf

    def generation(self, slot: int, t: float) -> int:
        """How many times slot ``slot`` has had a new id by time ``t``."""
        if self.churn_every <= 0:
            return 0
        replaced = int(np.floor(t / self.churn_every))
        return max(0, (replaced + self.persons - 1 - slot) // self.persons)

    def person(self, slot: int, generation: int) -> Tuple[int, float]:
        """Id and start time (s) of a slot's ``generation``-th person."""
        birth = 0.0 if generation == 0 else \
            ((generation - 1) * self.persons + slot + 1) * self.churn_every
        return self.first_id + slot + self.persons * generation, birth

    def ids(self, t: float) -> List[int]:
        """Return the ids present at time ``t``, by slot."""
        return [self.person(slot, self.generation(slot, t))[0] for slot in range(self.persons)]

    def frame(self, t: float) -> Dict[int, np.ndarray]:
        """Every present person's canonical joints [17, 3] at time ``t`` (s), by id."""
        out = {}
        for slot in range(self.persons):
            generation = self.generation(slot, t)
            person_id, birth = self.person(slot, generation)
            out[person_id] = self._joints(slot, generation, t - birth)
        return out

    def _joints(self, slot: int, generation: int, age: float) -> np.ndarray:
        index = (slot + generation * self.persons) % len(self._starts)
        clip, step = self._starts[index], self._steps[index]
        phase = PHASE_FRAMES * ((slot // len(self._starts)) if generation == 0 else 0)
        position = age * RATE_HZ + phase % max(len(clip) - 60, 1)
        offset = np.array([0.0, self.spacing * slot, 0.0])
        if np.isfinite(self.life):  # centre the path over the life
            offset -= step * (self.life * RATE_HZ / len(clip)) / 2.0
        below = int(np.floor(position))
        weight = position - below
        joints = [clip[k % len(clip)] + (k // len(clip)) * step for k in (below, below + 1)]
        return (1.0 - weight) * joints[0] + weight * joints[1] + offset

    def motion(self, frames: int) -> np.ndarray:
        """Sample the crowd at 50 Hz from t = 0: [persons, frames, 17, 3] (no churn only)."""
        if self.churn_every > 0:
            raise ValueError('a crowd with churn has no fixed ids: use frame(t)')
        return np.stack([np.stack([self._joints(slot, 0, i / RATE_HZ) for i in range(frames)])
                         for slot in range(self.persons)])


def walking_motion(data, frames: int, persons: int) -> np.ndarray:
    """
    Real CMU test walking, looped to ``frames`` 50 Hz frames, for ``persons`` persons.

    Person i walks clip i (or a later frame of it where persons outnumber clips),
    PERSON_SPACING_M * i to the side. Returns [persons, frames, 17, 3].
    """
    clips, _ = cmu_clips(data)
    return Crowd(clips, persons).motion(frames)
