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
from symlabel_ros.evaluation import markdown, robust_markdown, seeds
from symlabel_ros.predictor import BUNDLED_MODEL, Predictor
from symlabel_ros.tables import markdown_table
from symlabel_ros.training import POSE_GENERATOR

ACKNOWLEDGEMENT = ('The data used in this project was obtained from mocap.cs.cmu.edu. '
                   'The database was created with funding from NSF EIA-0196217.')

# The reference figures on the default protocol (mm, 80 ... 1000 ms).
REFERENCE = {
    'learned forecaster (reference)': {
        'world': [29.8, 59.7, 108.9, 127.5, 162.4, 251.5],
        'local': [23.1, 43.0, 68.8, 76.5, 88.5, 112.3]},
}


def _split_summary(root) -> str:
    rows = []
    for split in dataset.SPLITS:
        seqs = dataset.load_cmu(root, split)
        rows.append([split, len(seqs), sum(len(s.joints) for s in seqs),
                     ', '.join(sorted({s.action for s in seqs}))])
    return '\n'.join(markdown_table(
        ['split', 'sequences (files, split at capture glitches)', 'frames at 50 Hz',
         'actions'], rows, 'lrrl'))


def _label_feeding(share: float) -> str:
    if share <= 0.0:
        return 'ground-truth one-hot labels fed to f_F and f_G.'
    return ('ground-truth one-hot labels fed to f_F; f_G fed the labels of the network '
            f'itself in {share:.0%} of windows, the ground truth in the others (the paper '
            'feeds the ground truth only; its own labels are what f_G gets at inference).')


def _label_dropout(cfg: dict, before: str, after: str) -> str:
    """Say in how many windows f_G's labels were blanked (``label_dropout``)."""
    share = cfg.get('label_dropout', 0.0)
    if not share:
        return ''
    return (f"{before}f_G's labels blanked (a uniform distribution) in {share:.0%} of "
            f'windows{after}')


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
        f'; labels used by f_G: {net["use_labels"]}'
        + (' (as distributions: the softmax of f_L and f_F)' if net.get('soft_labels') else '')
        + f'; {params / 1e6:.2f} M parameters.',
        f'- Observed frames t = {cfg["history"]}, trained future {cfg["future"]} frames, '
        f'warm-up w = {cfg["warmup"]}, 50 Hz.',
        f'- Adam lr {cfg["adam_lr"]} for {cfg["adam_epochs"]} epochs, then SGD lr '
        f'{cfg["sgd_lr"]} (momentum 0.9) for {cfg["sgd_epochs"]} epochs; '
        f'{cfg["steps_per_epoch"]} steps of batch {cfg["batch_size"]} per epoch; '
        + _label_feeding(cfg.get('predicted_label_share', 0.0))
        + _label_dropout(cfg, ' ', '.') + _weight_average(cfg.get('weight_average_decay', 0.0)),
        f'- Augmentation: speeds {cfg["speeds"]}, mirroring {cfg["mirror"]}, yaw jitter '
        f'+-{cfg["yaw_jitter_deg"]} deg, share of windows from a random heading '
        f'{cfg.get("any_heading_share", 0.0)}, action balance '
        f'{cfg.get("action_balance", 0.5)}; seed {cfg["seed"]}.',
        _body_augmentation(cfg),
        f'- Label scheme: {cfg["label_scheme"]} ({len(predictor.label_names)} labels: '
        f'{"; ".join(predictor.label_names)}).',  # '; ': gait labels hold commas
        _selection(info),
        f'- Training wall time {info["wall_time_s"] / 60:.0f} min on 2 shared CPU cores '
        f'({cfg["threads"]} torch thread{"s" if cfg["threads"] > 1 else ""}).',
    ] + [_stage(stage) for stage in info.get('stages', [])])


