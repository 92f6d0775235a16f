# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``symlabel_eval``: the command line over the protocols, methods and reports."""

import argparse
import dataclasses
import json
from pathlib import Path
import sys


from symlabel_ros import dataset
from symlabel_ros.collision import GuardLimits
from symlabel_ros.evaluation import collision_eval, robustness
from symlabel_ros.evaluation.methods import ALL_METHODS, build_methods, KNOWN_METHODS, \
    MethodUnavailable, ORACLE_METHOD
from symlabel_ros.evaluation.plots import plot_errors, plot_examples
from symlabel_ros.evaluation.protocols import PROTOCOLS, scale_note
from symlabel_ros.evaluation.reports import markdown, robust_markdown
from symlabel_ros.evaluation.scoring import evaluate, evaluate_robust


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='symlabel_eval',
        description='Evaluate the forecaster and the baselines on a test split: MPJPE '
                    '(world and pelvis-relative) at 80-1000 ms, NPSS, label accuracy.')
    parser.add_argument('--data', required=True,
                        help='CMU-Mocap folder (train/, test/) or Human3.6M folder (S1/, '
                             'S5/, ..., skeleton.json and the label11 files)')
    parser.add_argument('--split', default='test', choices=dataset.SPLITS)
    parser.add_argument('--protocol', default='strided', choices=sorted(PROTOCOLS),
                        help='strided (default): every window at stride 10; 8/256: '
                             'random windows per action; long: 4 s future; robust: '
                             'the strided windows under other floors, frames, bodies, '
                             'trackers, noise and idle people; collision: the warnings '
                             'of the guard on the clips streamed past robot spheres')
    parser.add_argument('--h36m-skeleton', default=None,
                        help="Human3.6M skeleton.json for the robust protocol's second "
                             'body (default: h36m_format/skeleton.json beside a CMU '
                             "--data, a Human3.6M one's own)")
    parser.add_argument('--stride', type=int, default=None,
                        help='window stride of the strided and long protocols (10)')
    parser.add_argument('--model', default=None,
                        help='model file (default: the bundled weights)')
    parser.add_argument('--ablation', default=None,
                        help='model file trained without labels (default: bundled '
                             'models/no_labels.pt if present)')
    parser.add_argument('--methods', default=','.join(ALL_METHODS),
                        help=f'comma-separated subset of {",".join(ALL_METHODS)} '
                             f'(the default), or {ORACLE_METHOD}: the model with f_G fed '
                             'the true future labels of its scheme (--model), how far '
                             'better label forecasts could take the poses')
    parser.add_argument('--velocity-frames', type=int, default=5,
                        help='steps averaged for the constant-velocity baseline (5)')
    parser.add_argument('--warmup', type=int, default=None,
                        help='warm-up frames w of the model (default: its own)')
    parser.add_argument('--draw', type=int, default=robustness.SEED,
                        help="seed of the robust protocol's random changes (jitter, bone "
                             'signs, sway): another draw shows how much a row owes to it')
    parser.add_argument('--device', default='cpu')
    parser.add_argument('--batch', type=int, default=64, help='windows per forecast call')
    parser.add_argument('--keep', default=None, metavar='JSON',
                        help='an earlier --json report of the same split and protocol: '
                             'its methods that this run does not evaluate are kept in '
                             'this report (one model trained again, the others scored '
                             'before; strided and long protocols)')
    parser.add_argument('--json', default=None, help='write the report as JSON here')
    parser.add_argument('--markdown', default=None, help='write markdown tables here')
    parser.add_argument('--plot', default=None, help='PNG of error against horizon')
    parser.add_argument('--examples', default=None,
                        help='PNG of forecasts against the truth for a few windows')
    return parser


