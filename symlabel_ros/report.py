# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Forecast analysis reports: per-horizon errors, label timelines, plots (no ROS).

A ``Collector`` takes forecasts and the recording's own future batch by batch and
keeps, per forecast, who, when, the current label and the error of every future frame
(plus the worst few forecasts for a plot). ``write_report`` turns the resulting
``Analysis`` into report.json, report.md and PNG plots (matplotlib figures drawn by the
Agg canvas: no display, no pyplot state). Times are seconds from the recording's start.
"""

from dataclasses import dataclass, field
import json
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
import numpy as np

from symlabel_ros.figures import draw_side_view
from symlabel_ros.metrics import horizon_index, HORIZONS_MS, label_forecast_scores, mpjpe
from symlabel_ros.model_frame import ModelFrame
from symlabel_ros.resample import DT, RATE_HZ
from symlabel_ros.skeleton import JOINT_INDEX
from symlabel_ros.tables import markdown_table

WORST_COUNT = 3
WORST_SEPARATION_S = 1.0
WORST_BUCKET_S = WORST_SEPARATION_S / 2  # the worst forecast of each is kept in memory
PLOTS = ('error_vs_horizon.png', 'labels_over_time.png', 'worst_forecasts.png')
ERROR_FRAME = ("world: joint positions in the recording's frame, the person's own travel "
               'included (not pelvis-relative)')
_PELVIS = JOINT_INDEX['pelvis']


@dataclass
class Moment:
    """One forecast kept for the plot of the worst ones."""

    person: int
    stamp: float
    label: int              # current label id (last observed frame)
    error: float            # MPJPE over the whole horizon (m)
    observed: np.ndarray    # [17, 3] the last observed pose
    forecast: np.ndarray    # [H, 17, 3]
    truth: np.ndarray       # [H, 17, 3]


@dataclass
class Analysis:
    """Every forecast's stamp, person, current label and MPJPE per future frame."""

    stamps: np.ndarray      # [N] s, the observation each forecast was made at
    persons: np.ndarray     # [N] person ids
    labels: np.ndarray      # [N] current label id (last observed frame)
    errors: np.ndarray      # [N, H] m, NaN where the recording has no future left
    label_names: Sequence[str]
    step: float             # s between two forecasts of one person
    worst: List[Moment]
    info: Dict = field(default_factory=dict)


class Collector:
    """
    Gathers forecasts batch by batch; keeps the worst one per person and half second.

    Only those few forecasts stay in memory, so long recordings fit.
    """

    def __init__(self):
        self.rows: List[tuple] = []
        self.candidates: Dict[tuple, Moment] = {}

    def add(self, stamps, persons, labels, observed, forecast, truth) -> np.ndarray:
        """Add N forecasts [N, H, 17, 3] and their truth; return their errors [N, H]."""
        errors = mpjpe(forecast, truth)
        self.rows.append((np.asarray(stamps, float), np.asarray(persons, int),
                          np.asarray(labels, int), errors))
        for i in np.flatnonzero(np.isfinite(errors).all(axis=1)):
            moment = Moment(int(persons[i]), float(stamps[i]), int(labels[i]),
                            float(errors[i].mean()), observed[i], forecast[i], truth[i])
            key = (moment.person, int(np.floor(moment.stamp / WORST_BUCKET_S)))
            if key not in self.candidates or moment.error > self.candidates[key].error:
                self.candidates[key] = moment
        return errors

    def worst(self) -> List[Moment]:
        """Pick the worst forecasts with a complete future, a second apart per person."""
        chosen: List[Moment] = []
        for moment in sorted(self.candidates.values(), key=lambda m: -m.error):
            if all(moment.person != other.person
                   or abs(moment.stamp - other.stamp) >= WORST_SEPARATION_S
                   for other in chosen):
                chosen.append(moment)
        return chosen[:WORST_COUNT]

    def analysis(self, label_names: Sequence[str], step: float, info: Dict) -> Analysis:
        """Everything added so far; ValueError if nothing was."""
        if not self.rows:
            raise ValueError('no forecasts to report')
        stamps, persons, labels, errors = (np.concatenate(c) for c in zip(*self.rows))
        return Analysis(stamps, persons, labels, errors, label_names, step, self.worst(),
                        info)


