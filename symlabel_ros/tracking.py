# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Streaming per-person 50 Hz histories from timestamped skeleton frames.

Each person's frames (any rate, irregular stamps) are interpolated onto one shared
50 Hz grid as they arrive and kept in a ring buffer of the model's history length.
Bad input never raises: ``PersonTracks.add`` says with ``Reason`` codes what it did
(filled NaN joints, dropped a frame, reset a history), for the caller to count. Frames
no person can produce (joints far from the sensor, bones longer than any human's, a body
moving faster than anyone runs) are dropped before they reach a history.
"""

from collections import deque
from dataclasses import dataclass
import enum
import math
from typing import Dict, List, NamedTuple, Optional, Tuple

import numpy as np

from symlabel_ros.resample import DT
from symlabel_ros.skeleton import bone_lengths, NUM_JOINTS

# More missing joints than this share cannot be filled believably: drop the frame.
MAX_MISSING_SHARE = 1.0 / 3.0
# Stamps closer than this to a grid time count as on it (stamps have ns resolution).
_ON_GRID = 1e-6
# Plausibility of a person's frame. No bone of the skeleton (thigh, shin, spine part)
# reaches 0.7 m on a 2.2 m adult; 1 m leaves room for a tracker's misplaced joints.
MAX_BONE_M = 1.0
# The body's centre moves at most this fast (sprinters reach 12 m/s), plus a jump a
# tracker's noise and re-fits can add to any one frame.
MAX_SPEED_M_S = 15.0
MAX_JUMP_M = 0.15


class Reason(str, enum.Enum):
    """What happened to an input frame beyond plain acceptance; values are counter keys."""

    NAN_FILLED = 'nan_joints_filled'
    NAN_DROPPED = 'nan_joints_dropped'
    STAMP_DUPLICATE = 'stamp_duplicate'
    STAMP_BACKWARDS = 'stamp_backwards'
    GAP_RESET = 'gap_reset'
    FRAME_RESET = 'frame_id_reset'
    MAX_PERSONS = 'max_persons'
    EXPIRED = 'track_expired'
    FAR_AWAY = 'implausible_distance'
    LONG_BONES = 'implausible_bones'
    TOO_FAST = 'implausible_speed'


# Reasons after which a person's earlier history (and forecast) no longer holds.
RESETS = (Reason.GAP_RESET, Reason.FRAME_RESET)


class AddResult(NamedTuple):
    """Outcome of one ``PersonTracks.add``: accepted, 50 Hz frames made, reasons."""

    accepted: bool
    new_frames: int
    reasons: Tuple[Reason, ...] = ()


class Due(NamedTuple):
    """Persons due for a forecast: ids, histories [P, N, 17, 3], last grid times [P]."""

    ids: Tuple[int, ...]
    history: np.ndarray
    times: np.ndarray
    observed: np.ndarray


class Track:
    """One person's last raw sample and its latest 50 Hz frames."""

    def __init__(self, origin: float, capacity: int):
        self.origin = origin
        self.frames = deque(maxlen=capacity)
        self.stamp: Optional[float] = None
        self.joints: Optional[np.ndarray] = None
        self.next_index = 0
        self.pending = 0

    @property
    def last_time(self) -> float:
        """Grid time of the newest 50 Hz frame."""
        return self.origin + (self.next_index - 1) * DT

    def full(self) -> bool:
        return len(self.frames) == self.frames.maxlen

    def append(self, stamp: float, joints: np.ndarray) -> int:
        """Add a complete sample; return how many 50 Hz frames it completed."""
        if self.stamp is None:
            self.next_index = math.ceil((stamp - self.origin) / DT - _ON_GRID / DT)
            grid = self._grid_until(stamp)
            frames = np.repeat(joints[None], len(grid), axis=0)
        else:
            grid = self._grid_until(stamp)
            weight = ((grid - self.stamp) / (stamp - self.stamp))[:, None, None]
            frames = self.joints + weight * (joints - self.joints)
        self.frames.extend(frames)
        self.next_index += len(grid)
        self.pending += len(grid)
        self.stamp, self.joints = stamp, joints
        return len(grid)

    def _grid_until(self, stamp: float) -> np.ndarray:
        """Grid times from next_index up to stamp (inclusive within _ON_GRID)."""
        last = math.floor((stamp - self.origin + _ON_GRID) / DT)
        return self.origin + np.arange(self.next_index, last + 1) * DT