def main(argv=None) -> int:
    """Console entry point ``symlabel_eval``."""
    parser = _parser()
    args = parser.parse_args(argv)

    def log(text):
        print(f'symlabel_eval: {text}', file=sys.stderr)
    names = [n.strip() for n in args.methods.split(',') if n.strip()]
    unknown = [n for n in names if n not in KNOWN_METHODS]
    if unknown or not names:
        parser.error(f'unknown method(s) {", ".join(unknown)}; '
                     f'known: {", ".join(KNOWN_METHODS)}')
    try:
        dataset.check_root(args.data, args.split)
    except ValueError as error:
        parser.error(str(error))
    protocol = PROTOCOLS[args.protocol]
    if args.keep and args.protocol in ('robust', 'collision'):
        parser.error('--keep is for the strided, 8, 256 and long protocols')
    if ORACLE_METHOD in names and args.protocol in ('robust', 'collision'):
        parser.error(f'{ORACLE_METHOD} is for the strided, 8, 256 and long protocols')
    if args.stride is not None:
        if args.stride < 1:
            parser.error('--stride must be at least 1')
        protocol = dataclasses.replace(protocol, stride=args.stride)
    try:
        methods, skipped = build_methods(names, args.model, args.ablation, args.device,
                                         args.velocity_frames, warn=log)
    except MethodUnavailable as error:
        log(str(error))
        return 2
    if not methods:
        log('no method left to evaluate')
        return 2
    if args.protocol == 'robust':
        return _main_robust(args, methods, skipped, log)
    if args.protocol == 'collision':
        return _main_collision(args, methods, log)
    try:
        sequences = dataset.load(args.data, args.split)
        evaluation = evaluate(sequences, protocol, methods, args.batch, args.warmup,
                              skipped, log, scale_note(args.data))
    except (OSError, ValueError) as error:
        log(f'error: {error}')
        return 2
    evaluation.report.update(data=str(args.data), split=args.split)
    if args.keep:
        try:
            kept = keep_methods(evaluation.report, json.loads(Path(args.keep).read_text()))
        except (OSError, ValueError) as error:
            log(f'error: --keep {args.keep}: {error}')
            return 2
        log(f'kept from {args.keep}: {", ".join(kept) or "nothing"}')
    text = markdown(evaluation.report)
    print(text)
    if args.json:
        _write(args.json, json.dumps(evaluation.report, indent=2) + '\n')
    if args.markdown:
        _write(args.markdown, text + '\n')
    if args.plot:
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        plot_errors(evaluation, args.plot)
    if args.examples:
        Path(args.examples).parent.mkdir(parents=True, exist_ok=True)
        plot_examples(evaluation, args.examples)
    return 0


# What two reports must share for one's methods to stand beside the other's.
_SAME_WINDOWS = ('protocol', 'split', 'observed_frames', 'future_frames', 'horizons_ms',
                 'npss_ranges_s', 'windows', 'windows_per_action')


def keep_methods(report: dict, earlier: dict) -> list:
    """Copy into ``report`` the methods of ``earlier`` it lacks; return their names."""
    differ = [key for key in _SAME_WINDOWS if report.get(key) != earlier.get(key)]
    if differ:
        raise ValueError(f'it scored other windows ({", ".join(differ)} differ)')
    kept = [name for name in earlier.get('methods', {}) if name not in report['methods']]
    for name in kept:
        report['methods'][name] = earlier['methods'][name]
    return kept


def _main_robust(args, methods, skipped, log) -> int:
    """``--protocol robust``: the report as markdown (stdout, --markdown) and JSON."""
    h36m = args.h36m_skeleton
    if h36m is None:
        beside = (Path(args.data) / 'skeleton.json' if dataset.is_h36m(args.data)
                  else Path(args.data).parent / 'h36m_format' / 'skeleton.json')
        h36m = str(beside) if beside.is_file() else None
    try:
        sequences = dataset.load(args.data, args.split)
        report = evaluate_robust(sequences, methods, args.batch, h36m, skipped, log,
                                 args.draw, scale_note(args.data))
    except (OSError, ValueError) as error:
        log(f'error: {error}')
        return 2
    report.update(data=str(args.data), split=args.split)
    text = robust_markdown(report)
    print(text)
    if args.json:
        _write(args.json, json.dumps(report, indent=2) + '\n')
    if args.markdown:
        _write(args.markdown, text + '\n')
    return 0


def _main_collision(args, methods, log) -> int:
    """``--protocol collision``: the guard fed by each method, and by the true future."""
    streams = {name: collision_eval.forecasting(m) for name, m in methods.items()}
    streams['true_future'] = collision_eval.true_future
    try:
        sequences = dataset.load(args.data, args.split)
        report = collision_eval.evaluate(sequences, streams, GuardLimits())
    except (OSError, ValueError) as error:
        log(f'error: {error}')
        return 2
    report['data'], report['split'] = str(args.data), args.split
    text = collision_eval.markdown(report)
    print(text)
    if args.json:
        _write(args.json, json.dumps(report, indent=2) + '\n')
    if args.markdown:
        _write(args.markdown, text)
    return 0


def _write(path, text: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
