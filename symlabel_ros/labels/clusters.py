# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The paper's unsupervised labels: pose and next poses in the model frame, PCA, k-means."""

from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros.model_frame import ModelFrame


def _cluster_features(joints: np.ndarray, future: int) -> np.ndarray:
    """
    Per-frame features [F, (future + 1) * 51]: pose and next poses in its model frame.

    Frame i's window is poses i..i+future (the last pose repeated past the end), in the
    heading-aligned frame of pose i (``ModelFrame``: pelvis ground point, facing +x).
    """
    j = np.asarray(joints, dtype=float)
    if j.ndim != 3 or j.shape[1:] != (17, 3) or len(j) == 0:
        raise ValueError(f'expected joints [F, 17, 3] with F >= 1, got shape {j.shape}')
    idx = np.minimum(np.arange(len(j))[:, None] + np.arange(future + 1)[None], len(j) - 1)
    windows = j[idx]                                   # [F, future + 1, 17, 3]
    frame = ModelFrame.from_pose(j)
    return frame.to_model(windows).reshape(len(j), -1)


def _kmeans_pp(x: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    centres = [x[rng.integers(len(x))]]
    dist = np.sum((x - centres[0]) ** 2, axis=1)
    for _ in range(1, k):
        total = dist.sum()
        if total <= 0.0:
            pick = rng.integers(len(x))
        else:
            pick = int(np.searchsorted(np.cumsum(dist), rng.random() * total))
            pick = min(pick, len(x) - 1)
        centres.append(x[pick])
        dist = np.minimum(dist, np.sum((x - x[pick]) ** 2, axis=1))
    return np.array(centres)


def _nearest(x: np.ndarray, centres: np.ndarray) -> np.ndarray:
    d = (np.sum(x ** 2, axis=1)[:, None] - 2.0 * x @ centres.T
         + np.sum(centres ** 2, axis=1)[None])
    return d.argmin(axis=1)


def _inertia(x: np.ndarray, centres: np.ndarray) -> float:
    """Within-cluster sum of squares of ``x`` about its nearest ``centres``."""
    return float(np.sum((x - centres[_nearest(x, centres)]) ** 2))


def partition_agreement(a: np.ndarray, b: np.ndarray) -> float:
    """
    Share of frames two cluster id sequences group alike, whatever their numbering.

    Each cluster of ``a`` is matched to the cluster of ``b`` most of its frames fall in.
    """
    table = np.zeros((a.max() + 1, b.max() + 1))
    np.add.at(table, (a, b), 1)
    return float(table.max(axis=1).sum() / len(a))


class ClusterLabeler:
    """
    The paper's unsupervised labels: pose + next ``future`` poses, PCA, k-means.

    Each frame's feature is the pose and its next ``future`` poses (the last pose
    repeated at the end of a sequence) in the frame's own heading-aligned model frame,
    flattened; PCA (eigenvectors of the training features' covariance) keeps ``pca_dims``
    dimensions; k-means with k-means++ initialisation and a fixed seed clusters them,
    ``restarts`` times, keeping the fit with the least within-cluster sum of squares: one
    start lands in a local optimum for some seeds (k = 4 on CMU: one walking cluster
    instead of the left and the right foot ahead), and the labels would follow the seed.
    ``predict`` gives every frame its nearest centre. Fit it on training data only.
    """

    def __init__(self, k: int, pca_dims: int = 32, future: int = 10, seed: int = 0,
                 iterations: int = 100, max_fit_frames: int = 50000, restarts: int = 10):
        if k < 1 or pca_dims < 1 or future < 0 or restarts < 1:
            raise ValueError('k, pca_dims and restarts must be >= 1 and future >= 0')
        self.k, self.pca_dims, self.future, self.seed = int(k), int(pca_dims), int(future), \
            int(seed)
        self.iterations, self.max_fit_frames = int(iterations), int(max_fit_frames)
        self.restarts = int(restarts)
        self.mean: Optional[np.ndarray] = None
        self.components: Optional[np.ndarray] = None
        self.centres: Optional[np.ndarray] = None

    @property
    def label_names(self) -> Tuple[str, ...]:
        return tuple(f'cluster {i}' for i in range(self.k))

    def _project(self, features: np.ndarray) -> np.ndarray:
        return (features - self.mean) @ self.components.T

    def _embed(self, joints: np.ndarray) -> np.ndarray:
        """PCA coordinates [F, pca_dims] of each frame of joints [F, 17, 3]."""
        return self._project(_cluster_features(joints, self.future))

    def fit(self, sequences: Sequence[np.ndarray]) -> 'ClusterLabeler':
        """Fit PCA and k-means on the frames of ``sequences`` ([F, 17, 3] each)."""
        feats = np.concatenate([_cluster_features(s, self.future) for s in sequences])
        rng = np.random.default_rng(self.seed)
        if len(feats) > self.max_fit_frames:
            feats = feats[np.sort(rng.choice(len(feats), self.max_fit_frames, False))]
        if len(feats) < self.k:
            raise ValueError(f'{len(feats)} frames cannot make {self.k} clusters')
        self.mean = feats.mean(axis=0)
        # PCA from the covariance's eigenvectors (the right singular vectors of the
        # centred features, far cheaper than their SVD for many frames).
        centred = feats - self.mean
        values, vectors = np.linalg.eigh(centred.T @ centred / len(centred))
        vt = vectors[:, np.argsort(-values, kind='stable')[:self.pca_dims]].T
        # Fix the sign of each component so the fit is deterministic across LAPACKs.
        signs = np.sign(vt[np.arange(len(vt)), np.abs(vt).argmax(axis=1)])
        self.components = vt * signs[:, None]
        x = self._project(feats)
        fits = [self._kmeans(x, rng) for _ in range(self.restarts)]
        self.centres = min(fits, key=lambda centres: _inertia(x, centres))
        return self

    def _kmeans(self, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Lloyd's iterations from a k-means++ start: centres [k, pca_dims]."""
        centres = _kmeans_pp(x, self.k, rng)
        for _ in range(self.iterations):
            assign = _nearest(x, centres)
            onehot = np.zeros((len(x), self.k))
            onehot[np.arange(len(x)), assign] = 1.0
            counts, sums = onehot.sum(axis=0), onehot.T @ x
            new = np.where(counts[:, None] > 0, sums / np.maximum(counts, 1)[:, None],
                           centres)
            converged = np.allclose(new, centres, atol=1e-10, rtol=0.0)
            centres = new
            if converged:
                break
        return centres

    def inertia(self, sequences: Sequence[np.ndarray]) -> float:
        """Within-cluster sum of squares per frame of ``sequences`` (the fit's criterion)."""
        x = np.concatenate([self._embed(s) for s in sequences])
        return _inertia(x, self.centres) / len(x)

    def predict(self, joints: np.ndarray) -> np.ndarray:
        """Cluster ids [F] of a sequence [F, 17, 3]: the nearest centre of each frame."""
        if self.centres is None:
            raise RuntimeError('ClusterLabeler.predict before fit or from_state')
        return _nearest(self._embed(joints), self.centres)

    def state_dict(self) -> Dict[str, np.ndarray]:
        """Everything ``from_state`` needs, as numpy arrays (fits in a model file)."""
        if self.centres is None:
            raise RuntimeError('ClusterLabeler.state_dict before fit')
        return {'k': np.array(self.k), 'pca_dims': np.array(self.pca_dims),
                'future': np.array(self.future), 'seed': np.array(self.seed),
                'mean': self.mean.copy(), 'components': self.components.copy(),
                'centres': self.centres.copy()}

    @classmethod
    def from_state(cls, state: Dict[str, np.ndarray]) -> 'ClusterLabeler':
        labeler = cls(int(state['k']), int(state['pca_dims']), int(state['future']),
                      int(state['seed']))
        labeler.mean = np.asarray(state['mean'], dtype=float)
        labeler.components = np.asarray(state['components'], dtype=float)
        labeler.centres = np.asarray(state['centres'], dtype=float)
        if labeler.centres.shape[0] != labeler.k:
            raise ValueError('cluster state: centres do not match k')
        return labeler