class LabelForecasts:
    """
    The forecast labels of a recording, scored against what each person then did.

    What they then did: f_L's label of each later frame, as the forecast made at that
    frame read it (the current label). With a stride, those are known at every
    stride-th frame, and the forecast is scored at those frames only.
    """

    def __init__(self):
        self.current: Dict[tuple, int] = {}   # (track key, grid frame) -> f_L's label
        self.rows: List[tuple] = []

    def add(self, keys, frames, current, predicted) -> None:
        """Add forecasts: track keys, grid frames [N], current labels [N], future [N, H]."""
        for key, frame, now, future in zip(keys, frames, current, predicted):
            self.current[(key, int(frame))] = int(now)
            self.rows.append((key, int(frame), int(now), np.asarray(future, np.int16)))

    def score(self, stride: int) -> Optional[Dict]:
        """Return frame accuracy against repeating the current label, and the changes."""
        if not self.rows:
            return None
        horizon = len(self.rows[0][3])
        offsets = np.arange(stride - 1, horizon, stride)   # future frames known later
        if not len(offsets):
            return None
        now = np.array([r[2] for r in self.rows])
        predicted = np.stack([r[3][offsets] for r in self.rows])
        truth = np.array([[self.current.get((key, frame + 1 + k), -1) for k in offsets]
                          for key, frame, _, _ in self.rows])
        scores = label_forecast_scores(predicted, now, truth, now, RATE_HZ / stride)
        return {'forecasts_scored': int((truth >= 0).all(1).sum()), **scores,
                'accuracy': _rounded(scores['accuracy']),
                'repeat_last_accuracy': _rounded(scores['repeat_last_accuracy'])}


def _rounded(value: float) -> Optional[float]:
    return None if not np.isfinite(value) else round(float(value), 4)


def horizon_table(errors: np.ndarray) -> List[Dict]:
    """
    Average the MPJPE (mm) at the standard horizons that lie within the forecast.

    As in symlabel_eval: the error AT a horizon's frame (metrics.horizon_index).
    """
    rows = []
    for ms in HORIZONS_MS:
        index = horizon_index(ms)
        if index >= errors.shape[1]:
            continue
        column = errors[:, index]
        known = np.isfinite(column)
        value = float(column[known].mean() * 1000.0) if known.any() else None
        rows.append({'horizon_ms': ms, 'frame': index + 1, 'mpjpe_mm': value,
                     'windows': int(known.sum())})
    return rows


def grouped_tables(analysis: Analysis, keys: np.ndarray, names) -> List[Dict]:
    """Tabulate the horizons for every group of forecasts (a person, a current label)."""
    return [{'group': names(key), 'forecasts': int((keys == key).sum()),
             'mpjpe_mm': horizon_table(analysis.errors[keys == key])}
            for key in np.unique(keys)]


def label_timeline(analysis: Analysis) -> List[Dict]:
    """
    Split each person's current label into runs: person, label, start, end (s).

    A run ends where the next one starts (input stamps jitter around the forecast
    step, so adding the step to the last stamp could overlap it); the last one a step
    after its last forecast.
    """
    runs = []
    for person in np.unique(analysis.persons):
        mine = np.flatnonzero(analysis.persons == person)
        mine = mine[np.argsort(analysis.stamps[mine])]
        chunks = np.split(mine, np.flatnonzero(np.diff(analysis.labels[mine])) + 1)
        for chunk, following in zip(chunks, chunks[1:] + [None]):
            end = (analysis.stamps[following[0]] if following is not None
                   else analysis.stamps[chunk[-1]] + analysis.step)
            runs.append({'person': int(person),
                         'label': analysis.label_names[analysis.labels[chunk[0]]],
                         'start': float(analysis.stamps[chunk[0]]), 'end': float(end)})
    return runs


