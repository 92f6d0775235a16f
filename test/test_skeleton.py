# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The canonical skeleton and the source tables."""

import numpy as np
import pytest

from symlabel_ros import mocap, skeleton as sk


def test_canonical_order_and_bones():
    assert sk.JOINT_NAMES[:4] == ('pelvis', 'r_hip', 'r_knee', 'r_ankle')
    assert sk.NUM_JOINTS == 17 and len(sk.BONES) == 16
    assert all(sk.PARENTS[c] == p for p, c in sk.BONES)


def test_mirror_swaps_sides_and_is_an_involution():
    joints = np.random.default_rng(0).normal(size=(5, 17, 3))
    mirrored = sk.mirror(joints)
    l_hip, r_hip = sk.JOINT_INDEX['l_hip'], sk.JOINT_INDEX['r_hip']
    np.testing.assert_allclose(mirrored[:, l_hip, 1], -joints[:, r_hip, 1])
    np.testing.assert_allclose(sk.mirror(mirrored), joints)


def test_cmu_table_keeps_bone_lengths_and_sides(cmu_root):
    clip = mocap.load_expmap(cmu_root / 'test/walking/walking_1.txt', mocap.cmu_tree(cmu_root))
    lengths = sk.bone_lengths(clip.joints)
    assert lengths.std(axis=0).max() < 1e-3, 'rigid bones keep their length'
    # Thigh and shin are each about 0.4 m; left and right legs match within 2 cm.
    thigh = lengths[:, [sk.BONES.index((1, 2)), sk.BONES.index((4, 5))]].mean(0)
    assert np.all((0.3 < thigh) & (thigh < 0.5)) and abs(thigh[0] - thigh[1]) < 0.02
    # Facing +x while walking forward: the left hip is on +y of the right hip.
    left = clip.joints[:, sk.JOINT_INDEX['l_hip'], 1] - clip.joints[:, sk.JOINT_INDEX['r_hip'], 1]
    assert np.mean(left > 0) > 0.95


@pytest.mark.parametrize('name', ['cmu', 'h36m', *sk.TRACKER_LAYOUTS])
def test_tables_are_valid(name):
    src = sk.source(name)
    weights = src.weights
    assert weights.shape == (17, src.num_joints)
    np.testing.assert_allclose(weights.sum(axis=1), 1.0)


def test_k4abt_and_zed_map_named_joints():
    k4 = np.zeros((32, 3))
    k4[sk.K4ABT_JOINT_NAMES.index('KNEE_LEFT')] = (1, 2, 3)
    assert np.allclose(sk.source('k4abt').to_canonical(k4)[sk.JOINT_INDEX['l_knee']], (1, 2, 3))
    zed = np.zeros((18, 3))
    zed[sk.ZED18_JOINT_NAMES.index('R_HIP')] = (0, -0.1, 1)
    zed[sk.ZED18_JOINT_NAMES.index('L_HIP')] = (0, 0.1, 1)
    zed[sk.ZED18_JOINT_NAMES.index('NECK')] = (0, 0, 1.5)
    canonical = sk.source('zed18').to_canonical(zed)
    assert np.allclose(canonical[sk.JOINT_INDEX['pelvis']], (0, 0, 1))
    spine, thorax = canonical[sk.JOINT_INDEX['spine'], 2], canonical[sk.JOINT_INDEX['thorax'], 2]
    assert 1.0 < spine < thorax < 1.5


TRACKER_NAMES = {
    'k4abt': sk.K4ABT_JOINT_NAMES, 'zed18': sk.ZED18_JOINT_NAMES,
    'zed34': sk.K4ABT_JOINT_NAMES + ('LEFT_HEEL', 'RIGHT_HEEL'),   # BODY_34: k4abt + heels
    'zed38': sk.ZED38_JOINT_NAMES, 'coco17': sk.COCO17_JOINT_NAMES,
}


def _tokens(name: str) -> frozenset:
    """'KNEE_LEFT', 'LEFT_KNEE', 'L_KNEE', 'left_knee' and 'l_knee' alike."""
    words = name.lower().split('_')
    return frozenset({'left': 'l', 'right': 'r'}.get(w, w) for w in words)


@pytest.mark.parametrize('name', sorted(TRACKER_NAMES))
def test_each_tracker_layout_takes_the_limbs_of_their_own_name(name):
    """Catches a swapped side or a wrong index: l_knee must be the tracker's left knee."""
    names = TRACKER_NAMES[name]
    layout = sk.source(name)
    assert len(names) == layout.num_joints
    for joint, entry in zip(sk.JOINT_NAMES, layout.table):
        if isinstance(entry, int) and joint not in ('spine', 'thorax'):
            assert _tokens(names[entry]) == _tokens(joint), (name, joint, names[entry])
        elif isinstance(entry, int):
            assert 'spine' in _tokens(names[entry]), (name, joint, names[entry])


def test_zed38_and_coco17_build_the_joints_they_lack():
    zed = np.zeros((38, 3))
    zed[sk.ZED38_JOINT_NAMES.index('LEFT_EAR')] = (0, 0.08, 1.7)
    zed[sk.ZED38_JOINT_NAMES.index('RIGHT_EAR')] = (0, -0.08, 1.7)
    assert np.allclose(sk.source('zed38').to_canonical(zed)[sk.JOINT_INDEX['head']],
                       (0, 0, 1.7))
    coco = np.zeros((17, 3))
    for side, y in (('left', 0.1), ('right', -0.1)):
        coco[sk.COCO17_JOINT_NAMES.index(f'{side}_hip')] = (0, y, 1.0)
        coco[sk.COCO17_JOINT_NAMES.index(f'{side}_shoulder')] = (0, 2 * y, 1.5)
    canonical = sk.source('coco17').to_canonical(coco)
    assert np.allclose(canonical[sk.JOINT_INDEX['pelvis']], (0, 0, 1.0))
    assert np.allclose(canonical[sk.JOINT_INDEX['neck']], (0, 0, 1.5))
    spine, thorax = canonical[sk.JOINT_INDEX['spine'], 2], canonical[sk.JOINT_INDEX['thorax'], 2]
    assert 1.0 < spine < thorax < 1.5


def test_nan_source_joint_only_spoils_the_joints_that_use_it():
    zed = np.ones((18, 3))
    zed[sk.ZED18_JOINT_NAMES.index('L_EAR')] = np.nan
    canonical = sk.source('zed18').to_canonical(zed)
    assert np.isnan(canonical[sk.JOINT_INDEX['head']]).all()
    assert np.isfinite(np.delete(canonical, sk.JOINT_INDEX['head'], axis=0)).all()


def test_new_source_by_table_alone():
    table = list(range(17))
    table[0] = {0: 0.5, 1: 0.5}
    src = sk.SkeletonSource('mine', 20, table)
    joints = np.arange(60, dtype=float).reshape(20, 3)
    assert np.allclose(src.to_canonical(joints)[0], (joints[0] + joints[1]) / 2)
    with pytest.raises(ValueError, match='outside'):
        sk.SkeletonSource('bad', 10, list(range(17)))
    with pytest.raises(ValueError, match='unknown skeleton source'):
        sk.source('nope')