def fill_missing(joints: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """
    Fill NaN joints from the previous sample, moved with the visible joints.

    Holding the old position alone would leave an occluded hand behind a walking
    person; shifting it by the mean motion of the visible joints keeps it on the body.
    """
    missing = ~np.isfinite(joints).all(axis=1)
    shift = np.mean(joints[~missing] - previous[~missing], axis=0)
    out = joints.copy()
    out[missing] = previous[missing] + shift
    return out


@dataclass
class PersonTracks:
    """
    Histories of every tracked person, all on one 50 Hz grid.

    ``capacity`` is the history length kept (and needed for a forecast); a person is
    due for a forecast once it is full and ``predict_every`` new frames came in.
    """

    capacity: int
    max_gap: float = 0.25
    track_timeout: float = 1.0
    max_persons: int = 8
    predict_every: int = 1
    max_range: float = 50.0  # m from the frame's origin (the sensor) a joint may be

    def __post_init__(self):
        self.tracks: Dict[int, Track] = {}
        self.frame_id: Optional[str] = None
        self.origin: Optional[float] = None
        self.skipped = 0

    def __len__(self) -> int:
        return len(self.tracks)

    def set_frame(self, frame_id: str) -> List[int]:
        """Switch to the frame of new input; a change drops every track (ids returned)."""
        if frame_id == self.frame_id:
            return []
        self.frame_id = frame_id
        return self.drop_all()

    def drop_all(self) -> List[int]:
        """Forget every track (their ids returned) and the grid: input starts anew."""
        dropped = sorted(self.tracks)
        self.tracks.clear()
        self.origin = None
        return dropped

    def add(self, person_id: int, stamp: float, joints: np.ndarray) -> AddResult:
        """Add one person's [17, 3] joints (NaN where unseen) stamped at ``stamp`` s."""
        joints = np.asarray(joints, dtype=float)
        if joints.shape != (NUM_JOINTS, 3):
            raise ValueError(f'expected [{NUM_JOINTS}, 3] joints, got {joints.shape}')
        track = self.tracks.get(person_id)
        reasons = []
        if track is None and len(self.tracks) >= self.max_persons:
            return AddResult(False, 0, (Reason.MAX_PERSONS,))
        if track is not None:
            if stamp == track.stamp:
                return AddResult(False, 0, (Reason.STAMP_DUPLICATE,))
            if stamp < track.stamp:
                return AddResult(False, 0, (Reason.STAMP_BACKWARDS,))
            if stamp - track.stamp > self.max_gap:
                reasons.append(Reason.GAP_RESET)
                del self.tracks[person_id]
                track = None
        joints, filled = self._complete(joints, track)
        if joints is None:
            return AddResult(False, 0, tuple(reasons) + (Reason.NAN_DROPPED,))
        implausible = self._implausible(joints, stamp, track)
        if implausible:
            return AddResult(False, 0, tuple(reasons) + (implausible,))
        if filled:
            reasons.append(Reason.NAN_FILLED)
        if track is None:
            track = self.tracks[person_id] = self._new_track(stamp)
        was_due, before = self._is_due(track), track.pending
        new_frames = track.append(stamp, joints)
        if was_due:  # inference has not taken the due state yet: count due points passed
            self.skipped += (track.pending // self.predict_every
                             - before // self.predict_every)
        return AddResult(True, new_frames, tuple(reasons))

    def _complete(self, joints: np.ndarray, track: Optional[Track]):
        """(joints with holes filled or None to drop the frame, whether it filled)."""
        missing = int((~np.isfinite(joints).all(axis=1)).sum())
        if missing == 0:
            return joints, False
        if missing > MAX_MISSING_SHARE * NUM_JOINTS or track is None:
            return None, False
        return fill_missing(joints, track.joints), True

    def _implausible(self, joints: np.ndarray, stamp: float,
                     track: Optional[Track]) -> Optional[Reason]:
        """Why no person could be at ``joints`` [17, 3] (NaN filled), or None."""
        # The coordinate test first keeps 1e30-sized values out of the squares.
        if np.abs(joints).max() > self.max_range or \
                np.einsum('ij,ij->i', joints, joints).max() > self.max_range ** 2:
            return Reason.FAR_AWAY
        if bone_lengths(joints).max() > MAX_BONE_M:
            return Reason.LONG_BONES
        if track is not None:
            moved = np.linalg.norm(joints.mean(axis=0) - track.joints.mean(axis=0))
            if moved > MAX_JUMP_M + MAX_SPEED_M_S * (stamp - track.stamp):
                return Reason.TOO_FAST
        return None

    def _new_track(self, stamp: float) -> Track:
        if self.origin is None:
            self.origin = stamp
        return Track(self.origin, self.capacity)

    def expire(self, now: float) -> List[int]:
        """Drop persons not seen for more than track_timeout before ``now``; their ids."""
        gone = sorted(pid for pid, track in self.tracks.items()
                      if now - track.stamp > self.track_timeout)
        for pid in gone:
            del self.tracks[pid]
        return gone

    def _is_due(self, track: Track) -> bool:
        return track.full() and track.pending >= self.predict_every

    def take_due(self) -> Due:
        """Copy out the histories due for a forecast; their pending counts restart."""
        ids = tuple(sorted(pid for pid, track in self.tracks.items() if self._is_due(track)))
        chosen = [self.tracks[pid] for pid in ids]
        for track in chosen:
            # Keep the phase: a late take must not stretch the forecast interval.
            track.pending %= self.predict_every
        return Due(ids,
                   np.array([t.frames for t in chosen]).reshape(-1, self.capacity,
                                                                NUM_JOINTS, 3),
                   np.array([t.last_time for t in chosen]),
                   np.array([t.joints for t in chosen]).reshape(-1, NUM_JOINTS, 3))