def label_statistics(analysis: Analysis, timeline: List[Dict]) -> Dict:
    """Share of person-time per label and the number of label changes."""
    counts = np.bincount(analysis.labels, minlength=len(analysis.label_names))
    share = counts / max(counts.sum(), 1)
    persons = {run['person'] for run in timeline}
    return {
        'share': {name: float(s) for name, s in zip(analysis.label_names, share)},
        'seconds': {name: float(c * analysis.step)
                    for name, c in zip(analysis.label_names, counts)},
        'changes': len(timeline) - len(persons),
    }


def summarize(analysis: Analysis) -> Dict:
    """Everything report.json holds."""
    timeline = label_timeline(analysis)
    return {
        **analysis.info,
        'forecasts': int(len(analysis.stamps)),
        'persons': sorted(int(p) for p in np.unique(analysis.persons)),
        'horizon_s': analysis.errors.shape[1] * DT,
        'error_frame': ERROR_FRAME,
        'mpjpe_mm': horizon_table(analysis.errors),
        'mpjpe_mm_by_person': grouped_tables(analysis, analysis.persons, int),
        'mpjpe_mm_by_label': grouped_tables(analysis, analysis.labels,
                                            lambda k: analysis.label_names[k]),
        'labels': {'names': list(analysis.label_names),
                   **label_statistics(analysis, timeline),
                   'timeline': timeline},
        'worst': [{'person': m.person, 'stamp': m.stamp,
                   'label': analysis.label_names[m.label], 'mpjpe_mm': m.error * 1000.0}
                  for m in analysis.worst],
        'plots': list(PLOTS),
    }


def write_report(out_dir, analysis: Analysis) -> Dict:
    """Write report.json, report.md and the plots into out_dir; return the summary."""
    out_dir = Path(out_dir)
    summary = summarize(analysis)
    (out_dir / 'report.json').write_text(json.dumps(summary, indent=2) + '\n')
    (out_dir / 'report.md').write_text(markdown(summary))
    plot_errors(out_dir / PLOTS[0], analysis.errors)
    plot_labels(out_dir / PLOTS[1], summary['labels'])
    plot_worst(out_dir / PLOTS[2], analysis.worst, analysis.label_names)
    return summary


def _fmt(value, spec: str = '.1f') -> str:
    return 'n/a' if value is None else format(value, spec)


def markdown(summary: Dict) -> str:
    """Render the summary as the human-readable report."""
    lines = [f'# Forecast analysis of {summary.get("bag", "a recording")}', '']
    lines += [f'- {key}: {summary[key]}' for key in
              ('topic', 'input_format', 'frame_id', 'duration_s', 'input_messages',
               'input_problems', 'up_axis', 'stride', 'model', 'device', 'speed_frames_per_s')
              if key in summary]
    lines += [f'- forecasts: {summary["forecasts"]} of persons {summary["persons"]}, '
              f'horizon {summary["horizon_s"]:.2f} s', '',
              "## MPJPE against the recording's own future", '',
              f'Frame: {summary["error_frame"]}.', '']
    lines += markdown_table(['horizon (ms)', 'MPJPE (mm)', 'forecasts'],
                            [[r['horizon_ms'], _fmt(r['mpjpe_mm']), r['windows']]
                             for r in summary['mpjpe_mm']], 'rrr')
    for title, key in (('person', 'mpjpe_mm_by_person'),
                       ('current label', 'mpjpe_mm_by_label')):
        lines += _grouped_markdown(title, summary[key], summary['mpjpe_mm'])
    labels = summary['labels']
    lines += ['', '## Labels', '', f'{labels["changes"]} label changes.', '']
    lines += markdown_table(['label', 'share', 'seconds'],
                            [[name, f'{labels["share"][name]:.1%}',
                              f'{labels["seconds"][name]:.2f}']
                             for name in labels['names'] if labels['share'][name] > 0.0],
                            'lrr')
    lines += _label_forecast_markdown(summary.get('label_forecasts'))
    lines += ['', '### Timeline', '']
    lines += markdown_table(['person', 'label', 'from (s)', 'to (s)'],
                            [[r['person'], r['label'], f'{r["start"]:.2f}', f'{r["end"]:.2f}']
                             for r in labels['timeline']], 'rlrr')
    lines += ['', '## Worst forecasts', '']
    lines += markdown_table(['person', 'stamp (s)', 'label then',
                             'MPJPE over the horizon (mm)'],
                            [[w['person'], f'{w["stamp"]:.2f}', w['label'],
                              f'{w["mpjpe_mm"]:.1f}'] for w in summary['worst']], 'rrlr')
    if 'collision' in summary:
        lines += _collision_markdown(summary['collision'])
    lines += [''] + [f'![{name}]({name})' for name in summary['plots']]
    return '\n'.join(lines) + '\n'


