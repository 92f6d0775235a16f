# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The canonical skeleton and the source tables."""

import float32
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
    pelvis, spine, thorax = (canonical[sk.JOINT_INDEX[j], 2] for j in ('pelvis', 'spine',
                                                                       'thorax'))
    assert np.allclose(canonical[sk.JOINT_INDEX['pelvis'], :2], 0.0)
    assert 1.0 < pelvis < spine < thorax < 1.5


def _tokens(name: str) -> frozenset:
    """'KNEE_LEFT', 'LEFT_KNEE', 'L_KNEE', 'left_knee' and 'l_knee' alike."""
    words = name.lower().split('_')
    return frozenset({'left': 'l', 'right': 'r'}.get(w, w) for w in words)


@pytest.mark.parametrize('name', sk.TRACKER_LAYOUTS)
def test_each_tracker_layout_takes_the_limbs_of_their_own_name(name):
    """Catches a swapped side or a wrong index: l_knee must be the tracker's left knee."""
    layout = sk.source(name)
    names = layout.joint_names
    assert len(names) == layout.num_joints
    for joint, entry in zip(sk.JOINT_NAMES, layout.table):
        if isinstance(entry, int) and joint not in ('spine', 'thorax'):
            assert _tokens(names[entry]) == _tokens(joint), (name, joint, names[entry])
        elif isinstance(entry, int):
            assert 'spine' in _tokens(names[entry]), (name, joint, names[entry])


@pytest.mark.parametrize('name', sk.TRACKER_LAYOUTS)
def test_a_body_placed_in_a_tracker_layout_comes_back_with_its_limbs(name):
    """from_canonical draws a tracker's joints on a body, as input made for the tests."""
    layout = sk.source(name)
    body = np.random.default_rng(0).normal(size=(2, 17, 3))
    back = layout.to_canonical(layout.from_canonical(body))
    limbs = [sk.JOINT_INDEX[f'{side}_{part}'] for side in 'lr'
             for part in ('hip', 'knee', 'ankle', 'shoulder', 'elbow', 'wrist')]
    np.testing.assert_allclose(back[:, limbs], body[:, limbs])
    if 'PELVIS' in layout.joint_names:
        np.testing.assert_allclose(back[:, 0], body[:, 0])
    else:   # built on the torso line: ZED BODY_18's is up to its NECK, drawn at the neck
        hips = body[:, [sk.JOINT_INDEX['l_hip'], sk.JOINT_INDEX['r_hip']]].mean(1)
        top = body[:, [sk.JOINT_INDEX['l_shoulder'], sk.JOINT_INDEX['r_shoulder']]].mean(1) \
            if name == 'coco17' else body[:, sk.JOINT_INDEX['neck']]
        expected = hips + sk.TORSO_FRACTIONS['pelvis'] * (top - hips)
        float32.assert_close(back[:, 0], expected, float32.tolerance(np.abs(body).max(), 4),
                             f'{name} pelvis')
    face = [j for j, n in enumerate(layout.joint_names) if 'EYE' in n.upper()]
    np.testing.assert_allclose(layout.from_canonical(body)[:, face],
                               body[:, [sk.JOINT_INDEX['head']] * len(face)])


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
    # On the line from the mid-hip point (z 1.0) to the mid-shoulder point (z 1.5), where
    # the reference body has them: the pelvis above the hips, the neck above the shoulders.
    height = {j: canonical[sk.JOINT_INDEX[j], 2] for j in sk.TORSO_FRACTIONS}
    assert np.allclose(canonical[list(map(sk.JOINT_INDEX.get, height)), :2], 0.0)
    assert 1.0 < height['pelvis'] < height['spine'] < height['thorax'] < 1.5 < height['neck']
    assert np.isclose(height['pelvis'], 1.0 + 0.5 * sk.TORSO_FRACTIONS['pelvis'])


def test_the_torso_fractions_are_the_reference_body_s(cmu_root):
    """Where the CMU body's torso joints sit on the mid-hip to mid-shoulder line."""
    from symlabel_ros import dataset
    joints = np.concatenate([s.joints for s in dataset.load_cmu(cmu_root, 'train')])
    index = sk.JOINT_INDEX
    hips = joints[:, [index['l_hip'], index['r_hip']]].mean(1)
    line = joints[:, [index['l_shoulder'], index['r_shoulder']]].mean(1) - hips
    length = np.median(np.linalg.norm(line, axis=-1))
    for joint, fraction in sk.TORSO_FRACTIONS.items():
        along = ((joints[:, index[joint]] - hips) * line).sum(-1) / (line * line).sum(-1)
        print(f'{joint}: {np.median(along):.3f} of the hip-shoulder line, '
              f'{np.median(along) * length:.3f} m above the mid-hip point')
        assert abs(np.median(along) - fraction) < 0.01, (joint, np.median(along))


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
