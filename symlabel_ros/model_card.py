# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Write the model card of a model file from its own metadata and an evaluation report.

Every number on the card comes from the model file (training schedule, validation),
from ``symlabel_eval``'s JSON (test errors) or from the labeler run on the data here,
so ``make model-card`` reproduces it.
"""

import argparse
import json
from pathlib import Path

from symlabel_ros import dataset, labels
from symlabel_ros.evaluation import markdown
from symlabel_ros.predictor import BUNDLED_MODEL, Predictor

ACKNOWLEDGEMENT = ('The data used in this project was obtained from mocap.cs.cmu.edu. '
                   'The database was created with funding from NSF EIA-0196217.')

# The reference figures on the default protocol (mm, 80 ... 1000 ms).
REFERENCE = {
    'learned forecaster (reference)': {
        'world': [29.8, 59.7, 108.9, 127.5, 162.4, 251.5],
        'local': [23.1, 43.0, 68.8, 76.5, 88.5, 112.3]},
}


def _split_summary(root) -> str:
    rows = ['| split | files | frames at 50 Hz | actions |', '| --- | ---: | ---: | --- |']
    for split in dataset.SPLITS:
        seqs = dataset.load_cmu(root, split)
        actions = sorted({s.action for s in seqs})
        rows.append(f'| {split} | {len(seqs)} | {sum(len(s.joints) for s in seqs)} | '
                    f'{", ".join(actions)} |')
    return '\n'.join(rows)


def _label_feeding(share: float) -> str:
    if share <= 0.0:
        return 'ground-truth one-hot labels fed to f_F and f_G.'
    return ('ground-truth one-hot labels fed to f_F; f_G fed the labels of the network '
            f'itself in {share:.0%} of windows, the ground truth in the others (the paper '
            'feeds the ground truth only; its own labels are what f_G gets at inference).')


def _weight_average(decay: float) -> str:
    if not decay:
        return ''
    return (' The shipped weights are an exponential moving average of the weights over '
            f'the training steps (decay {decay} per step: about the last '
            f'{1 / (1 - decay):.0f} steps).')


def _schedule(info: dict, predictor: Predictor) -> str:
    cfg = info['config']
    net = predictor.meta['net_config']
    params = sum(p.numel() for p in predictor.net.parameters())
    return '\n'.join([
        f'- Network: f_L TCN {net["tcn_channels"]} channels x {net["tcn_layers"]} layers; '
        f'f_F GRU {net["forecaster_hidden"]}; e_L GRU {net["label_encoder_hidden"]}; '
        f'e_P GRU {net["pose_encoder_hidden"]}; f_G GRU '
        f'{net["pose_encoder_hidden"] + (net["label_encoder_hidden"] if net["use_labels"] else 0)}'
        f'; labels used by f_G: {net["use_labels"]}; {params / 1e6:.2f} M parameters.',
        f'- Observed frames t = {cfg["history"]}, trained future {cfg["future"]} frames, '
        f'warm-up w = {cfg["warmup"]}, 50 Hz.',
        f'- Adam lr {cfg["adam_lr"]} for {cfg["adam_epochs"]} epochs, then SGD lr '
        f'{cfg["sgd_lr"]} (momentum 0.9) for {cfg["sgd_epochs"]} epochs; '
        f'{cfg["steps_per_epoch"]} steps of batch {cfg["batch_size"]} per epoch; '
        + _label_feeding(cfg.get('predicted_label_share', 0.0))
        + _weight_average(cfg.get('weight_average_decay', 0.0)),
        f'- Augmentation: speeds {cfg["speeds"]}, mirroring {cfg["mirror"]}, yaw jitter '
        f'+-{cfg["yaw_jitter_deg"]} deg, share of windows from a random heading '
        f'{cfg.get("any_heading_share", 0.0)}, action balance '
        f'{cfg.get("action_balance", 0.5)}; seed {cfg["seed"]}.',
        f'- Label scheme: {cfg["label_scheme"]} ({len(predictor.label_names)} labels: '
        f'{", ".join(predictor.label_names)}).',
        _selection(info),
        f'- Training wall time {info["wall_time_s"] / 60:.0f} min on 2 shared CPU cores '
        f'({cfg["threads"]} torch thread{"s" if cfg["threads"] > 1 else ""}).',
    ])


def _selection(info: dict) -> str:
    figures = ', '.join(f'{k} {v:.3f}' for k, v in info['validation'].items())
    if info['config'].get('train_on_validation'):
        return (f'- Trained on the train and validation files, {len(info["history"])} '
                f'epochs; the last epoch is kept (validation, then part of training: '
                f'{figures}).')
    return f'- Best validation epoch {info["best_epoch"]} of {len(info["history"])}: {figures}.'


def _targets(report: dict) -> str:
    rows = ['| method | frame | ' + ' | '.join(f'{h} ms' for h in report['horizons_ms'])
            + ' |', '|---|---|' + '---:|' * len(report['horizons_ms'])]
    methods = {**report['methods'], **REFERENCE}
    for name, values in methods.items():
        for frame in ('world', 'local'):
            rows.append(f'| {name} | {frame} | '
                        + ' | '.join(f'{v:.1f}' for v in values[frame]) + ' |')
    return '\n'.join(rows)


def _check(name: str, values, bounds, horizons, frame: str) -> str:
    """One target line: met and by how little at the closest, or where it was missed."""
    rows = list(zip(horizons, values, bounds))
    misses = [f'{h} ms: {v:.1f} > {b:.1f}' for h, v, b in rows if v > b]
    if misses:
        return f'- {name}, {frame}: missed (' + '; '.join(misses) + ')'
    h, v, b = min(rows, key=lambda row: row[2] - row[1])
    return f'- {name}, {frame}: met (closest: {h} ms, {v:.1f} vs {b:.1f})'


def _target_checks(report: dict) -> str:
    """Check the issue's targets on the default protocol against the report."""
    horizons = report['horizons_ms']
    methods = report['methods']
    model = methods['symlabel']
    reference = REFERENCE['learned forecaster (reference)']
    lines = []
    for frame in ('world', 'local'):
        late = [i for i, h in enumerate(horizons) if h >= 160]
        baseline = [min(methods['zero_velocity'][frame][i],
                        methods['constant_velocity'][frame][i]) for i in late]
        lines.append(_check('beats both baselines from 160 ms on', [model[frame][i] for i in late],
                            baseline, [horizons[i] for i in late], frame))
        later = [i for i, h in enumerate(horizons) if h >= 320]
        lines.append(_check('at or below the reference from 320 ms on',
                            [model[frame][i] for i in later],
                            [reference[frame][i] for i in later],
                            [horizons[i] for i in later], frame))
        last = horizons.index(1000)
        lines.append(_check('10% below the reference at 1000 ms', [model[frame][last]],
                            [0.9 * reference[frame][last]], [1000], frame))
        if 'symlabel_no_labels' in methods:
            pick = [horizons.index(560), last]
            lines.append(_check('labels beat the model without labels at 560 and 1000 ms',
                                [model[frame][i] for i in pick],
                                [methods['symlabel_no_labels'][frame][i] for i in pick],
                                [560, 1000], frame))
    return '\n'.join(lines)


