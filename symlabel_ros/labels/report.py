# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The share of each label per action folder (``python -m symlabel_ros.labels``)."""

import argparse
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from symlabel_ros import mocap
from symlabel_ros.labels.scheme import LabelScheme, RULE_SCHEMES
from symlabel_ros.tables import markdown_table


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
    Load a CMU split as 50 Hz ``Sequence50`` whose action is the folder name.

    Unlike ``dataset.load_cmu`` this keeps ``walking_extra`` apart from ``walking``.
    """
    from symlabel_ros import dataset
    tree = mocap.cmu_tree(root)
    out = []
    for path in dataset.list_files(root, split):
        clip = mocap.load_expmap(path, tree, path.parent.name)
        out.append(dataset.Sequence50(dataset.clip_to_50hz(clip), path.stem,
                                      path.parent.name))
    return out


def overall_shares(sequences, scheme: LabelScheme) -> np.ndarray:
    """Share of each label over all frames of ``sequences``."""
    counts = sum(count * share for count, share in label_shares(sequences, scheme).values())
    return counts / max(counts.sum(), 1.0)


def common_labels(sequences, scheme: LabelScheme, least: float = 0.05) -> List[str]:
    """Name the labels that cover at least ``least`` of the frames, with their share."""
    shares = overall_shares(sequences, scheme)
    return [f'{scheme.label_names[i]} {100.0 * shares[i]:.1f} %'
            for i in np.argsort(-shares, kind='stable') if shares[i] >= least]


def model_scheme(path) -> LabelScheme:
    """Return the label scheme stored in a model file (k-means clusters fitted in training)."""
    # Imported here: the model file needs torch, which no other report of labels does.
    from symlabel_ros.model.model_file import read_model_file, stored_label_scheme
    return stored_label_scheme(read_model_file(Path(path)))


def main(argv=None) -> int:
    """Print the label shares per action folder of a CMU split, and over all of it."""
    parser = argparse.ArgumentParser(
        description='Share of each label per action folder of a CMU split.')
    parser.add_argument('--data', required=True, help='CMU mocap root (cmu_mocap)')
    parser.add_argument('--split', default='train',
                        choices=('train', 'validation', 'test'))
    parser.add_argument('--scheme', default='kinematic', choices=RULE_SCHEMES,
                        help='rule-based label scheme (default kinematic)')
    parser.add_argument('--model', help='the label scheme of this model file instead (the '
                        'k-means clusters a training run fitted)')
    parser.add_argument('--min-share', type=float, default=0.01,
                        help='leave out labels below this share (default 0.01)')
    args = parser.parse_args(argv)
    scheme = model_scheme(args.model) if args.model else LabelScheme.create(args.scheme)
    sequences = load_by_folder(args.data, args.split)
    print(f'{scheme.name} labels, CMU {args.split} split (50 Hz frames)')
    print(label_report(sequences, scheme, min_share=args.min_share))
    common = common_labels(sequences, scheme)
    print(f'{len(common)} labels cover at least 5 % of the frames each: {"; ".join(common)}')
    return 0