def _stage(stage: dict) -> str:
    """Describe a stage trained on top of the model above (``symlabel_train --stage``)."""
    cfg = stage['config']
    figures = ', '.join(f'{k} {v:.3f}' for k, v in stage['validation'].items())
    data = 'train and validation files' if cfg['train_on_validation'] else 'train files'
    seen = 'validation, then part of training' if cfg['train_on_validation'] else 'validation'
    if stage['stage'] == POSE_GENERATOR:
        what = ('f_G alone (e_L, e_P and the pose decoder) trained again on the '
                f'{data} (f_L and f_F frozen)')
        if stage.get('generator_from_weights_sha256'):
            what += (', its pose part started from the f_G without labels of weights '
                     f'{stage["generator_from_weights_sha256"][:12]} (labels wired in at zero)')
        share = cfg['predicted_label_share']
        how = ("f_G fed the network's own labels (f_L, then f_F"
               + ('; their distributions, not one-hot' if cfg.get('soft_labels') else '')
               + ') in ' + ('every window' if share >= 1.0 else
                            f'{share:.0%} of windows, the ground truth in the others')
               + _label_dropout(cfg, '; ', ''))
    else:
        what = f'f_F alone trained again on the {data} (f_L, e_L, e_P and f_G frozen)'
        how = _forecaster_training(cfg)
    return (f'- Then stage {stage["stage"]}: {what} from weights '
            f'{stage["init_weights_sha256"][:12]}, Adam lr {cfg["adam_lr"]} for '
            f'{cfg["adam_epochs"]} epochs and SGD for {cfg["sgd_epochs"]}, '
            f'{cfg["steps_per_epoch"]} steps of batch {cfg["batch_size"]} per epoch; {how}; '
            f'the last epoch is kept ({seen}: {figures}); '
            f'{stage["wall_time_s"] / 60:.0f} min.')


def _forecaster_training(cfg: dict) -> str:
    """Say what f_F learned from in a label_forecaster stage."""
    past = "f_L's argmax" if cfg['forecaster_past'] == 'labeler' else 'the ground truth'
    fed = 'label drawn from its softmax' if cfg.get('forecaster_sample') else 'argmax'
    change = (f'; a per-window change / no change cross entropy weighted '
              f'{cfg["change_bce_weight"]}' if cfg.get('change_bce_weight') else '')
    return (f'past labels {past}; the decoder fed its own previous {fed} in '
            f'{cfg["forecaster_free_share"]:.0%} of windows; windows whose label changes '
            f'weighted {cfg["transition_weight"]}{change}; label future '
            f'{cfg["label_future"] or cfg["future"]} frames')


def _body_augmentation(cfg: dict) -> str:
    """Describe the augmentations that stand in for other people, trackers, frames."""
    if not cfg.get('bone_scale') and not cfg.get('idle_share'):
        return '- No body, tracker or idle augmentation.'
    low, high = cfg['body_scale_range']
    return (f'- Other bodies and trackers (`symlabel_ros/augment.py`): body scale {low}-'
            f'{high}, each bone +-{cfg["bone_scale"]:.0%}, hip / shoulder / spine / head '
            f'points moved by {1000 * cfg["joint_offset_m"]:.0f} mm (standard deviation), '
            f'tilts up to {cfg["tilt_max_deg"]} deg, noise up to '
            f'{1000 * cfg["jitter_max_m"]:.0f} mm on the observed frames of '
            f'{cfg["jitter_share"]:.0%} of the windows (targets clean), '
            f'{cfg["idle_share"]:.0%} of the windows people standing idle.')


def _selection(info: dict) -> str:
    figures = ', '.join(f'{k} {v:.3f}' for k, v in info['validation'].items())
    if info['config'].get('train_on_validation'):
        return (f'- Trained on the train and validation files, {len(info["history"])} '
                f'epochs; the last epoch is kept (validation, then part of training: '
                f'{figures}).')
    return f'- Best validation epoch {info["best_epoch"]} of {len(info["history"])}: {figures}.'


