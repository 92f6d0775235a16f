# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Collision anticipation: predicted separation between people and a robot, a speed scale.

The robot is a set of spheres and capsules (segments with a radius) in the forecast's
frame. For every forecast point (person, joint, time ahead) the distance to the robot's
surface is taken; per person and overall come the minimum predicted separation within a
look-ahead, the earliest time a joint enters the stop distance (time to contact), the
closest pair (joint, robot part), and a speed scale in [0, 1] in the manner of speed
and separation monitoring (ISO/TS 15066):

    ramp(d)  = clip((d - stop_distance) / (slow_distance - stop_distance), 0, 1)
    w(t)     = 1 for t <= reaction_time, then falling linearly to far_weight at lookahead
    scale    = min over predicted points within the look-ahead of 1 - w(t) (1 - ramp(d))

So the scale is 1 when nothing is predicted inside slow_distance, 0 when a joint is
inside stop_distance now or is predicted there within the reaction time; it falls as
the predicted separation shrinks and as that separation comes sooner. It is not a
certified safety function.
"""

from dataclasses import dataclass
from typing import Dict, Optional, Sequence

import numpy as np

from symlabel_ros.skeleton import JOINT_NAMES


class GeometryError(ValueError):
    """Robot geometry that does not describe spheres and capsules."""


@dataclass(frozen=True)
class RobotGeometry:
    """Spheres [S, 4] (x y z r) and capsules [C, 7] (x1 y1 z1 x2 y2 z2 r), metres."""

    spheres: np.ndarray
    capsules: np.ndarray

    @classmethod
    def from_flat(cls, spheres: Sequence[float] = (),
                  capsules: Sequence[float] = ()) -> 'RobotGeometry':
        """Geometry from flat parameter arrays: 4 numbers a sphere, 7 a capsule."""
        spheres = np.asarray(spheres, dtype=float).reshape(-1)
        capsules = np.asarray(capsules, dtype=float).reshape(-1)
        if spheres.size % 4 or capsules.size % 7:
            raise GeometryError(f'spheres need 4 numbers each (x y z r), got '
                                f'{spheres.size}; capsules 7 (x1 y1 z1 x2 y2 z2 r), got '
                                f'{capsules.size}')
        out = cls(spheres.reshape(-1, 4), capsules.reshape(-1, 7))
        radii = np.concatenate([out.spheres[:, 3], out.capsules[:, 6]])
        if not np.isfinite(np.concatenate([spheres, capsules])).all() or (radii < 0).any():
            raise GeometryError('robot geometry must be finite with radii >= 0')
        return out

    @classmethod
    def from_link_points(cls, points: np.ndarray, radius: float) -> 'RobotGeometry':
        """Make capsules of ``radius`` between consecutive link points [K, 3] of an arm."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if len(points) == 1:
            return cls(np.append(points[0], radius)[None], np.zeros((0, 7)))
        ends = np.concatenate([points[:-1], points[1:], np.full((len(points) - 1, 1), radius)],
                              axis=1)
        return cls(np.zeros((0, 4)), ends)

    def merged(self, other: 'RobotGeometry') -> 'RobotGeometry':
        return RobotGeometry(np.concatenate([self.spheres, other.spheres]),
                             np.concatenate([self.capsules, other.capsules]))

    @property
    def parts(self) -> int:
        return len(self.spheres) + len(self.capsules)

    def part_name(self, index: int) -> str:
        if index < len(self.spheres):
            return f'sphere {index}'
        return f'capsule {index - len(self.spheres)}'

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Distances [N, parts] from points [N, 3] to each part's surface (< 0 inside)."""
        return self._surface_distances(points).T

    def _surface_distances(self, points: np.ndarray) -> np.ndarray:
        """
        Distances [parts, N] from points [N, 3] to each part's surface.

        Squared distances are expanded into dot products (|p - c|^2 = p.p - 2 c.p + c.c),
        so that every part costs one matrix product over all points, and worked in place
        in float32 about the robot's centre (exact to 0.1 mm within 20 m of it); parts
        run along the first axis, so that reductions over them are row operations.
        """
        centre = self._centre
        p = np.ascontiguousarray((np.asarray(points, dtype=float).reshape(-1, 3)
                                  - centre).T, dtype=np.float32)
        squares = np.einsum('ij,ij->j', p, p)
        rows = []
        if len(self.spheres):
            centres = (self.spheres[:, :3] - centre).astype(np.float32)
            rows.append(_squared_from(centres, p, squares))
        if len(self.capsules):
            a = (self.capsules[:, :3] - centre).astype(np.float32)
            ab = (self.capsules[:, 3:6] - self.capsules[:, :3]).astype(np.float32)
            length2 = np.maximum((ab * ab).sum(1), 1e-12)[:, None]
            along = ab @ p
            along -= (a * ab).sum(1)[:, None]                            # (p - a).ab
            t = np.clip(along / length2, 0.0, 1.0)
            to_segment = _squared_from(a, p, squares)                     # |p - a|^2
            to_segment -= 2.0 * t * along
            to_segment += t * t * length2
            rows.append(to_segment)
        out = np.concatenate(rows)
        np.maximum(out, 0.0, out=out)
        np.sqrt(out, out=out)
        out -= np.concatenate([self.spheres[:, 3], self.capsules[:, 6]])[:, None].astype(
            np.float32)
        return out

    @property
    def _centre(self) -> np.ndarray:
        """Return the mean of the parts' ends: the origin of the float32 arithmetic."""
        ends = np.concatenate([self.spheres[:, :3], self.capsules[:, :3],
                               self.capsules[:, 3:6]])
        return ends.mean(0) if len(ends) else np.zeros(3)

    def nearest(self, points: np.ndarray):
        """Distances [parts, N] of points [N, 3], and each point's nearest one [N]."""
        distances = self._surface_distances(points)
        return distances, distances.min(axis=0).astype(float)


