# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Labels against no labels over seeds: ``python -m symlabel_ros.evaluation.seeds RUN...``.

Each RUN is one seed's ``symlabel_eval --json`` report holding both the model
(``symlabel``) and its ablation (``symlabel_no_labels``), trained with the same seed.
Per protocol, frame and horizon it prints both errors as mean and range over the seeds,
the labels' gain on each seed (percent of the ablation's error, positive: labels ahead),
and a verdict: a gain counts only where every seed agrees on its sign; otherwise it is
within the spread between seeds. It also prints the label forecaster's scores per seed.

``--method NAME`` instead prints one method's errors over the runs (mean, range and each
run), for runs that trained one model each, such as the warm-up sweep's seeds. With
``--sweep`` the runs are a sweep's (warm-up w, clusters k, label schemes), grouped by the
setting their file names start with (``w12_seed1_strided.json``: w = 12;
``gait_seed1_validation.json``: gait): one row per setting, the
method's mean (range) over its runs at the claim horizons of every split and protocol.
With ``--robust`` the runs are robust-protocol reports (draws of its random changes, or
seeds): labels against no labels at 1 s under each change, mean gain, range and verdict
(with ``--method``, that method's errors over the runs instead).

A report's errors are the mean over its actions of the per-action means, so an action of
a few windows weighs as much as one of hundreds; ``--by-window`` weights each action by its
windows instead (the mean over windows), to show how much a verdict rests on small actions.
"""

import argparse
import json
from pathlib import Path
import re
from typing import Dict, List, Sequence

import numpy as np

from symlabel_ros.evaluation.methods import ABLATION_METHOD, MODEL_METHOD
from symlabel_ros.tables import markdown_table

FRAMES = (('world', 'World frame'), ('local', 'Pelvis-relative'))
# The horizons of the paper's claims (labels help most at long horizons), per protocol.
CLAIM_HORIZONS_MS = {'strided': (560, 1000), 'long': (2000, 4000)}


def weight_by_window(report: dict) -> None:
    """Replace each method's errors, in place, by the mean over windows of its per-action ones."""
    counts = report.get('windows_per_action')
    if not counts or any('per_action' not in m for m in report['methods'].values()):
        raise ValueError('--by-window needs the per-action errors of a strided or long report')
    total = sum(counts.values())
    for scores in report['methods'].values():
        for frame, _ in FRAMES:
            scores[frame] = list(sum(np.asarray(scores['per_action'][action][frame]) * n
                                     for action, n in counts.items()) / total)


def read_runs(paths: Sequence[Path], methods: Sequence[str] = (MODEL_METHOD, ABLATION_METHOD),
              by_window: bool = False) -> Dict[str, List[dict]]:
    """
    Read one report per seed, grouped by protocol; refuse a report without the methods.

    ``by_window``: errors weighted by each action's windows (``weight_by_window``).
    """
    runs: Dict[str, List[dict]] = {}
    for path in paths:
        report = json.loads(Path(path).read_text())
        if 'methods' not in report:
            raise ValueError(f'{path} is no strided or long report (robust ones: --robust)')
        if by_window:
            weight_by_window(report)
        missing = [m for m in methods if m not in report['methods']]
        if missing:
            both = ' (--methods symlabel,symlabel_no_labels --ablation FILE)' \
                if len(methods) > 1 else ''
            raise ValueError(f'{path} has no {", ".join(missing)}: evaluate '
                             f'{", ".join(methods)}{both}')
        report['file'] = Path(path).name
        runs.setdefault(report['protocol'], []).append(report)
    for protocol, reports in runs.items():
        if len({tuple(r['horizons_ms']) for r in reports}) > 1:
            raise ValueError(f'the {protocol} reports disagree on their horizons')
    return runs


def errors(reports: Sequence[dict], method: str, frame: str) -> np.ndarray:
    """Return a method's MPJPE [seeds, horizons] in one frame."""
    return np.array([r['methods'][method][frame] for r in reports])


def gain_pct(model: np.ndarray, ablation: np.ndarray) -> np.ndarray:
    """Percent of the ablation's error the labels save (positive: labels ahead)."""
    return 100.0 * (ablation - model) / np.maximum(ablation, 1e-9)


def gains(reports: Sequence[dict], frame: str) -> np.ndarray:
    """Percent of the ablation's error the labels save, [seeds, horizons]."""
    return gain_pct(*(errors(reports, m, frame) for m in (MODEL_METHOD, ABLATION_METHOD)))


def verdict(seed_gains: np.ndarray, run: str = 'seed') -> str:
    """Say which side every seed (``run``) agrees on, or that the gain is within the spread."""
    if (seed_gains > 0).all():
        return f'labels ahead on every {run}'
    if (seed_gains < 0).all():
        return f'ablation ahead on every {run}'
    return f'within the {run} spread'


def _mean_range(values: np.ndarray) -> str:
    return f'{values.mean():.1f} ({values.min():.1f}-{values.max():.1f})'


def error_table(reports: Sequence[dict], frame: str) -> List[str]:
    """Per horizon: both errors over the seeds, each seed's gain, their mean, the verdict."""
    model, ablation = (errors(reports, m, frame) for m in (MODEL_METHOD, ABLATION_METHOD))
    gain = gains(reports, frame)
    rows = [[ms, _mean_range(model[:, h]), _mean_range(ablation[:, h]),
             ' / '.join(f'{g:+.1f}' for g in gain[:, h]), f'{gain[:, h].mean():+.1f}',
             verdict(gain[:, h])]
            for h, ms in enumerate(reports[0]['horizons_ms'])]
    return markdown_table(['horizon (ms)', 'labels: mean (range) mm', 'no labels: mean (range) mm',
                           'gain per seed %', 'mean gain %', 'verdict'], rows, 'rrrrrl')


def label_table(reports: Sequence[dict]) -> List[str]:
    """Tabulate the label forecaster per run: accuracy 0-1 s, repeating, recall, precision."""
    rows = []
    for report in reports:
        labels = report['methods'][MODEL_METHOD]['labels']
        changes = labels['transitions_1s']
        rows.append([report['file'], f'{labels["forecast_accuracy_1s"]:.3f}',
                     f'{labels["repeat_last_accuracy_1s"]:.3f}',
                     f'{changes["recall"]:.2f}', f'{changes["precision"]:.2f}'])
    return markdown_table(['run', 'f_F accuracy 0-1 s', 'repeating the last label', 'recall',
                           'precision'], rows, 'lrrrr')


def _claim_order(item) -> int:
    order = list(CLAIM_HORIZONS_MS)
    return order.index(item[0]) if item[0] in order else len(order)


def verdict_table(runs: Dict[str, List[dict]]) -> List[str]:
    """One row per claim horizon and frame: both means, the mean gain, the verdict."""
    rows = []
    for protocol, reports in sorted(runs.items(), key=_claim_order):
        horizons = reports[0]['horizons_ms']
        for ms in CLAIM_HORIZONS_MS.get(protocol, horizons):
            h = horizons.index(ms)
            for frame, title in FRAMES:
                model, ablation = (errors(reports, m, frame)[:, h].mean()
                                   for m in (MODEL_METHOD, ABLATION_METHOD))
                gain = gains(reports, frame)[:, h]
                rows.append([f'{ms} ms ({protocol}, {len(reports)} seeds)', title,
                             f'{model:.1f}', f'{ablation:.1f}', f'{gain.mean():+.1f}',
                             verdict(gain)])
    return markdown_table(['horizon', 'frame', 'labels mm', 'no labels mm', 'mean gain %',
                           'verdict'], rows, 'llrrrl')


def report(runs: Dict[str, List[dict]]) -> str:
    """Make the Markdown of every protocol's comparison."""
    lines = ['# Labels against no labels over seeds', '', '## Verdict', '']
    lines += verdict_table(runs)
    for protocol, reports in sorted(runs.items(), key=_claim_order):
        lines += ['', f'## Protocol {protocol}: {reports[0]["windows"]} windows, '
                  f'{len(reports)} seeds', '',
                  'Gains per seed in the order ' + ', '.join(r['file'] for r in reports) + '.']
        for frame, title in FRAMES:
            lines += ['', f'### {title}', ''] + error_table(reports, frame)
        lines += ['', '### Label forecaster', ''] + label_table(reports)
    return '\n'.join(lines) + '\n'


def read_robust(paths: Sequence[Path]) -> List[dict]:
    """Read robust-protocol reports (draws or seeds); refuse any other report."""
    reports = [json.loads(Path(path).read_text()) for path in paths]
    if any(r.get('protocol') != 'robust' for r in reports):
        raise ValueError('--robust takes symlabel_eval --protocol robust reports')
    return reports


def _robust_methods(reports: Sequence[dict], change: str, wanted: Sequence[str]) -> List[dict]:
    """Each report's methods under ``change``; refuse a report without a wanted one."""
    methods = [r['changes'][change]['methods'] for r in reports]
    if any(m not in ms for ms in methods for m in wanted):
        raise ValueError(f'a report has no {" or ".join(wanted)} under {change!r}')
    return methods


def robust_spread_table(paths: Sequence[Path], method: str) -> List[str]:
    """One method at 1 s under each change of robust reports: mean (range) over the runs."""
    reports = read_robust(paths)
    rows = []
    for change in reports[0]['changes']:
        methods = _robust_methods(reports, change, (method,))
        rows.append([change] + [_mean_range(np.array([ms[method][frame][-1] for ms in methods]))
                                for frame, _ in FRAMES])
    return markdown_table(['change', f'{method} world at 1 s: mean (range) mm',
                           f'{method} pelvis-relative at 1 s: mean (range) mm'], rows, 'lrr')


def robust_table(paths: Sequence[Path]) -> List[str]:
    """
    Labels against no labels at 1 s under each change of robust reports (draws or seeds).

    Per change and frame: both errors' means over the runs, the labels' mean gain % with
    its range, and whether every run agrees on its sign.
    """
    reports = read_robust(paths)
    rows = []
    for change in reports[0]['changes']:
        methods = _robust_methods(reports, change, (MODEL_METHOD, ABLATION_METHOD))
        for frame, title in FRAMES:
            model, ablation = (np.array([ms[m][frame][-1] for ms in methods])
                               for m in (MODEL_METHOD, ABLATION_METHOD))
            gain = gain_pct(model, ablation)
            rows.append([change, title, f'{model.mean():.1f}', f'{ablation.mean():.1f}',
                         f'{gain.mean():+.1f} ({gain.min():+.1f} to {gain.max():+.1f})',
                         verdict(np.round(gain, 1), 'run')])
    return markdown_table(['change', 'frame', 'labels mm', 'no labels mm',
                           f'gain % over {len(reports)} runs', 'verdict'], rows, 'llrrrl')


def _spread_cells(values: np.ndarray) -> List[str]:
    """Mean (range) and each run's value of one horizon's errors over the runs."""
    return [_mean_range(values), ' / '.join(f'{v:.1f}' for v in values)]


def spread_report(runs: Dict[str, List[dict]], method: str) -> str:
    """Make the Markdown of one method's errors over the runs: mean (range), each run."""
    lines = [f'# {method} over {max(len(r) for r in runs.values())} runs']
    for protocol, reports in sorted(runs.items(), key=_claim_order):
        lines += ['', f'## Protocol {protocol}: {reports[0]["windows"]} windows', '',
                  'Runs in the order ' + ', '.join(r['file'] for r in reports) + '.', '']
        world, local = (errors(reports, method, frame) for frame, _ in FRAMES)
        rows = [[ms] + _spread_cells(world[:, h]) + _spread_cells(local[:, h])
                for h, ms in enumerate(reports[0]['horizons_ms'])]
        lines += markdown_table(['horizon (ms)', 'world: mean (range) mm', 'world per run',
                                 'local: mean (range) mm', 'local per run'], rows, 'rrrrr')
    return '\n'.join(lines) + '\n'


def setting_of(path: Path) -> str:
    """
    Return the sweep setting a run's file name starts with.

    ``k8_seed1.json``: k = 8; a name before ``_seed`` (``gait_seed1.json``: gait), a
    label scheme compared beside the k of its clusters.
    """
    name = Path(path).name
    numbered = re.match(r'([a-z]+)(\d+)', name)
    if numbered:
        return f'{numbered.group(1)} = {numbered.group(2)}'
    named = re.match(r'([a-z][a-z_]*?)_seed\d', name) or re.fullmatch(r'([a-z][a-z_]*)', name)
    if not named:
        raise ValueError(f"{path}: a sweep run's name starts with its setting (w12_..., "
                         'k8_..., gait_seed1...)')
    return named.group(1)


def _setting_order(setting: str):
    """Numbered settings (k = 4, w = 12) by their number, then named ones by name."""
    number = setting.split(' = ')
    return (0, int(number[1]), '') if len(number) == 2 else (1, 0, setting)


def group_by_setting(paths: Sequence[Path], named: Sequence[Sequence[str]] = ()
                     ) -> Dict[str, List[Path]]:
    """
    Group sweep runs by their setting, numbered settings in the order of their number.

    ``named`` adds runs whose names do not say it, as (setting, file, ...) lists: the
    bundled model's reports, e.g. ('w24', 'results/eval.json').
    """
    groups: Dict[str, List[Path]] = {}
    for path in paths:
        groups.setdefault(setting_of(path), []).append(Path(path))
    for setting, *more in named:
        groups.setdefault(setting_of(setting), []).extend(Path(p) for p in more)
    return dict(sorted(groups.items(), key=lambda item: _setting_order(item[0])))


def sweep_values(groups: Dict[str, Sequence[Path]], method: str, by_window: bool = False
                 ) -> Dict[str, Dict[tuple, np.ndarray]]:
    """Per setting: the method's errors over its runs, by (split, protocol, ms, frame)."""
    values: Dict[str, Dict[tuple, np.ndarray]] = {}
    for setting, paths in groups.items():
        values[setting] = {}
        for protocol, reports in read_runs(paths, [method], by_window).items():
            for split in sorted({r.get('split', '') for r in reports}):
                chosen = [r for r in reports if r.get('split', '') == split]
                horizons = chosen[0]['horizons_ms']
                for ms in CLAIM_HORIZONS_MS.get(protocol, horizons):
                    for frame, _ in FRAMES:
                        values[setting][(split, protocol, ms, frame)] = errors(
                            chosen, method, frame)[:, horizons.index(ms)]
    return values


def sweep_table(values: Dict[str, Dict[tuple, np.ndarray]]) -> List[str]:
    """One row per setting of ``sweep_values``: mean (range) over its runs per column."""
    columns = sorted({key for row in values.values() for key in row},
                     key=lambda k: (k[0] != 'validation', _claim_order(k[1:]), k[2],
                                    [f for f, _ in FRAMES].index(k[3])))
    rows = [[setting, '/'.join(str(n) for n in sorted({len(v) for v in row.values()}))]
            + [_mean_range(row[key]) if key in row else '' for key in columns]
            for setting, row in values.items()]
    headers = ['setting', 'runs'] + [f'{split} {ms} ms {frame} ({protocol})'
                                     for split, protocol, ms, frame in columns]
    return markdown_table(headers, rows, 'lr' + 'r' * len(columns))


def sweep_verdicts(values: Dict[str, Dict[tuple, np.ndarray]], split: str = 'test',
                   ms: int = 1000) -> List[str]:
    """
    Say per frame which setting of ``sweep_values`` is best at ``ms`` (strided).

    A setting is behind on every run where its best run is worse than the best setting's
    worst run; otherwise it is within the spread between runs.
    """
    lines = []
    for frame, title in FRAMES:
        key = (split, 'strided', ms, frame)
        scored = {s: v[key] for s, v in values.items() if key in v}
        if not scored:
            continue
        best = min(scored, key=lambda s: scored[s].mean())
        behind = [s for s in scored if s != best and scored[s].min() > scored[best].max()]
        close = [s for s in scored if s not in behind and s != best]
        lines.append(f'{title} at {ms} ms ({split}): best {best}, '
                     f'{_mean_range(scored[best])} mm; within the spread between runs: '
                     f'{", ".join(close) or "none"}; behind on every run: '
                     f'{", ".join(behind) or "none"}.')
    return lines


def main(argv=None) -> int:
    """Print (and optionally write) the comparison of labels and ablation over seeds."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('runs', nargs='+', type=Path,
                        help='symlabel_eval --json reports, one per seed')
    parser.add_argument('--method', help='one method over the runs instead of labels '
                        'against the ablation (e.g. symlabel)')
    parser.add_argument('--sweep', action='store_true',
                        help='runs of a sweep, grouped by the setting their names start with '
                             '(w0_..., k8_..., gait_seed1_...): one row per setting '
                             '(--method, default symlabel)')
    parser.add_argument('--named', nargs='+', action='append', default=[],
                        metavar=('SETTING', 'RUN'),
                        help='with --sweep: runs of SETTING (e.g. w24) whose names do not say it')
    parser.add_argument('--robust', action='store_true',
                        help='runs of the robust protocol (draws or seeds): labels against '
                             'no labels at 1 s under each change (--method: one method '
                             'over the runs)')
    parser.add_argument('--by-window', action='store_true',
                        help='errors as the mean over windows, not over actions (not with '
                             '--robust)')
    parser.add_argument('--markdown', type=Path, help='write the tables here too')
    args = parser.parse_args(argv)
    if args.robust and args.by_window:
        parser.error('--by-window is for strided and long reports, not --robust')
    try:
        if args.robust:
            table = (robust_spread_table(args.runs, args.method) if args.method
                     else robust_table(args.runs))
            text = '\n'.join(table) + '\n'
        elif args.sweep:
            values = sweep_values(group_by_setting(args.runs, args.named),
                                  args.method or MODEL_METHOD, args.by_window)
            splits = sorted({key[0] for row in values.values() for key in row},
                            key=lambda split: split != 'test')
            lines = sweep_table(values) + [''] + [
                line for split in splits for line in sweep_verdicts(values, split)]
            text = '\n'.join(lines) + '\n'
        else:
            runs = read_runs(args.runs, [args.method] if args.method else
                             (MODEL_METHOD, ABLATION_METHOD), args.by_window)
            text = spread_report(runs, args.method) if args.method else report(runs)
    except (OSError, ValueError, KeyError) as error:
        parser.error(str(error))
    print(text, end='')
    if args.markdown:
        args.markdown.write_text(text)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
