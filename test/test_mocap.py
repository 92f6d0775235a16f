# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Expmap loaders, forward kinematics and bad files."""

import json

import numpy as np
import pytest

from symlabel_ros import mocap, skeleton as sk


def test_fk_matches_reference_vectors(cmu_root):
    ref = np.load(cmu_root / 'fk_reference_walking_1.npz')
    tree = mocap.cmu_tree(cmu_root)
    positions = mocap.forward_kinematics(ref['expmap'], tree)
    np.testing.assert_allclose(positions, ref['joints_asf_units'], atol=1e-6)
    np.testing.assert_allclose(positions * tree.unit_m, ref['joints_m'], atol=1e-6)


def test_loader_gives_metres_in_rep103(cmu_root):
    clip = mocap.load_expmap(cmu_root / 'test/walking/walking_1.txt', mocap.cmu_tree(cmu_root))
    # 359 rows: the first, the skeleton's rest pose, is dropped.
    assert clip.rate == 120 and clip.joints.shape == (358, 17, 3)
    first_step = np.abs(clip.joints[1] - clip.joints[0]).max()
    assert first_step < 0.05, f'the first frame jumps {first_step:.2f} m: a rest pose?'

    pelvis = clip.joints[:, sk.JOINT_INDEX['pelvis']]
    assert 0.85 < pelvis[:, 2].mean() < 1.1, 'z is up, pelvis about 1 m high'
    ankles = clip.joints[:, [sk.JOINT_INDEX['r_ankle'], sk.JOINT_INDEX['l_ankle']], 2]
    assert ankles.min() < 0.15
    speed = np.linalg.norm(pelvis[-1, :2] - pelvis[0, :2]) / clip.duration
    assert 1.1 < speed < 1.4


def _write_h36m(tmp_path, frames):
    path = tmp_path / 'S1_walking_1.txt'
    path.write_text('\n'.join(','.join(f'{v:.6f}' for v in row) for row in frames) + '\n')
    return path


def test_h36m_loader_on_a_written_file(tmp_path, h36m_skeleton):
    tree = mocap.h36m_tree(h36m_skeleton)
    frames = np.zeros((4, 99))
    frames[:, 0] = [0, 100, 200, 300]  # root x in mm
    frames[:, 1] = 900.0  # root height in the tree's y-up axes
    clip = mocap.load_expmap(_write_h36m(tmp_path, frames), tree)
    assert clip.rate == 50 and clip.joints.shape == (4, 17, 3)
    pelvis = clip.joints[:, 0]
    np.testing.assert_allclose(pelvis[:, 2], 0.9)  # y up becomes z up, in metres
    np.testing.assert_allclose(pelvis[:, 1], [0, 0.1, 0.2, 0.3])  # x (left) becomes y
    lengths = sk.bone_lengths(clip.joints[0])
    shin = lengths[sk.BONES.index((2, 3))]
    assert shin == pytest.approx(0.454206, abs=1e-5)


def test_h36m_label_file(tmp_path, h36m_skeleton):
    names = mocap.h36m_label_names(h36m_skeleton)
    assert len(names) == 11 and names[-1] == 'walking'
    ids = [7, 7, 10, 10]
    path = tmp_path / 'label11_S1_walking_1.txt'
    path.write_text('\n'.join(' '.join('1' if j == i else '0' for j in range(11))
                              for i in ids))
    assert mocap.read_label_file(path).tolist() == ids
    path.write_text('1 1 0 0 0 0 0 0 0 0 0\n')
    with pytest.raises(mocap.DataFileError, match=':1: a frame must have exactly one'):
        mocap.read_label_file(path)


def test_labelled_h36m_clip_checks_lengths(tmp_path, h36m_skeleton):
    motion = _write_h36m(tmp_path, np.zeros((3, 99)))
    labels = tmp_path / 'labels.txt'
    labels.write_text('0 0 0 0 0 0 0 1 0 0 0\n' * 2)
    with pytest.raises(mocap.DataFileError, match='2 label frames for 3 motion frames'):
        mocap.load_h36m_labelled(motion, labels, h36m_skeleton)


@pytest.mark.parametrize('content, message', [
    ('', 'empty file'),
    ('1,2,3\n', ':1: expected 117 values, found 3'),
    (','.join(['0'] * 117) + '\n' + ','.join(['0'] * 50), ':2: expected 117 values, found 50'),
    (','.join(['0'] * 116 + ['abc']), ":1: not a number: 'abc'"),
])
def test_bad_files_name_file_and_line(tmp_path, cmu_root, content, message):
    path = tmp_path / 'bad.txt'
    path.write_text(content)
    with pytest.raises(mocap.DataFileError, match=message) as info:
        mocap.load_expmap(path, mocap.cmu_tree(cmu_root))
    assert str(path) in str(info.value)


def test_trailing_comma_is_accepted(tmp_path, cmu_root):
    path = tmp_path / 'ok.txt'
    path.write_text(','.join(['0'] * 117) + ',\n')
    assert mocap.load_expmap(path, mocap.cmu_tree(cmu_root)).joints.shape == (1, 17, 3)


def test_tree_json_is_read(cmu_root):
    info = json.loads((cmu_root / 'skeleton.json').read_text())
    assert mocap.cmu_tree(cmu_root).columns == 3 + 3 * len(info['parents'])
