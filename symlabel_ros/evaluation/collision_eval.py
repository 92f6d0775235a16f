# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
What forecasting is worth to a robot: the guard's warnings on real motion.

``symlabel_eval --protocol collision``. Every CMU test clip is streamed as the node sees
it (a forecast every ``STEP`` frames from the last second of motion). A robot sphere is
placed on the person's later path and another beside it (a scripted, reproducible set:
``scenarios``). At every step the guard's speed law (``collision.point_scales``) runs on the
forecast of each method: the model, zero velocity, constant velocity, and the true
future as the best any forecast can do. Scored against what the person then did:

- an event is the person's actual separation from the sphere falling below
  ``slow_distance`` after at least a look-ahead outside it; its lead time is how long
  the guard had been warning (speed scale < 1) without a break when it happened;
- a false alarm is a warning step after which the person stays outside
  ``slow_distance`` for the whole look-ahead;
- a contact is the actual separation reaching 0; it counts as stopped in time when the
  scale reached 0 before it.
"""

from dataclasses import dataclass
from typing import Dict, List, Sequence

import numpy as np

from symlabel_ros import dataset
from symlabel_ros.collision import GuardLimits, point_scales, RobotGeometry
from symlabel_ros.resample import RATE_HZ
from symlabel_ros.skeleton import JOINT_INDEX
from symlabel_ros.tables import markdown_table

STEP = 2                       # frames between forecasts (25 Hz)
SPHERE_RADIUS = 0.15
SPHERE_HEIGHT = 1.0            # m above the person's floor
BESIDE_M = 1.0                 # lateral offset of the sphere beside the path
# Where the spheres sit: at the person's pelvis this share of the way through the
# monitored part of a clip (after the first second of history), a few frames early.
PATH_SHARES = (0.5, 1.0)
END_MARGIN = 3


@dataclass(frozen=True)
class Scenario:
    """One clip and one robot sphere."""

    sequence: int
    name: str
    action: str
    placement: str              # 'on path' or 'beside path'
    sphere: tuple               # x, y, z, r


def scenarios(sequences: Sequence[dataset.Sequence50], history: int) -> List[Scenario]:
    """Spheres on and beside each clip's path, at fixed shares of the clip."""
    out = []
    pelvis = JOINT_INDEX['pelvis']
    for i, seq in enumerate(sequences):
        frames = len(seq.joints)
        if frames < history + RATE_HZ:
            continue
        floor = seq.joints[..., 2].min()
        for share in PATH_SHARES:
            k = int(history + share * (frames - history)) - END_MARGIN
            at = seq.joints[k, pelvis]
            heading = seq.joints[min(k + 5, frames - 1), pelvis] - seq.joints[k - 5, pelvis]
            heading[2] = 0.0
            norm = np.linalg.norm(heading)
            left = (np.array([-heading[1], heading[0], 0.0]) / norm if norm > 1e-3
                    else np.array([0.0, 1.0, 0.0]))
            for placement, offset in (('on path', 0.0), ('beside path', BESIDE_M)):
                centre = at + offset * left
                centre[2] = floor + SPHERE_HEIGHT
                out.append(Scenario(i, seq.name, seq.action, placement,
                                    tuple(centre.tolist()) + (SPHERE_RADIUS,)))
    return out


def _separation(joints: np.ndarray, robot: RobotGeometry) -> np.ndarray:
    """Actual separation [F] of a person's joints [F, 17, 3] from the robot."""
    return robot.distances(joints.reshape(-1, 3)).min(1).reshape(len(joints), -1).min(1)


