# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``python -m symlabel_ros.bench.compare``: this checkout's forecast speed against another's.

On a shared or loaded machine two benchmark runs minutes apart differ by more than a
change does. So ``Predictor.forecast`` of both checkouts (each with its bundled weights,
one thread, the same CMU walking) is timed in turn for several rounds, the order swapped
every round, and each case is reported as the median over rounds of both and their
ratio (this checkout / baseline; below 1: faster). The timer (``forecast_timer``) uses
only what every version of the Predictor has, so any revision can be the baseline: a
folder with a built checkout (``--baseline``) or a git revision (``--baseline-rev``),
checked out into a temporary worktree with its GRU loops compiled there.
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
from typing import Dict, List, Sequence

import numpy as np

from symlabel_ros import dataset
from symlabel_ros.bench import forecast_timer, motion
from symlabel_ros.bench.cli import OUTPUT

HERE = Path(__file__).resolve().parents[2]   # this checkout's root
MOTION_FRAMES = 400


def case_medians(results: Dict) -> Dict[str, float]:
    """Return each case's median (ms) of a timer's JSON, by a readable key."""
    return {f"forecast persons={row['persons']} horizon={row['horizon_s']:g}s":
            row['median_ms'] for row in results['rows']}


def compare(baseline_runs: Sequence[Dict[str, float]],
            current_runs: Sequence[Dict[str, float]]) -> List[Dict]:
    """Rows per case both sides timed: median over rounds of each and their ratio."""
    every = list(baseline_runs) + list(current_runs)
    rows = []
    for key in [k for k in baseline_runs[0] if all(k in run for run in every)]:
        base = float(np.median([run[key] for run in baseline_runs]))
        current = float(np.median([run[key] for run in current_runs]))
        rows.append({'case': key, 'baseline_ms': base, 'current_ms': current,
                     'ratio': current / base if base > 0 else float('nan')})
    return rows


def markdown(rows: Sequence[Dict], rounds: int, baseline: str, note: str = '') -> str:
    """Return the comparison as a markdown page, with the median ratio over cases."""
    ratios = [row['ratio'] for row in rows if np.isfinite(row['ratio'])]
    lines = ['# Forecast speed against a baseline', '']
    if note:
        lines += [note, '']
    lines += [f'Baseline: {baseline}; {rounds} rounds, alternating which runs first; each '
              "figure is the median over rounds of the case's median forecast time "
              '(`Predictor.forecast`, bundled weights, one thread).', '',
              '| case | baseline ms | this checkout ms | ratio |',
              '| --- | ---: | ---: | ---: |']
    lines += [f"| {row['case']} | {row['baseline_ms']:.3f} | {row['current_ms']:.3f} | "
              f"{row['ratio']:.3f} |" for row in rows]
    if ratios:
        lines += ['', f'Median ratio over {len(ratios)} cases: {np.median(ratios):.3f} '
                  f'(range {min(ratios):.3f}-{max(ratios):.3f}).']
    return '\n'.join(lines)


def _time_checkout(tree: Path, history: Path, args, out: Path) -> Dict[str, float]:
    """Run the timer with the package of ``tree`` first on the path."""
    env = dict(os.environ, OMP_NUM_THREADS='1', PYTHONPATH=os.pathsep.join(
        [str(tree)] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    subprocess.run([sys.executable, forecast_timer.__file__, '--history', str(history),
                    '--persons', args.persons, '--horizons', args.horizons,
                    '--repeats', str(args.repeats), '--json', str(out)],
                   env=env, cwd=tree, check=True)
    return case_medians(json.loads(out.read_text()))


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
    parser.add_argument('--rounds', type=int, default=3, help='runs of each checkout')
    parser.add_argument('--persons', default='1,4,8')
    parser.add_argument('--horizons', default='1,4', help='seconds')
    parser.add_argument('--repeats', type=int, default=300, help='timed forecasts per case')
    parser.add_argument('--data', default=dataset.DEFAULT_CMU_ROOT,
                        help='CMU-Mocap folder of the walking (without it: the bundled clip)')
    parser.add_argument('--json', default=str(OUTPUT / 'compare.json'))
    parser.add_argument('--markdown', default=str(OUTPUT / 'compare.md'))
    parser.add_argument('--note', default='', help='a line to put on top of the report')
    return parser


def _rounds(baseline: Path, args, scratch: Path) -> Dict[str, List[Dict[str, float]]]:
    history = scratch / 'walking.npy'
    persons = max(int(n) for n in args.persons.split(','))
    np.save(history, motion.walking_motion(args.data, MOTION_FRAMES, persons))
    runs = {'baseline': [], 'current': []}
    order = (('baseline', baseline), ('current', HERE))
    for index in range(args.rounds):
        for side, tree in (order if index % 2 == 0 else order[::-1]):
            print(f'compare: round {index + 1}/{args.rounds}, {side}', file=sys.stderr,
                  flush=True)
            runs[side].append(_time_checkout(tree, history, args,
                                             scratch / f'{side}_{index}.json'))
    return runs


def main(argv=None) -> int:
    """Entry point: time both checkouts and write the comparison."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.repeats < 1:
        parser.error('--rounds and --repeats take at least 1')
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
    text = markdown(rows, args.rounds, label, args.note)
    results = {'baseline': label, 'rounds': args.rounds, 'rows': rows, 'runs': runs}
    for path, content in ((Path(args.json), json.dumps(results, indent=2) + '\n'),
                          (Path(args.markdown), text + '\n')):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(content)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