def _targets(report: dict) -> str:
    methods = {**report['methods'], **REFERENCE}
    rows = [[name, frame] + [f'{v:.1f}' for v in values[frame]]
            for name, values in methods.items() for frame in ('world', 'local')]
    horizons = report['horizons_ms']
    return '\n'.join(markdown_table(['method', 'frame'] + [f'{h} ms' for h in horizons],
                                    rows, 'll' + 'r' * len(horizons)))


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


# Targets of the generalisation issue (the ratio limits are robustness.py's).
LONG_BONE_ERROR_PCT = 2.0
# The model before the person frame: results/eval.json of commit 93eeaf2 (366 windows).
BEFORE_COMMIT = '93eeaf2'
TODAY_1S = {'world': 223.5, 'local': 99.2}
# Idle people may be forecast at most this much worse than zero velocity (mm at 80 ms
# world, 1 s world, 1 s pelvis-relative): the held-out limits less zero
# velocity's errors on those held-out recordings (both as the issue states them).
IDLE_LIMITS_MM = (5.0, 25.0, 20.0)
IDLE_ZERO_VELOCITY_MM = (2.2, 21.2, 13.0)
IDLE_MARGINS_MM = tuple(round(a - b, 1) for a, b in zip(IDLE_LIMITS_MM, IDLE_ZERO_VELOCITY_MM))


def _robust_checks(robust: dict, long_report: dict, report: dict) -> str:
    """Check the generalisation targets, each met or missed with its figure."""
    lines = []
    for frame in ('world', 'local'):
        ratios = robust['ratios_1s']['symlabel'][frame]
        for change, ratio in ratios.items():
            limit = robust['changes'][change].get('limit')
            if limit is not None:
                verdict = 'met' if ratio <= limit else 'missed'
                lines.append(f'- robust, {frame}: {change}: 1 s error {ratio:.3f} x the '
                             f"unchanged split's (limit {limit:.2f}): {verdict}")
        today = TODAY_1S[frame]
        lines.append(_check(f'CMU test at 1 s within 3 % of the model before (commit '
                            f'{BEFORE_COMMIT}, 366 windows: {today} mm)',
                            [report['methods']['symlabel'][frame][-1]], [1.03 * today],
                            [1000], frame))
    for change, row in robust['changes'].items():
        if row['kind'] == 'idle':
            model, still = row['methods']['symlabel'], row['methods']['zero_velocity']

            def figures(entry):
                return [entry['world'][0], entry['world'][-1], entry['local'][-1]]
            bounds = [z + m for z, m in zip(figures(still), IDLE_MARGINS_MM)]
            margins = ' / '.join(f'{m:.1f}' for m in IDLE_MARGINS_MM)
            lines.append(_check(f'{change} stays put: 80 ms world, 1 s world, 1 s local, '
                                f'at most zero velocity + {margins} mm', figures(model),
                                bounds, [80, 1000, 1000], 'mm'))
    if long_report:
        horizons = long_report['horizons_ms']
        model = long_report['methods']['symlabel']
        still = long_report['methods']['zero_velocity']
        bones = model['body']['bone_length_error_pct'][horizons.index(4000)]
        lines.append(_check('bone-length error at 4 s (%)', [bones], [LONG_BONE_ERROR_PCT],
                            [4000], 'body'))
        lines.append(f'- every forecast value finite up to 4 s: '
                     f'{"met" if model["body"]["finite"] else "missed"}')
        pick = [horizons.index(2000), horizons.index(4000)]
        lines.append(_check('not worse than zero velocity at 2 s and 4 s',
                            [model['local'][i] for i in pick],
                            [still['local'][i] for i in pick], [2000, 4000], 'local'))
    return '\n'.join(lines)