def stream(method, seq: dataset.Sequence50, history: int, horizon: int, batch: int = 64):
    """
    Return (frames [S], poses [S, 1 + horizon, 17, 3]) of ``method`` along one clip.

    A forecast every STEP frames, as the node makes them, each led by the current pose
    (t = 0), as the forecaster's cloud carries it.
    """
    ends = np.arange(history, len(seq.joints) + 1, STEP)       # forecast from frames < end
    parts = []
    for start in range(0, len(ends), batch):
        chunk = ends[start:start + batch]
        observed = np.stack([seq.joints[e - history:e] for e in chunk])
        parts.append(np.concatenate([observed[:, -1:],
                                     method(observed, horizon, seq, chunk)], axis=1))
    return ends - 1, np.concatenate(parts)


def assess_forecasts(poses: np.ndarray, robot: RobotGeometry, limits: GuardLimits):
    """
    Run the guard on S one-person forecasts [S, 1 + H, 17, 3] (now, then 50 Hz frames).

    Returns each one's speed scale and predicted minimum separation [S], as
    ``collision.assess`` gives them for one forecast.
    """
    count, frames, joints = poses.shape[:3]
    times = np.arange(frames) / RATE_HZ
    inside = times <= limits.lookahead + 1e-9
    if not robot.parts:
        return np.ones(count), np.full(count, np.inf)
    _, nearest = robot.nearest(poses[:, inside].reshape(-1, 3))
    nearest = nearest.reshape(count, -1)
    scales = point_scales(nearest, np.repeat(times[inside], joints), limits)
    return scales.min(axis=1), nearest.min(axis=1)


def score(frames: np.ndarray, scales: np.ndarray, separation: np.ndarray,
          limits: GuardLimits, sample_s: float = 1.0 / RATE_HZ, step: int = STEP,
          full_lookahead: bool = True) -> Dict:
    """
    Events with their lead times, false alarms and contacts of one person's stream.

    ``separation`` is sampled every ``sample_s``; ``frames`` index it, one guard step
    (``step`` samples apart) each, with the guard's ``scales``. With ``full_lookahead``
    an event counts only after a whole look-ahead of monitoring outside the slow
    distance (leads are not cut short by the stream's start); without it, after any
    (a recording: the lead is then at most the time monitored).
    """
    ahead = int(round(limits.lookahead / sample_s))
    warning = scales < 1.0
    future_min = np.array([separation[f:f + ahead + 1].min() for f in frames])
    false_alarms = int((warning & (future_min >= limits.slow_distance)).sum())
    inside = separation < limits.slow_distance
    leads = []
    for f in np.flatnonzero(inside[1:] & ~inside[:-1]) + 1:
        if (full_lookahead and f - ahead < frames[0]) or f <= frames[0] \
                or inside[max(f - ahead, frames[0]):f].any():
            continue            # not a clean approach: too early, or just left the zone
        before = frames <= f
        run = 0
        for w in warning[before][::-1]:
            if not w:
                break
            run += 1
        leads.append(run * step * sample_s)
    contacts = stopped = 0
    touching = np.flatnonzero(separation <= 0.0)
    if len(touching) and touching[0] >= frames[0]:
        contacts = 1
        stopped = int((scales[frames < touching[0]] <= 0.0).any())
    return {'leads': leads, 'false_alarms': false_alarms, 'warnings': int(warning.sum()),
            'steps': len(frames), 'contacts': contacts, 'stopped': stopped}


def evaluate(sequences: Sequence[dataset.Sequence50], methods: Dict[str, object],
             limits: GuardLimits, history: int = 50) -> Dict:
    """Score every method on every scenario; totals per method and per placement."""
    horizon = int(round(limits.lookahead * RATE_HZ))
    cases = scenarios(sequences, history)
    report = {'limits': limits.__dict__, 'step_s': STEP / RATE_HZ,
              'scenarios': len(cases), 'methods': {}}
    for name, method in methods.items():
        totals: Dict[str, Dict] = {}
        streams: Dict[int, tuple] = {}          # each clip forecast once, for its spheres
        for case in cases:
            seq = sequences[case.sequence]
            if case.sequence not in streams:
                streams[case.sequence] = stream(method, seq, history, horizon)
            frames, poses = streams[case.sequence]
            robot = RobotGeometry.from_flat(spheres=case.sphere)
            scales = assess_forecasts(poses, robot, limits)[0]
            result = score(frames, scales, _separation(seq.joints, robot), limits)
            for key in ('all', case.action, f'{case.action}, {case.placement}'):
                _add(totals.setdefault(key, {}), result)
        report['methods'][name] = {key: _summary(t) for key, t in totals.items()}
    return report


