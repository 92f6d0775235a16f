# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The share of each label per action folder (``python -m symlabel_ros.labels``)."""

import argparse
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros import dataset
from symlabel_ros.labels.clusters import ClusterLabeler, partition_agreement
from symlabel_ros.labels.kinematic import kinematic_features, segment_bounds, THRESHOLDS
from symlabel_ros.labels.scheme import cluster_names, CLUSTER_SCHEMES, LabelScheme, \
    RULE_SCHEMES
from symlabel_ros.skeleton import JOINT_INDEX
from symlabel_ros.tables import markdown_table


_ANKLES = [JOINT_INDEX['r_ankle'], JOINT_INDEX['l_ankle']]


def label_shares(sequences, scheme: Optional[LabelScheme] = None
                 ) -> Dict[str, Tuple[int, np.ndarray]]:
    """Per action: (frame count, share of each label) under ``scheme`` (kinematic)."""
    scheme = scheme or LabelScheme.create('kinematic')
    ids: Dict[str, List[np.ndarray]] = {}
    for seq in sequences:
        ids.setdefault(seq.action, []).append(scheme.label_sequence(seq))
    out = {}
    for action in sorted(ids):
        frames = np.concatenate(ids[action])
        out[action] = (len(frames),
                       np.bincount(frames, minlength=scheme.num_labels) / max(len(frames), 1))
    return out


def label_report(sequences, scheme: Optional[LabelScheme] = None,
                 min_share: float = 0.01) -> str:
    """Make a Markdown table: per action, the frames and the share of each label."""
    scheme = scheme or LabelScheme.create('kinematic')
    rows = []
    for action, (count, share) in label_shares(sequences, scheme).items():
        parts = [f'{scheme.label_names[i]} {100.0 * share[i]:.0f}%'
                 for i in np.argsort(-share, kind='stable') if share[i] >= min_share]
        rows.append([action, count, '; '.join(parts)])  # '; ': gait labels hold commas
    return '\n'.join(markdown_table(['action', 'frames', 'label shares'], rows, 'lrl'))


def load_by_folder(root, split: str) -> list:
    """
    Load a split as training does, with each CMU sequence's action its folder's name.

    Unlike ``dataset.load_cmu``'s default this keeps ``walking_extra`` apart from
    ``walking``; files are split at capture glitches as training splits them, so the
    shares are those of the labels training learns from. A Human3.6M root loads as
    ``dataset.load`` loads it.
    """
    if dataset.is_h36m(root):
        return dataset.load(root, split)
    return dataset.load_cmu(root, split, by_folder=True)


def label_id(scheme: LabelScheme, label: str) -> int:
    """Return the id of a label name, or raise ValueError naming the scheme's labels."""
    if label not in scheme.label_names:
        raise ValueError(f'{scheme.name} has no label {label!r}; its labels: '
                         + '; '.join(scheme.label_names))  # '; ': gait labels hold commas
    return scheme.label_names.index(label)


def segment_stats(sequences, scheme: LabelScheme, label: str) -> Dict[str, np.ndarray]:
    """
    Per action, how each segment of one label moves: rows [segments, 4].

    The columns: its length in s, how far the hip travels (net, horizontally, m), the
    path of the foot that moves more (m), and its frames with neither ankle within the
    flight height of the floor (unsupported: a flight, or a capture fault when it lasts
    longer than a jump's).
    """
    wanted = label_id(scheme, label)
    rows: Dict[str, list] = {}
    for seq in sequences:
        ids = scheme.label_sequence(seq)
        features = kinematic_features(seq.joints)
        low = np.minimum(features['ankle_height_r'], features['ankle_height_l'])
        unsupported = low > THRESHOLDS['flight_height']
        feet = seq.joints[:, _ANKLES, :2]
        for start, end in zip(*segment_bounds(ids)):
            if ids[start] != wanted:
                continue
            hip = features['hip_xy'][end - 1] - features['hip_xy'][start]
            foot = np.linalg.norm(np.diff(feet[start:end], axis=0), axis=-1).sum(axis=0)
            rows.setdefault(seq.action, []).append(
                [(end - start) / dataset.RATE_HZ, np.linalg.norm(hip), foot.max(),
                 unsupported[start:end].sum()])
    return {action: np.array(rows[action], dtype=float) for action in sorted(rows)}


def segment_audit(sequences, scheme: LabelScheme, label: str) -> str:
    """
    Make a Markdown table of ``segment_stats``: per action, totals and medians.

    Tells a rule that reads what it should (steps: the feet move, the hip little) from
    one reading capture faults or other motion.
    """
    rows = []
    for action, stats in segment_stats(sequences, scheme, label).items():
        seconds, hip, foot, unsupported = stats.T
        rows.append([action, len(stats), f'{seconds.sum():.1f}', f'{np.median(seconds):.2f}',
                     f'{np.median(hip):.2f}', f'{np.median(foot):.2f}',
                     f'{unsupported.sum() / dataset.RATE_HZ:.2f}'])
    header = ['action', 'segments', 'seconds', 'median s', 'median hip travel m',
              'median foot path m', 'unsupported s']
    return '\n'.join(markdown_table(header, rows, 'lrrrrrr'))


def overall_shares(sequences, scheme: LabelScheme) -> np.ndarray:
    """Share of each label over all frames of ``sequences``."""
    counts = sum(count * share for count, share in label_shares(sequences, scheme).values())
    return counts / max(counts.sum(), 1.0)