def _robustness(robust_json, long_json, report: dict) -> str:
    """Quote the robust protocol's report and check the generalisation targets."""
    if not robust_json or not Path(robust_json).is_file():
        return '## Robustness\nNot evaluated (no `results/eval_robust.json`).'
    robust = json.loads(Path(robust_json).read_text())
    long_report = (json.loads(Path(long_json).read_text())
                   if long_json and Path(long_json).is_file() else None)
    return ('## Robustness: other floors, frames, bodies, trackers, idle people\n'
            'The CMU test windows under one change at a time (`symlabel_eval --protocol '
            'robust`, `symlabel_ros/evaluation/robustness.py`). The changes are our own '
            'transforms of the CMU data: they stand in for, and do not replace, recordings of '
            'other people and rigs, which this machine does not have.\n\nTargets, checked:\n\n'
            + _robust_checks(robust, long_report, report) + '\n\n'
            + robust_markdown(robust).split('\n', 1)[1])


def _long_term(long_json) -> str:
    """Quote the long-term (4 s) report, when ``symlabel_eval --protocol long`` wrote one."""
    if not long_json or not Path(long_json).is_file():
        return '## Long-term forecasts\nNot evaluated (no `results/eval_long.json`).'
    report = json.loads(Path(long_json).read_text())
    return '## Long-term forecasts (4 s)\n' + markdown(report).split('\n', 1)[1]


SCHEME_TEXT = {
    'kinematic': 'Kinematic labels from the skeleton alone (rules and thresholds in '
                 '`symlabel_ros/labels/kinematic.py`).',
    'gait': 'Kinematic labels from the skeleton alone with the gait phase: walking and '
            'running split by the foot ahead along the heading, which swaps every step '
            '(rules and thresholds in `symlabel_ros/labels/kinematic.py`, `gait_labels`).',
    'gait_jumps': 'The gait labels with jumping split by whether its flight carries the '
                  'body along, in place or travelling (`symlabel_ros/labels/kinematic.py`, '
                  '`gait_jump_labels`).',
    'gait_clusters': 'The gait labels, each split by the k-means pose cluster of the frame '
                     '(`symlabel_ros/labels/scheme.py`, fitted on the train files): where '
                     'the person goes and how the body is held, in one label.',
}


def _labels_section(scheme, train, test) -> str:
    """Describe the label scheme: its share of each label per action folder, the common ones."""
    common = labels.common_labels(test, scheme)
    return (f'## Labels\n{SCHEME_TEXT.get(scheme.name, scheme.name + " labels.")} Share of '
            'each label per action folder:\n\n'
            f'Train split:\n\n{labels.label_report(train, scheme)}\n\n'
            f'Test split:\n\n{labels.label_report(test, scheme)}\n\n'
            f'{len(common)} labels cover at least 5 % of the test frames each: '
            f'{"; ".join(common)}.')


def _over_seeds(seed_jsons) -> str:
    """Quote the comparison of labels and ablation over seeds (``evaluation.seeds``)."""
    if not seed_jsons:
        return '## Labels against no labels over seeds\nNot evaluated (no results/seeds/).'
    runs = seeds.read_runs([Path(p) for p in seed_jsons])
    return ('## Labels against no labels over seeds\nThe model and its ablation trained '
            'identically with several seeds (docs/MODEL.md: labels against no labels over '
            'seeds), each pair evaluated on the test split; a gain counts only where every '
            'seed agrees on its sign (`python -m symlabel_ros.evaluation.seeds '
            'results/eval.json results/eval_long.json results/seeds/*.json`: seed 0 is the '
            "bundled pair's report; results/seeds.md).\n\n"
            + '\n'.join(seeds.verdict_table(runs)))


