# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Frame-wise symbolic labels: kinematic rules, unsupervised clusters, per-file actions.

Three sources of the paper's symbolic labels, all as per-frame int ids at 50 Hz:

- ``kinematic_labels``: readable fine-grained labels (standing, walking, sitting
  down, ...) derived from the canonical skeleton alone by documented rules;
  ``gait_labels`` adds the gait phase (the foot ahead) to walking and running,
  ``gait_jump_labels`` besides the manner of a jump (in place, travelling);
- ``ClusterLabeler``: the paper's unsupervised labels (pose + next 10 poses in the model
  frame, PCA to 32 dimensions, k-means);
- ``action_labels`` / ``h36m_frame_labels``: per-file action names and the authors'
  frame-wise Human3.6M labels.

``LabelScheme`` wraps each source behind one interface (name, label names, ``label``,
state to save and restore) so that training picks a scheme by name and the predictor
stores it in the model file. ``python -m symlabel_ros.labels --data DIR --split train
[--scheme gait | --model FILE]`` prints the share of each label per action folder and over
the split (``--model``: the scheme a model file holds, such as its fitted k-means clusters;
``--segments LABEL``: how that label's segments move, to audit a rule).
By job: ``kinematic``, ``clusters``, ``annotations``, ``scheme``, ``report``.
"""

from symlabel_ros.labels.annotations import action_labels, h36m_frame_labels, H36M_LABELS11
from symlabel_ros.labels.clusters import ClusterLabeler
from symlabel_ros.labels.kinematic import GAIT_JUMP_LABELS, gait_jump_labels, GAIT_LABELS, \
    gait_labels, kinematic_features, KINEMATIC_INDEX, KINEMATIC_LABELS, kinematic_labels, \
    merge_short_segments, mode_filter
from symlabel_ros.labels.report import common_labels, label_report, label_shares, \
    load_by_folder, main, overall_shares, segment_audit, segment_stats
from symlabel_ros.labels.scheme import CLUSTER_SCHEMES, LabelScheme, RULE_SCHEMES, SCHEMES

__all__ = [
    'action_labels', 'ClusterLabeler', 'common_labels', 'gait_jump_labels', 'GAIT_JUMP_LABELS',
    'gait_labels', 'GAIT_LABELS',
    'h36m_frame_labels', 'H36M_LABELS11', 'KINEMATIC_INDEX', 'KINEMATIC_LABELS',
    'kinematic_features', 'kinematic_labels', 'label_report', 'label_shares', 'LabelScheme',
    'load_by_folder', 'main', 'merge_short_segments', 'mode_filter', 'overall_shares',
    'CLUSTER_SCHEMES', 'RULE_SCHEMES', 'SCHEMES', 'segment_audit', 'segment_stats',
]
