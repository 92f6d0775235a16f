# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""One interface for every label source: ``LabelScheme`` (name, names, labels, state)."""

from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros import mocap
from symlabel_ros.labels.annotations import action_labels, h36m_frame_labels, H36M_LABELS11
from symlabel_ros.labels.clusters import ClusterLabeler
from symlabel_ros.labels.kinematic import GAIT_JUMP_LABELS, gait_jump_labels, GAIT_LABELS, \
    gait_labels, KINEMATIC_LABELS, kinematic_labels


SCHEMES = ('kinematic', 'gait', 'gait_jumps', 'clusters', 'gait_clusters', 'actions',
           'h36m11')
# The rule-based schemes: their label names are fixed by this version's code.
_RULES = {'kinematic': (KINEMATIC_LABELS, kinematic_labels), 'gait': (GAIT_LABELS, gait_labels),
          'gait_jumps': (GAIT_JUMP_LABELS, gait_jump_labels)}
RULE_SCHEMES = tuple(_RULES)
# The schemes with a k-means fit: the pose clusters alone, or each gait label split by them.
CLUSTER_SCHEMES = ('clusters', 'gait_clusters')


def cluster_names(labeler: ClusterLabeler, joints: Sequence[np.ndarray],
                  ids: Optional[np.ndarray] = None) -> Tuple[str, ...]:
    """
    Name each cluster by the gait label most of its frames in ``joints`` carry.

    ``cluster 2: walking, left foot ahead``: k-means labels have no meaning of their own,
    and ``~/labels`` and the bag report show the names. A cluster no frame falls into
    keeps its bare name. ``ids``: the frames' cluster ids where the caller has them.
    """
    if ids is None:
        ids = np.concatenate([labeler.predict(j) for j in joints])
    rules = np.concatenate([gait_labels(j) for j in joints])
    names = []
    for cluster, bare in enumerate(labeler.label_names):
        held = np.bincount(rules[ids == cluster], minlength=len(GAIT_LABELS))
        names.append(f'{bare}: {GAIT_LABELS[held.argmax()]}' if held.any() else bare)
    return tuple(names)


def gait_cluster_names(clusters: Sequence[str]) -> Tuple[str, ...]:
    """Name the labels of ``gait_clusters``: every gait label with every cluster."""
    return tuple(f'{gait} + {cluster}' for gait in GAIT_LABELS for cluster in clusters)


@dataclass
class LabelScheme:
    """
    A label source by name: its label names, how to label a sequence, its state.

    ``kinematic``, ``gait`` (kinematic with the gait phase), ``gait_jumps`` (gait with
    jumping in place or travelling), ``clusters`` (k-means pose clusters) and
    ``gait_clusters`` (the gait label and the pose cluster of each frame together: where
    the person goes and how the body is held) label joints alone (``label``);
    ``actions`` (per-file action names) and ``h36m11`` (the authors' frame-wise labels)
    need the data set's annotation, so only ``label_sequence`` works for them.
    ``state_dict`` / ``from_state`` round-trip the scheme as numpy arrays for the model
    file.
    """

    name: str
    label_names: Tuple[str, ...]
    clusters: Optional[ClusterLabeler] = None

    @property
    def num_labels(self) -> int:
        return len(self.label_names)

    @property
    def from_joints(self) -> bool:
        """Tell whether labels come from the skeleton alone (usable on live input)."""
        return self.name in _RULES or self.name in CLUSTER_SCHEMES

    @classmethod
    def create(cls, name: str, sequences=(), k: int = 8, seed: int = 0,
               vocabulary: Optional[Sequence[str]] = None,
               skeleton_json=None) -> 'LabelScheme':
        """
        Make a scheme by name.

        ``clusters`` and ``gait_clusters`` fit and ``actions`` reads its vocabulary on
        ``sequences`` (``Sequence50`` or arrays [F, 17, 3]; training data only).
        """
        if name in _RULES:
            return cls(name, _RULES[name][0])
        if name in CLUSTER_SCHEMES:
            joints = [getattr(s, 'joints', s) for s in sequences]
            if not joints:
                raise ValueError(f'the {name} scheme needs training sequences to fit')
            labeler = ClusterLabeler(k, seed=seed).fit(joints)
            names = cluster_names(labeler, joints)
            return cls(name, names if name == 'clusters' else gait_cluster_names(names),
                       labeler)
        if name == 'actions':
            if vocabulary is None:
                vocabulary = sorted({s.action for s in sequences})
            if not vocabulary:
                raise ValueError('the actions scheme needs a vocabulary or sequences')
            return cls(name, tuple(vocabulary))
        if name == 'h36m11':
            names = H36M_LABELS11 if skeleton_json is None else tuple(
                mocap.h36m_label_names(skeleton_json))
            return cls(name, names)
        raise ValueError(f'unknown label scheme {name!r}; use one of {SCHEMES}')

    def label(self, joints: np.ndarray) -> np.ndarray:
        """Label ids [F] of joints [F, 17, 3] (the rule and cluster schemes)."""
        if self.name in _RULES:
            return _RULES[self.name][1](joints)
        if self.name == 'clusters':
            return self.clusters.predict(joints)
        if self.name == 'gait_clusters':
            return gait_labels(joints) * self.clusters.k + self.clusters.predict(joints)
        raise ValueError(f'the {self.name} scheme needs data set labels: use '
                         'label_sequence')

    def label_sequence(self, sequence) -> np.ndarray:
        """Label ids [F] of a ``Sequence50`` under this scheme."""
        if self.from_joints:
            return self.label(sequence.joints)
        if self.name == 'actions':
            return action_labels([sequence], self.label_names)[0][0]
        if sequence.labels is None:
            raise ValueError(f'{sequence.name} has no frame-wise labels')
        return h36m_frame_labels(sequence.labels, len(sequence.joints), self.num_labels)

    def state_dict(self) -> Dict[str, np.ndarray]:
        """Return the scheme as numpy arrays; cluster state under keys 'clusters.*'."""
        state = {'scheme': np.array(self.name), 'label_names': np.array(self.label_names)}
        if self.clusters is not None:
            state.update({f'clusters.{k}': v for k, v in self.clusters.state_dict().items()})
        return state

    @classmethod
    def from_state(cls, state: Dict[str, np.ndarray]) -> 'LabelScheme':
        name = str(np.asarray(state['scheme']))
        if name not in SCHEMES:
            raise ValueError(f'unknown label scheme {name!r} in the state')
        names = tuple(str(n) for n in np.asarray(state['label_names']).reshape(-1))
        clusters = None
        if name in CLUSTER_SCHEMES:
            clusters = ClusterLabeler.from_state(
                {k[len('clusters.'):]: v for k, v in state.items()
                 if k.startswith('clusters.')})
        if names != _code_names(name, names, clusters):
            raise ValueError(f"{name} label names in the state differ from this version's")
        return cls(name, names, clusters)


def _code_names(name: str, names: Tuple[str, ...], clusters: Optional[ClusterLabeler]
                ) -> Tuple[str, ...]:
    """
    Return the label names this version's code gives a stored scheme.

    The rules' names are fixed, and ``gait_clusters`` numbers its labels by the gait labels:
    a model file from rules of other names would read other labels. Fitted cluster names
    and data set vocabularies are the state's own.
    """
    if name in _RULES:
        return _RULES[name][0]
    if name == 'gait_clusters':
        return gait_cluster_names([n.split(' + ', 1)[-1] for n in names[:clusters.k]])
    return names