def _sweeps(warmup_jsons, cluster_jsons) -> str:
    """Tabulate the paper's warm-up and cluster sweeps over seeds, with their verdicts."""
    parts = ["## The paper's warm-up and clusters over seeds"]
    for title, runs, command in (
            ('Warm-up w, each trained with its w (every w from its own runs, the bundled '
             "w included, all trained with the configuration of the sweep's time: "
             'docs/MODEL.md: the warm-up w)', warmup_jsons, 'results/warmup/*.json'),
            ('Label clusters k (k-means labels, train files only, a short schedule: '
             'docs/MODEL.md: labels worth forecasting)', cluster_jsons,
             'results/clusters/*.json')):
        if not runs:
            parts.append(f'{title}: not evaluated.')
            continue
        values = seeds.sweep_values(seeds.group_by_setting([Path(p) for p in runs]),
                                    seeds.MODEL_METHOD)
        parts.append(f'{title}; MPJPE in mm, mean (range) over the runs '
                     f'(`python -m symlabel_ros.evaluation.seeds --sweep {command}`):\n\n'
                     + '\n'.join(seeds.sweep_table(values)) + '\n\n'
                     + '\n'.join(f'- {line}' for line in seeds.sweep_verdicts(values)))
    return '\n\n'.join(parts)


def model_card(model_path, eval_json, data_root, long_json=None, robust_json=None,
               seed_jsons=(), warmup_jsons=(), cluster_jsons=()) -> str:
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
        f'## Data\nCMU motion capture ({dataset.DEFAULT_CMU_ROOT}), canonical 17 joints, '
        'metres, REP 103 axes, resampled to 50 Hz; the rest pose that opens every file is '
        'dropped, and files are split where a joint jumps more than '
        f'{dataset.MAX_JOINT_STEP_M} m in a frame (capture glitches; the test files have '
        'none); validation files held out of train by file'
        + (' (this model was trained on them too: see Training)'
           if info['config'].get('train_on_validation') else '')
        + f'.\n\n{_split_summary(data_root)}\n\n{ACKNOWLEDGEMENT}',
        '## Training\n' + _schedule(info, predictor),
        _labels_section(scheme, train, test),
        "## Test results and targets\nThe issue's reference learned forecaster is shown "
        "for comparison (measured by the issue's author on the same windows).\n\n"
        + _targets(report) + '\n\nTargets of the issue, checked:\n\n' + _target_checks(report),
        '## Full evaluation report\n' + markdown(report).split('\n', 1)[1],
        _robustness(robust_json, long_json, report),
        _long_term(long_json),
        _over_seeds(seed_jsons),
        _sweeps(warmup_jsons, cluster_jsons),
        '## Reproduce\n```\nmake train        # both models (config/train.yaml, '
        'config/train_no_labels.yaml)\nmake train-labels # the labels model alone (the '
        'ablation sees no labels)\nmake eval         # results/eval*.json, .md, .png '
        '(strided, long and robust protocols)\nmake model-card   # this file\n```',
    ]) + '\n'


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description='Write a model card.')
    parser.add_argument('--model', default=str(BUNDLED_MODEL))
    parser.add_argument('--eval-json', default='results/eval.json')
    parser.add_argument('--long-json', default='results/eval_long.json')
    parser.add_argument('--robust-json', default='results/eval_robust.json')
    parser.add_argument('--seeds', nargs='*', default=(),
                        help='symlabel_eval reports of both models, one per seed')
    parser.add_argument('--warmup-runs', nargs='*', default=(),
                        help='symlabel_eval reports of models trained with other w (w0_...)')
    parser.add_argument('--cluster-runs', nargs='*', default=(),
                        help='symlabel_eval reports of k-means label models (k8_...)')
    parser.add_argument('--data', default=dataset.DEFAULT_CMU_ROOT)
    parser.add_argument('--output', default=str(BUNDLED_MODEL.with_name('MODEL_CARD.md')))
    args = parser.parse_args(argv)
    card = model_card(args.model, args.eval_json, args.data, args.long_json,
                      args.robust_json, args.seeds, args.warmup_runs, args.cluster_runs)
    Path(args.output).write_text(card)
    print(f'wrote {args.output}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
