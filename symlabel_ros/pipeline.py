# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The forecaster's one path from decoded skeleton messages to what it publishes.

The node and the bag analysis feed every message to ``ForecastPipeline.ingest``, take
the persons due for a forecast with ``take_due`` and turn a forecast into a
``Publication`` (arrays: who, where, when, which labels); ``ros/outputs.py`` builds the
messages of a Publication for both. Everything the pipeline refuses is counted in
``counts`` under the keys of ``tracking.Reason`` and ``Refusal``, and input it doubts
under ``Doubt``'s.

It reads the input frame's up direction from the people in it (``up_axis.UpEstimate``):
with ``up_axis`` 'z' (REP 103) it counts the messages of a frame whose people stand along
another axis (a camera's optical frame); with 'auto' it forecasts in the frame turned so
that their up is +z (``upright_rotation``).

A message's stamp is checked before it touches any history: one stamp far in the future
would otherwise expire every real person and leave a phantom holding a slot.

ROS-free: a header is anything with ``frame_id`` and ``stamp.sec`` / ``stamp.nanosec``.
"""

from collections import Counter
from dataclasses import dataclass, field
import enum
from typing import List, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros.resample import DT, RATE_HZ
from symlabel_ros.tracking import Due, PersonTracks, Reason, RESETS
from symlabel_ros.up_axis import NOT_Z_UP_DEG, rotation_to_z, UpEstimate

NANOSEC_PER_SEC = 1_000_000_000
# Horizons offered (s): forecasts past the trained 1 s settle (body.settle), up to 4 s.
HORIZON_RANGE_S = (0.1, 4.0)
# z: the input frame's up is +z (REP 103); auto: the people's torsos and feet tell it.
UP_AXES = ('z', 'auto')


def horizon_frames(seconds: float) -> int:
    """Return the 50 Hz frames of a horizon in seconds."""
    return int(round(seconds * RATE_HZ))


def horizon_refusal(horizon: float, predict_every: int) -> str:
    """Why a horizon (s) and a forecast every predict_every frames cannot be served, or ''."""
    low, high = HORIZON_RANGE_S
    if not low <= horizon <= high:
        return f'horizon must be {low} to {high} s, got {horizon}'
    if predict_every < 1:
        return f'predict_every must be at least 1, got {predict_every}'
    if predict_every * DT > horizon + 1e-9:
        return (f'predict_every {predict_every} ({predict_every * DT:.2f} s) is longer '
                f'than horizon {horizon:.2f} s: each forecast would run out before the '
                'next one')
    return ''


class Refusal(str, enum.Enum):
    """Whole messages (or forecasts) the pipeline refuses; values are counter keys."""

    STAMP_INVALID = 'stamp_invalid'
    STAMP_JUMP = 'stamp_jump'
    STAMP_AHEAD = 'stamp_ahead_of_clock'
    FRAME_ID_EMPTY = 'frame_id_empty'
    TIMELINE_RESET = 'timeline_reset'
    FORECAST_NOT_FINITE = 'forecast_not_finite'


class Doubt(str, enum.Enum):
    """Messages the pipeline takes but doubts; values are counter keys."""

    NOT_Z_UP = 'input_not_z_up'   # up_axis z, but the people stand along another axis


@dataclass
class Ingested:
    """What one message did: ids whose outputs must go, what it counted, nobody left."""

    vanished: List[int] = field(default_factory=list)
    counted: Counter = field(default_factory=Counter)
    nobody: bool = False
    accepted: bool = False


@dataclass
class Publication:
    """A forecast as published: observed [P, 17, 3], poses [P, H, 17, 3], labels [P, H]."""

    header: object
    ids: Tuple[int, ...]
    observed: np.ndarray
    current_labels: np.ndarray   # [P] the label of the latest observed frame
    poses: np.ndarray
    ahead: np.ndarray            # [P, H] s of each frame after the header stamp
    labels: np.ndarray
    lines: List[str]             # '7: walking -> standing in 0.64 s', one per person
    horizon: float


def stamp_seconds(stamp) -> float:
    """Convert a builtin_interfaces/Time (or anything with sec, nanosec) to seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def seconds_ahead(forecast_times: np.ndarray, grid_times: np.ndarray,
                  stamp: float) -> np.ndarray:
    """
    Return [P, H] seconds of each forecast frame after the header stamp ``stamp``.

    Forecasts start on each person's 50 Hz grid (``grid_times`` [P]), but the outputs
    carry the last observation's stamp, so times are counted from there.
    """
    return forecast_times[None] + (np.asarray(grid_times) - stamp)[:, None]


def label_line(person_id: int, label_names: Sequence[str], current: int,
               future: Sequence[int], times: Sequence[float], max_changes: int = 3) -> str:
    """Write '7: walking -> standing in 0.64 s': current label, forecast changes."""
    parts = [f'{person_id}: {label_names[current]}']
    previous = current
    for label, t in zip(future, times):
        if label != previous and len(parts) <= max_changes:
            parts.append(f'{label_names[label]} in {t:.2f} s')
        previous = label
    return ' -> '.join(parts)


class ForecastPipeline:
    """
    Per-person histories from messages, and forecasts as what to publish.

    ``tracks`` holds the histories (its settings: the node's parameters). A message's
    stamp may jump by ``stamp_tolerance`` s from the stamps before it (a second message
    near the new time confirms a real jump: a restarted tracker, a looped bag) or lie
    that far ahead of the receiver's clock. A live node's outputs without a frame_id
    cannot be placed (TF, RViz): it refuses such input (``require_frame_id``); a
    recording's analysis measures motion against its own future, which needs no frame:
    it counts them and goes on.
    """

    def __init__(self, tracks: PersonTracks, label_names: Sequence[str],
                 stamp_tolerance: float = 1.0, require_frame_id: bool = True,
                 up_axis: str = 'z'):
        if up_axis not in UP_AXES:
            raise ValueError(f'up_axis must be one of {UP_AXES}, got {up_axis!r}')
        self.tracks = tracks
        self.up_axis = up_axis
        self.up = UpEstimate()
        self._up_frame: Optional[str] = None    # the frame_id the estimate belongs to
        self.label_names = tuple(label_names)
        self.stamp_tolerance = stamp_tolerance
        self.require_frame_id = require_frame_id
        self.counts: Counter = Counter()
        self.header = None           # of the newest accepted message: outputs carry it
        self._timeline: Optional[float] = None   # stamp of the newest accepted message
        self._jump: Optional[float] = None       # a stamp off the timeline, unconfirmed

    # --- input ----------------------------------------------------------------------------

    def ingest(self, observation, clock: Optional[float] = None) -> Ingested:
        """
        Add one decoded message (``messages.Observation``) to the histories.

        ``clock`` is the receiver's time in the stamps' time base (the node's ROS
        clock), None or 0 where there is none (bag analysis, sim time before /clock).
        """
        result = Ingested(counted=Counter(observation.rejected))
        header = observation.header
        refusal = None if header is None else self._refusal(header, clock)
        if header is None or refusal is not None:
            if refusal is not None:
                result.counted[refusal.value] += 1
            return self._counted(result)
        if not header.frame_id:   # accepted without one (require_frame_id off): counted
            result.counted[Refusal.FRAME_ID_EMPTY.value] += 1
        stamp = stamp_seconds(header.stamp)
        if self._timeline is not None and abs(stamp - self._timeline) > \
                self.stamp_tolerance:   # a confirmed jump: the old time is gone
            result.counted[Refusal.TIMELINE_RESET.value] += 1
            result.vanished += self.tracks.drop_all()
        self._timeline, self._jump = stamp, None
        dropped = self.tracks.set_frame(header.frame_id)
        if dropped:
            result.counted[Reason.FRAME_RESET.value] += 1
            result.vanished += dropped
        if header.frame_id != self._up_frame:
            self.up.reset()
            self._up_frame = header.frame_id
        taken = {}
        for person_id, joints in observation.bodies.items():
            added = self.tracks.add(person_id, stamp, joints)
            if added.accepted:
                result.accepted = True
                taken[person_id] = joints
            for reason in added.reasons:
                result.counted[reason.value] += 1
                if reason in RESETS:
                    result.vanished.append(person_id)
        if result.accepted:
            self.header = header
            self.up.add(stamp, taken)
            if self.up_axis == 'z' and (self.up.off_z_deg() or 0.0) > NOT_Z_UP_DEG:
                result.counted[Doubt.NOT_Z_UP.value] += 1
        expired = self.tracks.expire(stamp)
        if expired:
            result.counted[Reason.EXPIRED.value] += len(expired)
            result.vanished += expired
        result.nobody = not self.tracks.tracks
        return self._counted(result)

    def _refusal(self, header, clock: Optional[float]) -> Optional[Refusal]:
        """Why a message's header cannot be believed, or None."""
        if not 0 <= header.stamp.nanosec < NANOSEC_PER_SEC:
            return Refusal.STAMP_INVALID
        if not header.frame_id and self.require_frame_id:
            return Refusal.FRAME_ID_EMPTY
        stamp, tolerance = stamp_seconds(header.stamp), self.stamp_tolerance
        if clock and stamp - clock > tolerance:
            return Refusal.STAMP_AHEAD
        if self._timeline is None or abs(stamp - self._timeline) <= tolerance:
            return None
        if self._jump is not None and abs(stamp - self._jump) <= tolerance:
            return None   # the second message at the new time: ingest resets the tracks
        self._jump = stamp
        return Refusal.STAMP_JUMP

    def _counted(self, result: Ingested) -> Ingested:
        self.counts.update(result.counted)
        return result

    def expire(self, now: float) -> List[int]:
        """Drop persons unseen for track_timeout before ``now`` (stamp time); their ids."""
        gone = self.tracks.expire(now)
        if gone:
            self.counts[Reason.EXPIRED.value] += len(gone)
        return gone

    def upright_rotation(self) -> Optional[np.ndarray]:
        """Return the rotation [3, 3] that turns the people's up into +z (auto), or None."""
        up = self.up.up if self.up_axis == 'auto' else None
        return None if up is None else rotation_to_z(up)

    def take_due(self) -> Tuple[object, Due]:
        """Return the header outputs carry and the persons due for a forecast."""
        return self.header, self.tracks.take_due()

    # --- output ---------------------------------------------------------------------------

    def publication(self, header, ids: Sequence[int], grid_times: np.ndarray,
                    observed: np.ndarray, forecast, horizon: float) -> Optional[Publication]:
        """
        Turn the forecast of persons ``ids`` into what is published; None if none is left.

        A forecast with a non-finite value (never seen, but the cloud must never carry
        one) is dropped and counted.
        """
        finite = np.isfinite(forecast.poses).all(axis=(1, 2, 3))
        if not finite.all():
            self.counts[Refusal.FORECAST_NOT_FINITE.value] += int((~finite).sum())
            if not finite.any():
                return None
            keep = np.flatnonzero(finite)
            ids, grid_times, observed = ([ids[k] for k in keep], np.asarray(grid_times)[keep],
                                         np.asarray(observed)[keep])
            forecast = forecast.rows(keep)
        ahead = seconds_ahead(forecast.times, grid_times, stamp_seconds(header.stamp))
        current = forecast.observed_labels[:, -1]
        lines = [label_line(pid, self.label_names, now, future, times)
                 for pid, now, future, times in zip(ids, current, forecast.labels, ahead)]
        return Publication(header, tuple(ids), np.asarray(observed), current, forecast.poses,
                           ahead, forecast.labels, lines, horizon)


# Every counter key of the pipeline (for diagnostics that list them all).
COUNT_KEYS = (tuple(r.value for r in Reason) + tuple(r.value for r in Refusal)
              + tuple(d.value for d in Doubt))
