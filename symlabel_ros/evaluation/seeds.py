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
run), for runs that trained one model each, such as the warm-up sweep's seeds.
"""

import argparse
import json
from pathlib import Path
from typing import Dict, List, Sequence

import numpy as np

from symlabel_ros.evaluation.methods import ABLATION_METHOD, MODEL_METHOD
from symlabel_ros.tables import markdown_table

FRAMES = (('world', 'World frame'), ('local', 'Pelvis-relative'))
# The horizons of the paper's claims (labels help most at long horizons), per protocol.
CLAIM_HORIZONS_MS = {'strided': (560, 1000), 'long': (2000, 4000)}


def read_runs(paths: Sequence[Path], methods: Sequence[str] = (MODEL_METHOD, ABLATION_METHOD)
              ) -> Dict[str, List[dict]]:
    """Read one report per seed, grouped by protocol; refuse a report without the methods."""
    runs: Dict[str, List[dict]] = {}
    for path in paths:
        report = json.loads(Path(path).read_text())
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


def gains(reports: Sequence[dict], frame: str) -> np.ndarray:
    """Percent of the ablation's error the labels save, [seeds, horizons]."""
    model, ablation = (errors(reports, m, frame) for m in (MODEL_METHOD, ABLATION_METHOD))
    return 100.0 * (ablation - model) / ablation


def verdict(seed_gains: np.ndarray) -> str:
    """Say which side every seed agrees on, or that the gain is within the seed spread."""
    if (seed_gains > 0).all():
        return 'labels ahead on every seed'
    if (seed_gains < 0).all():
        return 'ablation ahead on every seed'
    return 'within the seed spread'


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


def main(argv=None) -> int:
    """Print (and optionally write) the comparison of labels and ablation over seeds."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('runs', nargs='+', type=Path,
                        help='symlabel_eval --json reports, one per seed')
    parser.add_argument('--method', help='one method over the runs instead of labels '
                        'against the ablation (e.g. symlabel)')
    parser.add_argument('--markdown', type=Path, help='write the tables here too')
    args = parser.parse_args(argv)
    try:
        runs = read_runs(args.runs, [args.method] if args.method else
                         (MODEL_METHOD, ABLATION_METHOD))
    except (OSError, ValueError, KeyError) as error:
        parser.error(str(error))
    text = spread_report(runs, args.method) if args.method else report(runs)
    print(text, end='')
    if args.markdown:
        args.markdown.write_text(text)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