def common_labels(sequences, scheme: LabelScheme, least: float = 0.05) -> List[str]:
    """Name the labels that cover at least ``least`` of the frames, with their share."""
    shares = overall_shares(sequences, scheme)
    return [f'{scheme.label_names[i]} {100.0 * shares[i]:.1f} %'
            for i in np.argsort(-shares, kind='stable') if shares[i] >= least]


def fit_audit(sequences, k: int, seeds: Sequence[int] = (0, 1, 2)) -> str:
    """
    Make a Markdown table of k-means fits of ``sequences`` from each seed, one start and ten.

    Per fit: its within-cluster sum of squares per frame, the share of frames it groups as
    the first seed's ten-start fit does, and its clusters' names. Fits that follow the seed
    make a seed comparison compare label sets, not networks.
    """
    joints = [s.joints for s in sequences]
    rows, reference = [], None
    for restarts in (10, 1):
        for seed in seeds:
            fit = ClusterLabeler(k, seed=seed, restarts=restarts).fit(joints)
            ids = np.concatenate([fit.predict(j) for j in joints])
            reference = ids if reference is None else reference
            rows.append([seed, restarts, f'{fit.inertia(joints):.3f}',
                         f'{100.0 * partition_agreement(ids, reference):.1f} %',
                         '; '.join(cluster_names(fit, joints, ids))])
    header = ['seed', 'starts', 'sum of squares per frame',
              f'grouped as seed {seeds[0]} (10 starts)', 'clusters']
    return '\n'.join(markdown_table(header, rows, 'rrrrl'))


def model_scheme(path) -> LabelScheme:
    """Return the label scheme stored in a model file (k-means clusters fitted in training)."""
    # Imported here: the model file needs torch, which no other report of labels does.
    from symlabel_ros.model.model_file import read_model_file, stored_label_scheme
    return stored_label_scheme(read_model_file(Path(path)))


def _scheme(args, sequences) -> LabelScheme:
    """
    Return the scheme of ``--model``, or ``--scheme``.

    A cluster scheme is fitted on the train split (``sequences`` when that is the split
    reported) as a training run on the train files fits it.
    """
    if args.model:
        return model_scheme(args.model)
    if args.scheme not in CLUSTER_SCHEMES:
        return LabelScheme.create(args.scheme)
    train = sequences if args.split == 'train' else load_by_folder(args.data, 'train')
    return LabelScheme.create(args.scheme, train, k=args.clusters)


def main(argv=None) -> int:
    """Print the label shares per action folder of a split, and over all of it."""
    parser = argparse.ArgumentParser(
        description='Share of each label per action folder of a CMU-Mocap or Human3.6M split.')
    parser.add_argument('--data', required=True,
                        help='CMU-Mocap root (cmu_mocap) or Human3.6M root (dataset.load)')
    parser.add_argument('--split', default='train',
                        choices=('train', 'validation', 'test'))
    parser.add_argument('--scheme', default='kinematic',
                        choices=RULE_SCHEMES + CLUSTER_SCHEMES + ('h36m11',),
                        help='label scheme (default kinematic); a cluster scheme is fitted '
                        'on the train split as a run on the train files fits it; h36m11: '
                        "the authors' Human3.6M label files")
    parser.add_argument('--clusters', type=int, default=8, metavar='K',
                        help='with a cluster scheme: k (default 8, as training)')
    parser.add_argument('--model', help='the label scheme of this model file instead (the '
                        'k-means clusters a training run fitted)')
    parser.add_argument('--min-share', type=float, default=0.01,
                        help='leave out labels below this share (default 0.01)')
    parser.add_argument('--segments', metavar='LABEL',
                        help='also audit this label: per action, how its segments move '
                        '(hip and foot travel, frames with no foot on the floor)')
    parser.add_argument('--fits', type=int, metavar='K',
                        help='instead: k-means fits of K clusters on the split from each of '
                        '--seeds, ten starts and one (how far the fit follows the seed)')
    parser.add_argument('--seeds', type=int, nargs='+', default=[0, 1, 2],
                        help='with --fits: the fit seeds (default 0 1 2)')
    args = parser.parse_args(argv)
    data = 'Human3.6M' if dataset.is_h36m(args.data) else 'CMU'
    if args.fits is not None:
        if args.fits < 1:
            parser.error('--fits: K must be >= 1')
        print(f'k-means fits, k = {args.fits}, {data} {args.split} split')
        print(fit_audit(load_by_folder(args.data, args.split), args.fits, args.seeds))
        return 0
    if args.clusters < 1:
        parser.error('--clusters: K must be >= 1')
    sequences = load_by_folder(args.data, args.split)
    scheme = _scheme(args, sequences)
    if args.segments:
        try:
            label_id(scheme, args.segments)
        except ValueError as error:
            parser.error(f'--segments: {error}')
    try:   # the h36m11 scheme on data without the authors' label files
        table = label_report(sequences, scheme, min_share=args.min_share)
    except ValueError as error:
        parser.error(f'--scheme {scheme.name}: {error}')
    print(f'{scheme.name} labels, {data} {args.split} split (50 Hz frames)')
    print(table)
    common = common_labels(sequences, scheme)
    print(f'{len(common)} labels cover at least 5 % of the frames each: {"; ".join(common)}')
    if args.segments:
        print(f'\n{args.segments!r} segments, {data} {args.split} split')
        print(segment_audit(sequences, scheme, args.segments))
    return 0
