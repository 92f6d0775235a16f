# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``python -m symlabel_ros.bench.compare``: this checkout's speed against another's.

On a shared or loaded machine two benchmark runs minutes apart differ by more than a
change does. So the predictor and guard sections of ``symlabel_bench`` run for both
checkouts in turn, several rounds, the order swapped every round, and each case is
reported as the median over rounds of both and their ratio (this checkout / baseline;
below 1: faster). The baseline is a folder with a built checkout (``--baseline``) or a
git revision (``--baseline-rev``), checked out into a temporary worktree and its GRU
loops compiled there. Any further argument goes to ``symlabel_bench`` unchanged.
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
from typing import Dict, List, Sequence

from symlabel_ros.bench.cli import OUTPUT

HERE = Path(__file__).resolve().parents[2]   # this checkout's root
SECTIONS = ('predictor', 'guard')


def case_medians(results: Dict) -> Dict[str, float]:
    """Return each case's median (ms) of a ``symlabel_bench`` JSON, by a readable key."""
    cases = {}
    for row in results.get('predictor', {}).get('rows', []):
        key = (f"predictor {row['model']} {row['path']} threads={row['threads']} "
               f"persons={row['persons']} horizon={row['horizon_s']:g}s")
        cases[key] = row['median_ms']
    for row in results.get('guard', {}).get('rows', []):
        cases[f"guard persons={row['persons']} parts={row['robot_parts']}"] = row['median_ms']
    return cases


def _median(values: Sequence[float]) -> float:
    ordered = sorted(values)
    middle = len(ordered) // 2
    return ordered[middle] if len(ordered) % 2 else 0.5 * (ordered[middle - 1] + ordered[middle])


def compare(baseline_runs: Sequence[Dict[str, float]],
            current_runs: Sequence[Dict[str, float]]) -> List[Dict]:
    """Rows per case both sides timed: median over rounds of each and their ratio."""
    common = [key for key in baseline_runs[0]
              if all(key in run for run in list(baseline_runs) + list(current_runs))]
    rows = []
    for key in common:
        base = _median([run[key] for run in baseline_runs])
        current = _median([run[key] for run in current_runs])
        rows.append({'case': key, 'baseline_ms': base, 'current_ms': current,
                     'ratio': current / base if base > 0 else float('nan')})
    return rows


def markdown(rows: Sequence[Dict], rounds: int, baseline: str, note: str = '') -> str:
    """Return the comparison as a markdown page, with the median ratio over cases."""
    ratios = [row['ratio'] for row in rows if row['ratio'] == row['ratio']]
    lines = ['# Speed against a baseline', '']
    if note:
        lines += [note, '']
    lines += [f'Baseline: {baseline}; {rounds} rounds, alternating which runs first; each '
              "figure is the median over rounds of the case's median forecast time.", '',
              '| case | baseline ms | this checkout ms | ratio |',
              '| --- | ---: | ---: | ---: |']
    lines += [f"| {row['case']} | {row['baseline_ms']:.3f} | {row['current_ms']:.3f} | "
              f"{row['ratio']:.3f} |" for row in rows]
    if ratios:
        lines += ['', f'Median ratio over {len(ratios)} cases: {_median(ratios):.3f} '
                  f'(range {min(ratios):.3f}-{max(ratios):.3f}).']
    return '\n'.join(lines)


def _run_bench(tree: Path, arguments: Sequence[str], out: Path) -> Dict[str, float]:
    """Run ``symlabel_bench`` with the package of ``tree`` first on the path."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tree)] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    subprocess.run([sys.executable, '-m', 'symlabel_ros.bench.cli', *arguments,
                    '--json', str(out), '--markdown', str(out.with_suffix('.md'))],
                   env=env, cwd=HERE, check=True, stdout=subprocess.DEVNULL)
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
        description="This checkout's predictor and guard timings against a baseline "
                    'checkout, in alternating rounds; further arguments go to symlabel_bench.')
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument('--baseline', help='folder of a built checkout')
    which.add_argument('--baseline-rev', help='git revision, checked out into a temporary '
                                              'worktree and built there')
    parser.add_argument('--rounds', type=int, default=3, help='runs of each checkout')
    parser.add_argument('--sections', default=','.join(SECTIONS),
                        help=f'subset of {",".join(SECTIONS)}')
    parser.add_argument('--json', default=str(OUTPUT / 'compare.json'))
    parser.add_argument('--markdown', default=str(OUTPUT / 'compare.md'))
    parser.add_argument('--note', default='', help='a line to put on top of the report')
    return parser


def _rounds(baseline: Path, rounds: int, arguments: Sequence[str], scratch: Path):
    runs = {'baseline': [], 'current': []}
    for index in range(rounds):
        order = (('baseline', baseline), ('current', HERE))
        for side, tree in (order if index % 2 == 0 else order[::-1]):
            print(f'compare: round {index + 1}/{rounds}, {side}', file=sys.stderr, flush=True)
            runs[side].append(_run_bench(tree, arguments, scratch / f'{side}_{index}.json'))
    return runs


def main(argv=None) -> int:
    """Entry point: time both checkouts and write the comparison."""
    args, rest = _parser().parse_known_args(argv)
    sections = [s.strip() for s in args.sections.split(',') if s.strip()]
    if not sections or set(sections) - set(SECTIONS) or args.rounds < 1:
        _parser().error(f'--sections takes a subset of {",".join(SECTIONS)}, '
                        '--rounds at least 1')
    arguments = ['--sections', ','.join(sections), *rest]
    with tempfile.TemporaryDirectory(prefix='symlabel_compare_') as scratch:
        scratch = Path(scratch)
        if args.baseline_rev:
            baseline, label = _worktree(args.baseline_rev, scratch / 'baseline'), \
                f'revision {args.baseline_rev}'
        else:
            baseline, label = Path(args.baseline).resolve(), str(args.baseline)
        try:
            runs = _rounds(baseline, args.rounds, arguments, scratch)
        finally:
            if args.baseline_rev:
                subprocess.run(['git', '-C', str(HERE), 'worktree', 'remove', '--force',
                                str(baseline)], check=False)
    rows = compare(runs['baseline'], runs['current'])
    text = markdown(rows, args.rounds, label, args.note)
    for path, content in ((Path(args.json), json.dumps(
            {'baseline': label, 'rounds': args.rounds, 'arguments': arguments, 'rows': rows,
             'runs': runs}, indent=2) + '\n'), (Path(args.markdown), text + '\n')):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(content)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
