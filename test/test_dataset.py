# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Splits by file, 50 Hz sequences and the evaluation windows."""

import collections

import numpy as np
import pytest

from symlabel_ros import dataset


def test_splits_are_disjoint_by_file(cmu_root):
    train = set(dataset.list_files(cmu_root, 'train'))
    val = set(dataset.list_files(cmu_root, 'validation'))
    test = set(dataset.list_files(cmu_root, 'test'))
    assert train and val and test
    assert not (train & val) and not (train & test) and not (val & test)
    assert len(train) + len(val) + len(test) == 96
    with pytest.raises(ValueError, match='unknown split'):
        dataset.list_files(cmu_root, 'dev')


def test_default_protocol_has_363_windows(cmu_root):
    test = dataset.load_cmu(cmu_root, 'test')
    windows = dataset.strided_windows(test, 100, 10)
    assert len(windows) == 363
    per_action = collections.Counter(test[w.sequence].action for w in windows)
    assert per_action == {'walking': 151, 'washwindow': 105, 'jumping': 77,
                          'basketball': 15, 'soccer': 15}
    assert all(w.start % 10 == 0 for w in windows)


def test_sequences_are_50hz_from_frame_0(cmu_root):
    (seq,) = [s for s in dataset.load_cmu(cmu_root, 'test') if s.name == 'walking_1']
    # 358 motion frames at 120 Hz last 2.975 s: grid points 0, 0.02, ..., 2.96.
    assert len(seq.joints) == 149


def test_random_protocols_are_fixed_by_seed(cmu_root):
    test = dataset.load_cmu(cmu_root, 'test')
    a = dataset.random_windows(test, 100, 8, seed=0)
    b = dataset.random_windows(test, 100, 8, seed=0)
    assert a == b and len(a) == 8 * 5
    many = dataset.random_windows(test, 100, 256, seed=0)
    assert len(many) == 256 * 5
    array = dataset.window_array(test, a, 100)
    assert array.shape == (40, 100, 17, 3) and np.isfinite(array).all()


def test_capture_glitches_split_a_file_into_clean_motion(cmu_root):
    joints = np.zeros((10, 17, 3))
    joints[:, :, 0] = np.arange(10)[:, None] * 0.02
    joints[6:, 3] += 0.5                      # an ankle jumps half a metre and stays
    parts = dataset.clean_segments(joints)
    assert [len(p) for p in parts] == [6, 4]
    for split in dataset.SPLITS:
        for seq in dataset.load_cmu(cmu_root, split):
            steps = np.linalg.norm(np.diff(seq.joints, axis=0), axis=-1)
            assert steps.max() <= dataset.MAX_JOINT_STEP_M, seq.name
    names = [s.name for s in dataset.load_cmu(cmu_root, 'train')]
    assert 'directing_traffic_1' in names and 'directing_traffic_1:2' in names