def _label_forecast_markdown(scores: Optional[Dict]) -> List[str]:
    """Render how the forecast labels did against what the persons then did."""
    if not scores or not scores['forecasts_scored']:
        return []
    return ['', '### Forecast labels against what the person then did', '',
            "The truth: f_L's label of each later frame (the current label of the forecast "
            f'made there); {scores["forecasts_scored"]} forecasts with a known future. A '
            'change: the label leaves the current one within the horizon.', ''] + \
        markdown_table(['frame accuracy', 'repeating the current label', 'forecasts with a '
                        'change', 'changes announced (recall)', 'announced changes that came '
                        '(precision)', 'forecasts without a change that announced one '
                        '(false alarms)', 'timing error (s)'],
                       [[_fmt(scores['accuracy'], '.3f'),
                         _fmt(scores['repeat_last_accuracy'], '.3f'),
                         _fmt(scores['windows_changing'], '.3f'), _fmt(scores['recall'], '.2f'),
                         _fmt(scores['precision'], '.2f'), _fmt(scores['false_alarms'], '.2f'),
                         _fmt(scores['timing_error_s'], '.2f')]], 'rrrrrrr')


def _collision_markdown(collision: Dict) -> List[str]:
    """Render the guard's view of the recording (``symlabel_bag analyze --robot``)."""
    limits = collision['limits']
    lines = ['', '## Collision anticipation (the guard)', '',
             f'Robot of {collision["robot_parts"]} parts from {collision["robot_file"]}; stop '
             f'{limits["stop_distance"]} m, slow {limits["slow_distance"]} m, look-ahead '
             f'{limits["lookahead"]} s. An event: the person came within the slow distance; '
             'its lead: how long the guard had warned then. A false alarm: a warning after '
             'which the person stayed outside the slow distance for the look-ahead.', '']
    rows = dict(collision['persons'], all=collision['all'])
    lines += markdown_table(
        ['person', 'events', 'median lead (s)', 'warned >= 0.4 s ahead',
         'false alarms (share of warnings)', 'contacts', 'stopped before contact'],
        [[name, row['events'], _fmt(row['median_lead_s'], '.2f'),
          _fmt(row['warned_0_4_s_ahead'], '.2f'), f'{row["false_alarm_share"]:.2f}',
          row['contacts'], row['stopped_before_contact']] for name, row in rows.items()],
        'lrrrrrr')
    return lines + ['', f'![separation]({collision["plot"]})']


def _grouped_markdown(title: str, groups: List[Dict], overall: List[Dict]) -> List[str]:
    """Render MPJPE (mm) by group: a row per group, a column per horizon."""
    horizons = [r['horizon_ms'] for r in overall]
    return ['', f'### By {title}', ''] + markdown_table(
        [title, 'forecasts'] + [f'{h} ms' for h in horizons],
        [[group['group'], group['forecasts']] + [_fmt(r['mpjpe_mm']) for r in group['mpjpe_mm']]
         for group in groups], 'lr' + 'r' * len(horizons))


