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


def test_default_protocol_has_366_windows(cmu_root):
    test = dataset.load_cmu(cmu_root, 'test')
    windows = dataset.strided_windows(test, 100, 10)
    assert len(windows) == 366
    per_action = collections.Counter(test[w.sequence].action for w in windows)
    assert per_action == {'walking': 154, 'washwindow': 105, 'jumping': 77,
                          'basketball': 15, 'soccer': 15}
    assert all(w.start % 10 == 0 for w in windows)


def test_sequences_are_50hz_from_frame_0(cmu_root):
    (seq,) = [s for s in dataset.load_cmu(cmu_root, 'test') if s.name == 'walking_1']
    # 359 frames at 120 Hz last 2.983 s: grid points 0, 0.02, ..., 2.98.
    assert len(seq.joints) == 150


def test_random_protocols_are_fixed_by_seed(cmu_root):
    test = dataset.load_cmu(cmu_root, 'test')
    a = dataset.random_windows(test, 100, 8, seed=0)
    b = dataset.random_windows(test, 100, 8, seed=0)
    assert a == b and len(a) == 8 * 5
    many = dataset.random_windows(test, 100, 256, seed=0)
    assert len(many) == 256 * 5
    array = dataset.window_array(test, a, 100)
    assert array.shape == (40, 100, 17, 3) and np.isfinite(array).all()
