# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``python -m symlabel_ros.bench.compare``: this checkout's speed against another's.

On a shared or loaded machine two benchmark runs minutes apart differ by more than a
change does. So both checkouts are measured in turn for several rounds, the order swapped
every round, and each case is reported as the median over rounds of both and their
ratio (this checkout / baseline; below 1: faster). The baseline is a folder with a built
checkout (``--baseline``) or a git revision (``--baseline-rev``), checked out into a
temporary worktree with its GRU loops compiled there. Two sections:

- ``forecast`` (the default): ``Predictor.forecast``, each checkout with its bundled
  weights, one thread, the same CMU walking. The timer (``forecast_timer``) uses only
  what every version of the Predictor has, so any revision can be the baseline.
- ``node``: the node of each checkout, end to end as ``symlabel_bench``'s node section
  runs it (this checkout's publisher and subscribers for both, every output subscribed,
  k4a markers of real CMU walking): publication latency median and p99, and the CPU of
  the node's process tree. The node starts as ``python -m symlabel_ros.ros.node`` from
  the checkout's folder, which every revision has.
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
from typing import Callable, Dict, List, Sequence

import numpy as np

from symlabel_ros import dataset
from symlabel_ros.bench import forecast_timer, motion, proc
from symlabel_ros.bench.cli import default_domain_id, OUTPUT

HERE = Path(__file__).resolve().parents[2]   # this checkout's root
MOTION_FRAMES = 400


FORECAST_MEASURE = ("each figure is the median over rounds of the case's median "
                    'forecast time (`Predictor.forecast`, bundled weights, one thread)')
NODE_MEASURE = ('each figure is the median over rounds of what one run of the node gave '
                "(the node of each checkout with its bundled weights, symlabel_bench's "
                'node rows: k4a markers of CMU walking, every output subscribed)')


def case_medians(results: Dict) -> Dict[str, float]:
    """Return each case's median (ms) of a timer's JSON, by a readable key."""
    return {f"forecast persons={row['persons']} horizon={row['horizon_s']:g}s":
            row['median_ms'] for row in results['rows']}


def node_figures(rows: Sequence[Dict]) -> Dict[str, float]:
    """Return the figures of node rows (``node_bench.node_rows``), by a readable key."""
    figures = {}
    for row in rows:
        case = f"node persons={row['persons']} {row['rate_hz']:g}Hz"
        latency = row.get('latency_to_publication', {})
        for name in ('median_ms', 'p99_ms'):
            if name in latency:
                figures[f'{case} publication {name[:-3]} ms'] = latency[name]
        if row.get('node_cpu_percent') is not None:
            figures[f'{case} CPU %'] = row['node_cpu_percent']
    return figures


def compare(baseline_runs: Sequence[Dict[str, float]],
            current_runs: Sequence[Dict[str, float]]) -> List[Dict]:
    """Rows per case both sides measured: median and range over rounds, the medians' ratio."""
    every = list(baseline_runs) + list(current_runs)
    rows = []
    for key in [k for k in baseline_runs[0] if all(k in run for run in every)]:
        base = [float(run[key]) for run in baseline_runs]
        current = [float(run[key]) for run in current_runs]
        middle = float(np.median(base)), float(np.median(current))
        rows.append({'case': key, 'baseline': middle[0], 'current': middle[1],
                     'ratio': middle[1] / middle[0] if middle[0] > 0 else float('nan'),
                     'baseline_range': [min(base), max(base)],
                     'current_range': [min(current), max(current)]})
    return rows


def _with_range(row: Dict, side: str) -> str:
    low, high = row[f'{side}_range']
    return f'{row[side]:.3f} ({low:.3f}-{high:.3f})'


def markdown(rows: Sequence[Dict], rounds: int, baseline: str, note: str = '',
             measure: str = FORECAST_MEASURE) -> str:
    """Return the comparison as a markdown page, with the median ratio over cases."""
    ratios = [row['ratio'] for row in rows if np.isfinite(row['ratio'])]
    lines = ['# Speed against a baseline', '']
    if note:
        lines += [note, '']
    lines += [f'Baseline: {baseline}; {rounds} rounds, alternating which runs first; '
              f'{measure}.', '',
              '| case | baseline (range over rounds) | this checkout (range) | ratio |',
              '| --- | ---: | ---: | ---: |']
    lines += [f"| {row['case']} | {_with_range(row, 'baseline')} | "
              f"{_with_range(row, 'current')} | {row['ratio']:.3f} |" for row in rows]
    if ratios:
        lines += ['', f'Median ratio over {len(ratios)} cases: {np.median(ratios):.3f} '
                  f'(range {min(ratios):.3f}-{max(ratios):.3f}).']
    return '\n'.join(lines)


def _time_checkout(tree: Path, history: Path, args, out: Path) -> Dict[str, float]:
    """Run the timer with the package of ``tree`` first on the path."""
    env = dict(os.environ, OMP_NUM_THREADS='1', PYTHONPATH=proc.path_with_first(tree))
    subprocess.run([sys.executable, forecast_timer.__file__, '--history', str(history),
                    '--persons', args.persons, '--horizons', args.horizons,
                    '--repeats', str(args.repeats), '--json', str(out)],
                   env=env, cwd=tree, check=True)
    return case_medians(json.loads(out.read_text()))