def _long_term(long_json) -> str:
    """Quote the long-term (4 s) report, when ``symlabel_eval --protocol long`` wrote one."""
    if not long_json or not Path(long_json).is_file():
        return '## Long-term forecasts\nNot evaluated (no `results/eval_long.json`).'
    report = json.loads(Path(long_json).read_text())
    return '## Long-term forecasts (4 s)\n' + markdown(report).split('\n', 1)[1]


def model_card(model_path, eval_json, data_root, long_json=None) -> str:
    """Compose the card's markdown."""
    predictor = Predictor.load(model_path)
    info = predictor.training_info
    report = json.loads(Path(eval_json).read_text())
    train = labels.load_by_folder(data_root, 'train')
    test = labels.load_by_folder(data_root, 'test')
    scheme = predictor.label_scheme
    return '\n\n'.join([
        f'# Model card: {Path(model_path).name}',
        'The symbolic-label forecaster of Tanke, Weber and Gall (f_L, f_F, e_L, e_P, f_G '
        'with warm-up), sized for 2 CPU cores. Generated by `make model-card` from the '
        'model file and `results/eval.json`; do not edit by hand.',
        '## Data\nCMU motion capture (../shared/data/cmu_mocap), canonical 17 joints, '
        'metres, REP 103 axes, resampled to 50 Hz; validation files held out of train by '
        'file' + (' (this model was trained on them too: see Training)'
                  if info['config'].get('train_on_validation') else '')
        + f'.\n\n{_split_summary(data_root)}\n\n{ACKNOWLEDGEMENT}',
        '## Training\n' + _schedule(info, predictor),
        '## Labels\nKinematic labels from the skeleton alone (rules and thresholds in '
        '`symlabel_ros/labels.py`). Share of each label per action folder:\n\n'
        f'Train split:\n\n{labels.label_report(train, scheme)}\n\n'
        f'Test split:\n\n{labels.label_report(test, scheme)}',
        "## Test results and targets\nThe issue's reference learned forecaster is shown "
        "for comparison (measured by the issue's author on the same windows).\n\n"
        + _targets(report) + '\n\nTargets of the issue, checked:\n\n' + _target_checks(report),
        '## Full evaluation report\n' + markdown(report).split('\n', 1)[1],
        _long_term(long_json),
        '## Reproduce\n```\nmake train        # both models (config/train.yaml, '
        'config/train_no_labels.yaml)\nmake eval         # results/eval.json, .md, .png\n'
        'make model-card   # this file\n```',
    ]) + '\n'


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description='Write a model card.')
    parser.add_argument('--model', default=str(BUNDLED_MODEL))
    parser.add_argument('--eval-json', default='results/eval.json')
    parser.add_argument('--long-json', default='results/eval_long.json')
    parser.add_argument('--data', default='../shared/data/cmu_mocap')
    parser.add_argument('--output', default=str(BUNDLED_MODEL.with_name('MODEL_CARD.md')))
    args = parser.parse_args(argv)
    card = model_card(args.model, args.eval_json, args.data, args.long_json)
    Path(args.output).write_text(card)
    print(f'wrote {args.output}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
