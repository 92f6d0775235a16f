# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The ``symlabel_bench`` command: the benchmark's sections, or the soak.

Sections (``--sections``, all by default): ``predictor`` (``timing``), ``guard``
(``timing``), ``node`` (``ros.node_bench``: a row per input rate and person count, every
output subscribed) and ``accuracy`` (``accuracy``). Results go to a JSON file and a
markdown page (default ``bench_output/benchmark.*``; ``make bench`` writes the tracked
``results/benchmark.*``).

``--soak SECONDS`` runs the soak instead: the node with the largest of ``--persons``
persons and id churn for that long, sampled every ``--sample-every`` s, judged against
issue 16's targets (default ``bench_output/soak.*``; ``make soak``: ``results/soak.*``).
"""

import argparse
import json
import os
from pathlib import Path
import sys
from typing import Dict, List

from symlabel_ros import dataset
from symlabel_ros.bench import accuracy, motion, proc, report, timing
from symlabel_ros.progress import Progress

# Not results/: that is the tracked report, which make bench rewrites on purpose.
OUTPUT = Path('bench_output')
SECTIONS = ('predictor', 'guard', 'node', 'accuracy')
MOTION_FRAMES = 400   # of walking for the predictor and guard sections: any model's history


def _numbers(text: str, kind=int) -> List:
    return [kind(x) for x in text.split(',') if x.strip()]


def default_domain_id() -> int:
    """DDS domain of a node run: ROS_DOMAIN_ID, else 87."""
    return int(os.environ.get('ROS_DOMAIN_ID', '87') or 87)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='symlabel_bench', formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        description='Latency, throughput and memory of the forecaster and the node, '
                    'beside its accuracy; or (--soak) the node for a long time with id churn.')
    parser.add_argument('--sections', default=','.join(SECTIONS),
                        help=f'comma-separated subset of {",".join(SECTIONS)}')
    parser.add_argument('--data', default=dataset.DEFAULT_CMU_ROOT,
                        help='CMU-Mocap folder (without it: the bundled clip, no accuracy)')
    parser.add_argument('--model', default=None, help='model file; None: the bundled weights')
    parser.add_argument('--models', default='default,paper,small',
                        help='predictor section: default (the model file), paper '
                             '(paper-sized network) and small (half widths), the last two '
                             'with random weights')
    parser.add_argument('--persons', default='1,4,8',
                        help='person counts (--soak: the largest)')
    parser.add_argument('--horizons', default='1,4', help='predictor horizons in s')
    parser.add_argument('--threads', default='1,2', help='torch thread counts to time')
    parser.add_argument('--repeats', type=int, default=300,
                        help='timed forecasts per case, optimised path')
    parser.add_argument('--reference-repeats', type=int, default=100,
                        help='timed forecasts per case, reference path')
    parser.add_argument('--max-case-seconds', type=float, default=30.0,
                        help='stop timing a case after this long (at least 10 forecasts)')
    parser.add_argument('--seconds', type=float, default=10.0,
                        help='node section: measured seconds of input per row (after '
                             '3 s of warm-up)')
    parser.add_argument('--rates', default='30,50',
                        help='node section: input rates (Hz) of the k4a markers')
    parser.add_argument('--domain-id', type=int, default=default_domain_id(),
                        help='DDS domain of the node run (ROS_DOMAIN_ID, else 87)')
    parser.add_argument('--node-threads', default='default',
                        help='OMP_NUM_THREADS of the node process, one run each: a number '
                             'or default (unset); the inference process sets its own BLAS '
                             'threads from the node parameter threads')
    parser.add_argument('--eval-stride', type=int, default=None,
                        help='accuracy section: window stride; None: 10')
    parser.add_argument('--eval-json', default=None,
                        help='accuracy section: read this symlabel_eval JSON instead')
    parser.add_argument('--soak', type=float, default=None, metavar='SECONDS',
                        help='run the soak for this long instead of the sections')
    parser.add_argument('--churn-every', type=float, default=3.0,
                        help='soak: seconds between id replacements (0: none)')
    parser.add_argument('--sample-every', type=float, default=10.0,
                        help='soak: seconds between samples')
    parser.add_argument('--soak-rate', type=float, default=30.0,
                        help='soak: input rate (Hz; an Azure Kinect tracks at 30)')
    parser.add_argument('--json', default=None,
                        help='results file (default bench_output/benchmark.json or, with '
                             '--soak, bench_output/soak.json)')
    parser.add_argument('--markdown', default=None,
                        help='report (default bench_output/benchmark.md or soak.md)')
    parser.add_argument('--note', default='', help='a line to put on top of the report')
    return parser


def _log(text: str) -> None:
    print(f'symlabel_bench: {text}', file=sys.stderr, flush=True)


def _write(args, name: str, results: Dict, text: str) -> None:
    json_path = Path(args.json or OUTPUT / f'{name}.json')
    markdown_path = Path(args.markdown or OUTPUT / f'{name}.md')
    for path, content in ((json_path, json.dumps(results, indent=2) + '\n'),
                          (markdown_path, text + '\n')):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(content)
    _log(f'wrote {json_path} and {markdown_path}')


def _node_section(args, persons: List[int], parameters: Dict) -> Dict:
    from symlabel_ros.ros import node_bench  # ROS only where the node runs
    clips, source = motion.cmu_clips(args.data)
    rates = _numbers(args.rates, float)
    node_threads = [t.strip() for t in args.node_threads.split(',') if t.strip()]
    section = {'runs': [], 'motion': source, 'seconds': args.seconds,
               'warmup_s': node_bench.WARMUP_S, 'parameters': parameters}
    progress = Progress(len(node_threads) * len(persons) * len(rates), 'node section', 'rows')

    def done(row):
        section['runs'].append(row)
        _log(progress.line(len(section['runs'])))
    for threads in node_threads:
        env = {} if threads == 'default' else {'OMP_NUM_THREADS': threads}
        rows = node_bench.node_rows(clips, persons, rates, args.seconds, args.domain_id,
                                    parameters, env, _log, on_row=done)
        for row in rows:
            row['omp_num_threads'] = threads
    return section


def _soak(args, persons: int, parameters: Dict) -> int:
    from symlabel_ros.ros import node_bench  # ROS only where the node runs
    clips, source = motion.cmu_clips(args.data, actions=(), max_speed=motion.MAX_SPEED_M_S)
    crowd = motion.Crowd(clips, persons, churn_every=args.churn_every)
    # Room for a leaving id until it expires beside its successor: no one is refused.
    parameters = dict({'max_persons': min(64, persons + 2)}, **parameters)
    _log(f'soak: {persons} persons, one id replaced every {args.churn_every:g} s, '
         f'{args.soak:g} s at {args.soak_rate:g} Hz; motion: {source}')
    result = node_bench.soak(crowd, args.soak, args.soak_rate, args.domain_id,
                             args.sample_every, parameters, log=_log)
    result['motion'] = source
    result['note'] = args.note
    result['verdict'] = report.soak_verdict(result)
    result['machine'] = proc.machine()
    text = report.soak_markdown(result)
    _write(args, 'soak', result, text)
    print(text)
    return 0


def main(argv=None) -> int:
    """Console entry point ``symlabel_bench``."""
    parser = _parser()
    args = parser.parse_args(argv)
    sections = [s.strip() for s in args.sections.split(',') if s.strip()]
    unknown = [s for s in sections if s not in SECTIONS]
    if unknown:
        parser.error(f'unknown section(s) {", ".join(unknown)}; known: {", ".join(SECTIONS)}')
    persons = _numbers(args.persons)
    if not persons or min(persons) < 1:
        parser.error('--persons takes person counts of at least 1')
    parameters = {'model_path': args.model} if args.model else {}
    if args.soak is not None:
        if not args.soak > 0 or not args.sample_every > 0 or args.churn_every < 0:
            parser.error('--soak and --sample-every take positive seconds, --churn-every '
                         'zero or more')
        return _soak(args, max(persons), parameters)
    results: Dict = {'note': args.note, 'sections': sections}
    # The predictor reads a model's history from it, the guard 51 frames (the node
    # section streams its own crowd).
    walk = (motion.walking_motion(args.data, MOTION_FRAMES, max(persons))
            if {'predictor', 'guard'} & set(sections) else None)
    if 'predictor' in sections:
        models = timing.benchmark_models(_numbers(args.models, str), args.model)
        results['predictor'] = timing.predictor_section(
            models, walk, persons, _numbers(args.horizons, float), _numbers(args.threads),
            args.repeats, args.reference_repeats, args.max_case_seconds, _log)
        del models
    if 'guard' in sections:
        results['guard'] = timing.guard_section(walk, persons, args.repeats)
    if 'node' in sections:
        results['node'] = _node_section(args, persons, parameters)
    if 'accuracy' in sections:
        if (Path(args.data) / 'test').is_dir() or args.eval_json:
            results['accuracy'] = accuracy.accuracy_section(
                args.data, args.model, args.eval_stride, args.eval_json, _log)
        else:
            _log(f'accuracy section skipped: no CMU data set at {args.data} (--data)')
    results['machine'] = proc.machine()
    text = report.markdown(results)
    _write(args, 'benchmark', results, text)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