def _add(total: Dict, result: Dict) -> None:
    for key, value in result.items():
        total[key] = total.get(key, [] if key == 'leads' else 0) + value


def _summary(total: Dict) -> Dict:
    leads = np.array(total['leads'])
    return {
        'events': int(len(leads)),
        'median_lead_s': round(float(np.median(leads)), 3) if len(leads) else None,
        'warned_0_4_s_ahead': round(float((leads >= 0.4).mean()), 3) if len(leads) else None,
        'false_alarm_share': round(total['false_alarms'] / max(total['warnings'], 1), 3),
        'false_warning_time_share': round(total['false_alarms'] / max(total['steps'], 1), 3),
        'contacts': total['contacts'],
        'stopped_before_contact': total['stopped'],
    }


def markdown(report: Dict) -> str:
    """Render the collision report: every method per group of clips, one table."""
    limits = report['limits']
    out = ['# symlabel_eval: protocol collision', '',
           f'{report["scenarios"]} scenarios (CMU test clips, a sphere of radius '
           f'{SPHERE_RADIUS} m on and {BESIDE_M} m beside each path, twice a clip); a '
           f'forecast every {report["step_s"]:.2f} s; stop {limits["stop_distance"]} m, '
           f'slow {limits["slow_distance"]} m, look-ahead {limits["lookahead"]} s, reaction '
           f'{limits["reaction_time"]} s. Lead: how long the guard had warned when the '
           'person came within the slow distance; a false alarm: a warning step after '
           'which the person stayed outside it for the look-ahead.', '']
    groups = list(next(iter(report['methods'].values())))
    rows = [[group, name, row['events'], _cell(row['median_lead_s']),
             _cell(row['warned_0_4_s_ahead']), _cell(row['false_alarm_share']),
             _cell(row['false_warning_time_share']), row['contacts'],
             row['stopped_before_contact']]
            for group in groups for name, entry in report['methods'].items()
            for row in [entry[group]]]
    out += markdown_table(['clips', 'method', 'events', 'median lead (s)',
                           'warned >= 0.4 s ahead', 'false alarms (share of warnings)',
                           'time in false warning', 'contacts', 'stopped before contact'],
                          rows, 'llrrrrrrr')
    return '\n'.join(out) + '\n'


def forecasting(method):
    """Adapt a Predictor-like method (``forecast(history, frames).poses``) to the stream."""
    def forecast(observed, horizon, seq, ends):
        return np.asarray(method.forecast(observed, horizon).poses)
    return forecast


def true_future(observed, horizon, seq, ends):
    """Return what the person then did (the last frame held past the clip's end)."""
    index = np.minimum(ends[:, None] + np.arange(horizon)[None], len(seq.joints) - 1)
    return seq.joints[index]


def _cell(value) -> str:
    return '-' if value is None else f'{value:.2f}'