def _run_node(tree: Path, args, clips) -> Dict[str, float]:
    """One run of the node of ``tree``: a row per person count at --rate."""
    from symlabel_ros.ros import node_bench  # ROS only where the node runs
    rows = node_bench.node_rows(clips, [int(n) for n in args.persons.split(',')],
                                [args.rate], args.seconds, args.domain_id, log=_log,
                                checkout=tree)
    return node_figures(rows)


def _log(text: str) -> None:
    print(f'compare: {text}', file=sys.stderr, flush=True)


def _worktree(revision: str, folder: Path) -> Path:
    """Check ``revision`` out into ``folder`` and compile its GRU loops there."""
    subprocess.run(['git', '-C', str(HERE), 'worktree', 'add', '--detach', str(folder),
                    revision], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([sys.executable, 'setup.py', '-q', 'build_ext', '--inplace'], cwd=folder,
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return folder


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='python -m symlabel_ros.bench.compare',
        description="This checkout's Predictor.forecast timings against a baseline "
                    'checkout, in alternating rounds.')
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument('--baseline', help='folder of a built checkout')
    which.add_argument('--baseline-rev', help='git revision, checked out into a temporary '
                                              'worktree and built there')
    parser.add_argument('--section', choices=('forecast', 'node'), default='forecast')
    parser.add_argument('--rounds', type=int, default=3, help='runs of each checkout')
    parser.add_argument('--persons', default=None,
                        help='person counts (default: 1,4,8 forecast, 1,4 node)')
    parser.add_argument('--horizons', default='1,4', help='forecast: seconds')
    parser.add_argument('--repeats', type=int, default=300,
                        help='forecast: timed forecasts per case')
    parser.add_argument('--rate', type=float, default=50.0, help='node: input rate (Hz)')
    parser.add_argument('--seconds', type=float, default=6.0,
                        help='node: measured seconds of input per row (after 3 s of warm-up)')
    parser.add_argument('--domain-id', type=int, default=default_domain_id(),
                        help='node: DDS domain (ROS_DOMAIN_ID, else 87)')
    parser.add_argument('--data', default=dataset.DEFAULT_CMU_ROOT,
                        help='CMU-Mocap folder of the walking (without it: the bundled clip)')
    parser.add_argument('--json', default=None,
                        help='default bench_output/compare.json (node: compare_node.json)')
    parser.add_argument('--markdown', default=None,
                        help='default bench_output/compare.md (node: compare_node.md)')
    parser.add_argument('--note', default='', help='a line to put on top of the report')
    return parser


def _measure(args, scratch: Path) -> Callable[[str, Path, int], Dict[str, float]]:
    """Return the section's measurement of one checkout: (side, tree, round) -> figures."""
    if args.section == 'node':
        clips, _ = motion.cmu_clips(args.data)
        return lambda side, tree, index: _run_node(tree, args, clips)
    history = scratch / 'walking.npy'
    persons = max(int(n) for n in args.persons.split(','))
    np.save(history, motion.walking_motion(args.data, MOTION_FRAMES, persons))
    return lambda side, tree, index: _time_checkout(tree, history, args,
                                                    scratch / f'{side}_{index}.json')


def _rounds(baseline: Path, args, scratch: Path) -> Dict[str, List[Dict[str, float]]]:
    measure = _measure(args, scratch)
    runs = {'baseline': [], 'current': []}
    order = (('baseline', baseline), ('current', HERE))
    for index in range(args.rounds):
        for side, tree in (order if index % 2 == 0 else order[::-1]):
            _log(f'round {index + 1}/{args.rounds}, {side}')
            runs[side].append(measure(side, tree, index))
    return runs


def main(argv=None) -> int:
    """Entry point: time both checkouts and write the comparison."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.repeats < 1 or args.seconds <= 0:
        parser.error('--rounds and --repeats take at least 1, --seconds more than 0')
    if args.persons is None:
        args.persons = '1,4' if args.section == 'node' else '1,4,8'
    with tempfile.TemporaryDirectory(prefix='symlabel_compare_') as scratch:
        scratch = Path(scratch)
        if args.baseline_rev:
            baseline = _worktree(args.baseline_rev, scratch / 'baseline')
            label = f'revision {args.baseline_rev}'
        else:
            baseline, label = Path(args.baseline).resolve(), str(args.baseline)
        try:
            runs = _rounds(baseline, args, scratch)
        finally:
            if args.baseline_rev:
                subprocess.run(['git', '-C', str(HERE), 'worktree', 'remove', '--force',
                                str(baseline)], check=False)
    rows = compare(runs['baseline'], runs['current'])
    text = markdown(rows, args.rounds, label, args.note,
                    NODE_MEASURE if args.section == 'node' else FORECAST_MEASURE)
    results = {'baseline': label, 'section': args.section, 'rounds': args.rounds,
               'rows': rows, 'runs': runs}
    name = 'compare_node' if args.section == 'node' else 'compare'
    for path, content in ((Path(args.json or OUTPUT / f'{name}.json'),
                           json.dumps(results, indent=2) + '\n'),
                          (Path(args.markdown or OUTPUT / f'{name}.md'), text + '\n')):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(content)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