def _squared_from(centres: np.ndarray, p: np.ndarray, squares: np.ndarray) -> np.ndarray:
    """|p - c|^2 [C, N] for centres [C, 3] and points p [3, N] with p.p = squares [N]."""
    out = centres @ p
    out *= -2.0
    out += squares
    out += (centres * centres).sum(1)[:, None]
    return out


@dataclass(frozen=True)
class GuardLimits:
    """Distances (m) and times (s) of the speed law."""

    stop_distance: float = 0.3
    slow_distance: float = 1.0
    lookahead: float = 1.0
    reaction_time: float = 0.25
    far_weight: float = 0.5

    def __post_init__(self):
        if not 0.0 <= self.stop_distance < self.slow_distance:
            raise ValueError('need 0 <= stop_distance < slow_distance')
        if self.lookahead <= 0.0 or not 0.0 <= self.reaction_time <= self.lookahead:
            raise ValueError('need lookahead > 0 and 0 <= reaction_time <= lookahead')
        if not 0.0 <= self.far_weight <= 1.0:
            raise ValueError('far_weight must be in 0..1')

    def urgency(self, times: np.ndarray) -> np.ndarray:
        """w(t): 1 up to the reaction time, then linearly down to far_weight at lookahead."""
        span = max(self.lookahead - self.reaction_time, 1e-9)
        late = np.clip((np.asarray(times) - self.reaction_time) / span, 0.0, 1.0)
        return 1.0 - (1.0 - self.far_weight) * late

    def ramp(self, distance: np.ndarray) -> np.ndarray:
        return np.clip((np.asarray(distance) - self.stop_distance)
                       / (self.slow_distance - self.stop_distance), 0.0, 1.0)


@dataclass
class PersonRisk:
    """One person's predicted separation from the robot within the look-ahead."""

    person: int
    min_distance: float
    min_distance_time: float
    time_to_contact: float          # +inf: nothing predicted within stop_distance
    joint: str
    part: str
    closest_point: np.ndarray       # [3] the person's joint at its closest
    speed_scale: float


@dataclass
class Assessment:
    """Every person's risk and the overall figures the robot acts on."""

    persons: Dict[int, PersonRisk]
    min_distance: float             # +inf: nobody in view
    time_to_contact: float
    speed_scale: float

    @property
    def state(self) -> str:
        """'stop', 'slow' or 'clear' (staleness is the guard node's to judge)."""
        if self.speed_scale <= 0.0:
            return 'stop'
        return 'slow' if self.speed_scale < 1.0 else 'clear'


def point_scales(nearest: np.ndarray, times: np.ndarray, limits: GuardLimits) -> np.ndarray:
    """Return the speed law of each point: its separation ``nearest`` at ``times`` ahead."""
    return 1.0 - limits.urgency(times) * (1.0 - limits.ramp(nearest))


def assess(points: np.ndarray, times: np.ndarray, persons: np.ndarray, joints: np.ndarray,
           robot: RobotGeometry, limits: GuardLimits,
           joint_names: Optional[Sequence[str]] = None) -> Assessment:
    """
    Assess forecast points [N, 3] at ``times`` [N] ahead (0 = now) of ``persons`` [N].

    ``joints`` [N] are canonical joint indices. Points beyond the look-ahead are ignored;
    with nobody in view (or no robot part) the speed scale is 1.
    """
    names = joint_names or JOINT_NAMES
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    times, persons, joints = (np.asarray(x).reshape(-1) for x in (times, persons, joints))
    inside = times <= limits.lookahead + 1e-9
    if not inside.all():
        points, times, persons, joints = (x[inside] for x in (points, times, persons, joints))
    if not len(points) or not robot.parts:
        return Assessment({}, float('inf'), float('inf'), 1.0)
    if np.any(persons[1:] < persons[:-1]):          # the forecaster sends persons in order
        order = np.argsort(persons, kind='stable')
        points, times, persons, joints = (x[order] for x in (points, times, persons, joints))
    distances, nearest = robot.nearest(points)
    scales = point_scales(nearest, times, limits)
    contact = np.where(nearest < limits.stop_distance, times, np.inf)
    starts = np.flatnonzero(np.r_[True, persons[1:] != persons[:-1]])
    ends = np.r_[starts[1:], len(persons)]
    lowest_scale = np.minimum.reduceat(scales, starts)
    first_contact = np.minimum.reduceat(contact, starts)
    risks = {}
    for k, (start, end) in enumerate(zip(starts, ends)):
        best = start + int(nearest[start:end].argmin())
        risks[int(persons[start])] = PersonRisk(
            int(persons[start]), float(nearest[best]), float(times[best]),
            float(first_contact[k]), names[int(joints[best])],
            robot.part_name(int(distances[:, best].argmin())), points[best].copy(),
            float(lowest_scale[k]))
    return Assessment(risks, min(r.min_distance for r in risks.values()),
                      float(first_contact.min()), float(lowest_scale.min()))