class StreamGuard:
    """
    The guard along a recording (``symlabel_bag analyze --robot``).

    Per person, at each forecast: the speed scale the guard would have published, the
    predicted minimum separation and the actual one.
    """

    def __init__(self, robot: RobotGeometry, limits: GuardLimits):
        self.robot, self.limits = robot, limits
        self.rows: List[tuple] = []

    def add(self, stamps, persons, current: np.ndarray, forecast: np.ndarray) -> None:
        """Add N forecasts [N, H, 17, 3] made from the current poses [N, 17, 3]."""
        current = np.asarray(current)
        scales, predicted = assess_forecasts(
            np.concatenate([current[:, None], forecast], axis=1), self.robot, self.limits)
        actual = _separation(current, self.robot)
        self.rows += [(float(stamp), int(person), float(scale), float(near), float(now))
                      for stamp, person, scale, near, now in zip(stamps, persons, scales,
                                                                 predicted, actual)]

    def summary(self, step_s: float) -> Dict:
        """Per person and overall: events, lead times, false alarms, contacts."""
        rows = np.array(self.rows, dtype=float).reshape(-1, 5)
        persons, total = {}, {}
        for person in np.unique(rows[:, 1]).astype(int):
            mine = rows[rows[:, 1] == person]
            mine = mine[np.argsort(mine[:, 0])]
            result = score(np.arange(len(mine)), mine[:, 2], mine[:, 4], self.limits,
                           sample_s=step_s, step=1, full_lookahead=False)
            persons[str(person)] = _summary(result)
            _add(total, result)
        return {'limits': self.limits.__dict__, 'robot_parts': self.robot.parts,
                'all': _summary(total) if total else None, 'persons': persons}

    def plot(self, path) -> None:
        """Actual and predicted separation and the speed scale over time, per person."""
        import matplotlib
        matplotlib.use('Agg')
        from matplotlib import pyplot
        rows = np.array(self.rows, dtype=float).reshape(-1, 5)
        figure, (top, bottom) = pyplot.subplots(2, 1, figsize=(10, 5.5), sharex=True)
        for person in np.unique(rows[:, 1]).astype(int):
            mine = rows[rows[:, 1] == person]
            mine = mine[np.argsort(mine[:, 0])]
            line, = top.plot(mine[:, 0], mine[:, 4], label=f'person {person}: actual')
            top.plot(mine[:, 0], mine[:, 3], '--', color=line.get_color(),
                     label=f'person {person}: predicted minimum within '
                           f'{self.limits.lookahead:g} s')
            bottom.plot(mine[:, 0], mine[:, 2], color=line.get_color(),
                        label=f'person {person}')
        for distance, name in ((self.limits.slow_distance, 'slow'),
                               (self.limits.stop_distance, 'stop')):
            top.axhline(distance, color='grey', lw=0.8, ls=':')
            top.text(rows[:, 0].min(), distance, f' {name} {distance:g} m', va='bottom',
                     fontsize=8, color='grey')
        top.set_ylabel('separation from the robot (m)')
        top.set_ylim(bottom=min(0.0, rows[:, 3].min()))
        top.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize=8)
        bottom.set_ylabel('speed scale')
        bottom.set_ylim(-0.05, 1.05)
        bottom.set_xlabel('time in the recording (s)')
        bottom.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize=8)
        top.set_title('Guard: separation of the nearest joint, and the speed scale it gives')
        figure.tight_layout()
        figure.savefig(path, dpi=100)
        pyplot.close(figure)


def load_robot(path):
    """
    Read robot geometry and guard limits from a YAML file.

    The guard's parameter file (its ``ros__parameters``, e.g. config/guard.yaml) or plain
    keys: spheres, capsules, stop_distance, slow_distance, lookahead, reaction_time.
    """
    import yaml
    from pathlib import Path
    data = yaml.safe_load(Path(path).read_text()) or {}
    for value in data.values():       # a ROS parameter file: /**: ros__parameters: ...
        if isinstance(value, dict) and 'ros__parameters' in value:
            data = value['ros__parameters']
            break

    def flat(name):
        values = list(data.get(name, []))
        return [] if values == [0.0] else values
    robot = RobotGeometry.from_flat(flat('spheres'), flat('capsules'))
    defaults = GuardLimits()
    limits = GuardLimits(*(float(data.get(k, getattr(defaults, k))) for k in
                           ('stop_distance', 'slow_distance', 'lookahead', 'reaction_time')))
    return robot, limits