def plot_errors(path, errors: np.ndarray) -> None:
    """MPJPE against the horizon, every 50 Hz frame, standard horizons marked."""
    known = np.isfinite(errors)
    counts = known.sum(axis=0)
    mean = np.where(counts > 0, np.where(known, errors, 0.0).sum(axis=0)
                    / np.maximum(counts, 1), np.nan) * 1000.0
    times_ms = np.arange(1, errors.shape[1] + 1) * DT * 1000.0
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    ax.plot(times_ms, mean, color='tab:blue')
    for row in horizon_table(errors):
        if row['mpjpe_mm'] is not None:
            ax.plot(row['horizon_ms'], row['mpjpe_mm'], 'o', color='tab:red')
            ax.annotate(f'{row["mpjpe_mm"]:.0f}', (row['horizon_ms'], row['mpjpe_mm']),
                        textcoords='offset points', xytext=(0, 6), ha='center')
    ax.set(xlabel='horizon (ms)', ylabel='MPJPE (mm), world frame',
           title="Error against horizon (against the recording's own future)")
    ax.grid(alpha=0.3)
    _save(fig, path)


def plot_labels(path, labels: Dict) -> None:
    """Plot the current label of each person over time as coloured bands."""
    names = labels['names']
    colours = matplotlib.colormaps['tab20'].resampled(max(len(names), 1))
    persons = sorted({run['person'] for run in labels['timeline']})
    fig = Figure(figsize=(8, 1.0 + 0.6 * max(len(persons), 1)))
    ax = fig.subplots()
    for row, person in enumerate(persons):
        for run in (r for r in labels['timeline'] if r['person'] == person):
            ax.broken_barh([(run['start'], run['end'] - run['start'])], (row - 0.4, 0.8),
                           color=colours(names.index(run['label'])))
    used = [n for n in names if labels['share'][n] > 0.0]
    ax.legend(handles=[Rectangle((0, 0), 1, 1, color=colours(names.index(n)))
                       for n in used], labels=used, loc='upper left',
              bbox_to_anchor=(1.0, 1.0), fontsize='small')
    ax.set_yticks(range(len(persons)), [f'person {p}' for p in persons])
    ax.set(xlabel="time since the recording's start (s)", title='Current label over time')
    _save(fig, path)


def plot_worst(path, worst: Sequence[Moment], label_names: Sequence[str]) -> None:
    """
    Forecast (red) against truth (black) of the worst forecasts.

    Top: the pelvis path seen from above; bottom: the skeleton at the end of the
    horizon seen from the side; both in the person's heading-aligned frame.
    """
    columns = max(len(worst), 1)
    fig = Figure(figsize=(4 * columns, 7))
    axes = fig.subplots(2, columns, squeeze=False)
    for (top, side), moment in zip(axes.T, worst):
        frame = ModelFrame.from_pose(moment.observed[None])
        for poses, colour, name in ((moment.truth, 'black', 'truth'),
                                    (moment.forecast, 'tab:red', 'forecast')):
            local = frame.to_model(poses[None])[0]
            top.plot(local[:, _PELVIS, 0], local[:, _PELVIS, 1], color=colour, label=name)
            draw_side_view(side, local[-1], colour)
        top.set(title=f'person {moment.person} at {moment.stamp:.2f} s, '
                f'{label_names[moment.label]}\n{moment.error * 1000:.0f} mm over the horizon',
                xlabel='forward (m)', ylabel='left (m)')
        top.axis('equal')
        top.legend(fontsize='small')
        side.set(title=f'skeleton at +{len(moment.forecast) * DT:.2f} s', xlabel='forward (m)',
                 ylabel='up (m)')
        side.autoscale()
        side.axis('equal')
    if not worst:
        axes[0, 0].text(0.5, 0.5, 'no forecast with a complete future', ha='center')
    fig.suptitle('Worst forecasts, red, against what happened, black. Top: the pelvis path '
                 'over the horizon from above; bottom: the skeleton at its end from the side '
                 "(the person's heading-aligned frame at the forecast)", fontsize='small',
                 wrap=True)
    _save(fig, path)


def _save(fig: Figure, path) -> None:
    FigureCanvasAgg(fig)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
