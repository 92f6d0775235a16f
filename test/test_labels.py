# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Kinematic, unsupervised and per-file labels: rules on real CMU clips and synthetic motion."""

import numpy as np
import pytest

from symlabel_ros import labels as lb
from symlabel_ros.augment import turn_about_z
from symlabel_ros.dataset import Sequence50
from symlabel_ros.labels import clusters, kinematic
from symlabel_ros.skeleton import JOINT_INDEX as J, mirror

NAMES = lb.KINEMATIC_LABELS
SHIN, THIGH, ANKLE_Z = 0.42, 0.42, 0.08


def _id(name):
    return NAMES.index(name)


def _pose(shin_deg=0.0, thigh_deg=0.0, pitch_deg=0.0):
    """Facing +x: shins tilted forward, thighs tilted back, torso pitched forward."""
    p = np.zeros((17, 3))
    a, b, c = np.radians([shin_deg, thigh_deg, pitch_deg])
    for side, hip_y in (('r', -0.1), ('l', 0.1)):
        ankle = np.array([0.0, hip_y, ANKLE_Z])
        knee = ankle + SHIN * np.array([np.sin(a), 0.0, np.cos(a)])
        p[J[side + '_ankle']], p[J[side + '_knee']] = ankle, knee
        p[J[side + '_hip']] = knee + THIGH * np.array([-np.sin(b), 0.0, np.cos(b)])
    mid = 0.5 * (p[J['r_hip']] + p[J['l_hip']])
    up = np.array([np.sin(c), 0.0, np.cos(c)])
    for name, length in (('pelvis', 0.1), ('spine', 0.2), ('thorax', 0.33),
                         ('neck', 0.5), ('head', 0.6)):
        p[J[name]] = mid + length * up
    for side, shoulder_y in (('r', -0.18), ('l', 0.18)):
        shoulder = p[J['thorax']] + np.array([0.0, shoulder_y, 0.0])
        p[J[side + '_shoulder']] = shoulder
        p[J[side + '_elbow']] = shoulder - np.array([0.0, 0.0, 0.28])
        p[J[side + '_wrist']] = shoulder - np.array([0.0, 0.0, 0.52])
    return p


def _motion(keys, seconds):
    """50 Hz poses easing between keyframes (dicts of ``_pose`` arguments)."""
    frames = []
    for k0, k1, duration in zip(keys[:-1], keys[1:], seconds):
        n = int(round(duration * 50))
        for i in range(n):
            u = 0.5 - 0.5 * np.cos(np.pi * i / n)
            frames.append(_pose(**{k: (1 - u) * k0.get(k, 0.0) + u * k1.get(k, 0.0)
                                   for k in set(k0) | set(k1)}))
    frames.append(_pose(**keys[-1]))
    return np.array(frames)


def _segments(labels):
    """Run-length labels as a list of (name, frames)."""
    starts, ends = kinematic.segment_bounds(labels)
    return [(NAMES[labels[s]], e - s) for s, e in zip(starts, ends)]


def _share(labels, *names):
    return float(np.isin(labels, [_id(n) for n in names]).mean())


STAND = {}
SIT = {'thigh_deg': 90.0}
SQUAT = {'shin_deg': 40.0, 'thigh_deg': 100.0, 'pitch_deg': 30.0}
LEAN = {'pitch_deg': 70.0}
KNEEL = {'shin_deg': -90.0, 'thigh_deg': -20.0}
FLOOR = {'shin_deg': 45.0, 'thigh_deg': 135.0}


@pytest.fixture(scope='module')
def by_folder(cmu_root):
    """CMU train and test sequences by action folder (walking_extra kept apart)."""
    out = {}
    for split in ('train', 'test'):
        for seq in lb.load_by_folder(cmu_root, split):
            out.setdefault(seq.action, []).append(seq)
    return out


def _folder_labels(by_folder, folder):
    return [lb.kinematic_labels(s.joints) for s in by_folder[folder]]


def test_vocabulary():
    required = ('standing', 'walking', 'steps', 'running', 'jumping', 'squatting',
                'leaning down', 'kneeling', 'sitting', 'sitting down', 'standing up')
    assert set(required) <= set(NAMES)
    assert len(set(NAMES)) == len(NAMES) <= 14


def test_walking_files_are_walking(by_folder):
    for folder, least in (('walking', 0.9), ('walking_extra', 0.8)):
        labels = np.concatenate(_folder_labels(by_folder, folder))
        assert _share(labels, 'walking') >= least, folder


def test_running_files_are_running(by_folder):
    for labels in _folder_labels(by_folder, 'running'):
        assert _share(labels, 'running') >= 0.9


def test_jumping_files_contain_jumping(by_folder):
    per_file = _folder_labels(by_folder, 'jumping')
    assert all((labels == _id('jumping')).any() for labels in per_file)
    assert _share(np.concatenate(per_file), 'jumping') >= 0.5


def test_gesture_files_stay_in_place(by_folder):
    signal = np.concatenate(_folder_labels(by_folder, 'basketball_signal'))
    assert _share(signal, 'standing', 'gesturing') >= 0.9
    for folder in ('directing_traffic', 'washwindow'):
        labels = np.concatenate(_folder_labels(by_folder, folder))
        assert _share(labels, 'standing', 'gesturing') >= 0.4, folder
        assert _share(labels, 'standing', 'gesturing', 'turning', 'steps',
                      'leaning down') >= 0.9, folder
        assert _share(labels, 'running', 'jumping', 'walking') <= 0.05, folder


def test_invariant_to_floor_height_heading_and_position(by_folder):
    joints = by_folder['jumping'][0].joints
    base = lb.kinematic_labels(joints)
    yaw = 2.1
    moved = turn_about_z(joints, yaw, [5.0, -3.0, 0.7])
    assert np.mean(lb.kinematic_labels(moved) == base) >= 0.99


@pytest.mark.parametrize('label', [lb.kinematic_labels, lb.gait_labels, lb.gait_jump_labels])
def test_labels_depend_on_a_bounded_window(by_folder, label):
    joints = np.concatenate([s.joints for s in by_folder['jumping']]
                            + [s.joints for s in by_folder['walking']])
    full = label(joints)
    radius = 200  # 4 s, above the 3.5 s the windows add up to
    for centre in range(radius, len(joints) - radius, 331):
        part = label(joints[centre - radius:centre + radius + 1])
        assert part[radius] == full[centre], centre


def test_deterministic_on_10000_frames(by_folder):
    # Its speed is make bench's business: a loaded test machine must not fail this.
    joints = np.concatenate([s.joints for seqs in by_folder.values() for s in seqs])[:10000]
    assert len(joints) == 10000
    first = lb.kinematic_labels(joints)
    assert first.shape == (10000,) and first.dtype.kind == 'i'
    np.testing.assert_array_equal(lb.kinematic_labels(joints), first)


GAIT = lb.GAIT_LABELS


def _gait_split(labels):
    """Gait label ids -> (frames with the left / right foot ahead, of walking or running)."""
    names = np.array(GAIT)[labels]
    return (np.char.endswith(names, 'left foot ahead'),
            np.char.endswith(names, 'right foot ahead'))


def test_gait_labels_alternate_with_the_steps_of_real_walking(by_folder):
    for seq in by_folder['walking'] + by_folder['running']:
        gait = lb.gait_labels(seq.joints)
        left, right = _gait_split(gait)
        assert 0.25 <= left.sum() / max(left.sum() + right.sum(), 1) <= 0.75, seq.name
        starts, ends = kinematic.segment_bounds(gait)
        steps = (left | right)[starts]
        steps[[0, -1]] = False  # whole steps only (the clip cuts the first and the last)
        # a step lasts 0.3-0.8 s walking, 0.2-0.5 s running (CMU's speeds)
        assert 10 <= np.median((ends - starts)[steps]) <= 40, seq.name
        # the foot that the label names is ahead along the heading (but near the swap,
        # where short segments joined their neighbours)
        inside = np.repeat(steps, ends - starts)
        ahead = kinematic.kinematic_features(seq.joints)['left_ahead']
        named_foot_ahead = np.where(left, ahead > 0, ahead < 0)
        assert np.mean(named_foot_ahead[inside]) >= 0.9, seq.name


def test_gait_labels_are_the_kinematic_labels_with_the_foot_ahead(by_folder):
    for seq in by_folder['jumping'] + by_folder['walking'] + by_folder['soccer']:
        gait = np.array(GAIT)[lb.gait_labels(seq.joints)]
        coarse = np.array(NAMES)[lb.kinematic_labels(seq.joints)]
        base = np.array([name.split(',')[0] for name in gait])
        np.testing.assert_array_equal(base, coarse)


def test_mirrored_motion_swaps_the_foot_ahead(by_folder):
    for seq in by_folder['walking']:
        left, right = _gait_split(lb.gait_labels(seq.joints))
        mirrored_left, mirrored_right = _gait_split(lb.gait_labels(mirror(seq.joints)))
        assert np.mean(mirrored_right[left]) >= 0.95 and np.mean(mirrored_left[right]) >= 0.95


def test_synthetic_sitting_down_then_sitting_and_standing_up():
    segments = _segments(lb.kinematic_labels(_motion([STAND, STAND, SIT, SIT],
                                                     [1.0, 1.5, 2.0])))
    assert [name for name, _ in segments] == ['standing', 'sitting down', 'sitting']
    assert segments[-1][1] >= 75
    segments = _segments(lb.kinematic_labels(_motion([SIT, SIT, STAND, STAND],
                                                     [1.0, 1.5, 2.0])))
    assert [name for name, _ in segments] == ['sitting', 'standing up', 'standing']


def test_synthetic_squat_lean_kneel_and_floor_sitting():
    squat = _segments(lb.kinematic_labels(
        _motion([STAND, STAND, SQUAT, SQUAT, STAND, STAND], [1.0, 1.2, 2.0, 1.2, 1.0])))
    assert ('squatting', 107) <= max(s for s in squat if s[0] == 'squatting')
    assert [n for n, _ in squat][0] == [n for n, _ in squat][-1] == 'standing'
    assert 'sitting' not in [n for n, _ in squat]
    for target, name in ((LEAN, 'leaning down'), (KNEEL, 'kneeling'), (FLOOR, 'sitting')):
        labels = lb.kinematic_labels(_motion([STAND, STAND, target, target],
                                             [1.0, 1.5, 2.0]))
        assert NAMES[labels[0]] == 'standing'
        assert np.all(labels[-60:] == _id(name)), name


def _jump(hold_s=0.0, flight_s=0.3, height=0.2):
    """Stand, crouch (holding the squat ``hold_s``), jump ``height`` m, land, stand."""
    keys = [STAND, STAND, SQUAT] + ([SQUAT] if hold_s else []) + [STAND]
    before = _motion(keys, [1.0, 0.5] + ([hold_s] if hold_s else []) + [0.25])
    u = np.linspace(0.0, 1.0, int(round(flight_s * 50)) + 2)[1:-1]
    flight = np.repeat(before[-1:], len(u), 0)
    flight[:, :, 2] += (4.0 * height * u * (1.0 - u))[:, None]
    landing = _motion([STAND, SQUAT, STAND, STAND], [0.2, 0.5, 1.0])
    return np.concatenate([before, flight, landing])


def test_synthetic_jump_with_its_crouch_and_recovery_is_jumping():
    # The landing's recovery is no standing up: it belongs to the jump.
    names = [name for name, _ in _segments(lb.kinematic_labels(_jump()))]
    assert names == ['standing', 'jumping', 'standing']
    # A squat held 2 s before a jump stays a squat.
    names = [name for name, _ in _segments(lb.kinematic_labels(_jump(hold_s=2.0)))]
    assert names == ['standing', 'sitting down', 'squatting', 'jumping', 'standing']


def _broad_jump(travel_m):
    """``_jump`` whose flight carries the body ``travel_m`` forward (+x)."""
    joints = _jump()
    airborne = np.flatnonzero(joints[:, J['r_ankle'], 2] > ANKLE_Z + 0.01)
    first, last = airborne[0], airborne[-1]
    u = np.clip((np.arange(len(joints)) - first) / (last - first), 0.0, 1.0)
    joints[:, :, 0] += (travel_m * u)[:, None]
    return joints


def _manners(joints):
    """Return the manners the gait labels give jumping frames ('in place', 'travelling')."""
    names = np.array(lb.GAIT_JUMP_LABELS)[lb.gait_jump_labels(joints)]
    return {name.split(', ')[1] for name in names if name.startswith('jumping')}


def test_a_jump_is_travelling_where_its_flight_carries_the_body():
    assert _manners(_jump()) == {'in place'}
    assert _manners(_broad_jump(0.1)) == {'in place'}
    assert _manners(_broad_jump(0.8)) == {'travelling'}


def test_real_broad_jumps_travel_and_hops_stay_in_place(by_folder):
    # CMU's jumping files: single broad jumps (the hip lands over a metre from where it
    # took off) and hopping in place (a few centimetres over seconds of hops).
    manners = {}
    for seq in by_folder['jumping']:
        labels = lb.kinematic_labels(seq.joints)
        frames = np.flatnonzero(labels == _id('jumping'))
        hip = seq.joints[:, [J['r_hip'], J['l_hip']]].mean(axis=1)
        travel = np.linalg.norm(hip[frames[-1], :2] - hip[frames[0], :2])
        manners[seq.name] = _manners(seq.joints)
        assert manners[seq.name] == ({'travelling'} if travel > 1.0 else {'in place'}), \
            (seq.name, travel)
    assert set().union(*manners.values()) == {'in place', 'travelling'}


def test_the_low_postures_of_real_jumping_are_jumps(by_folder):
    # Nobody sits or squats in CMU's jumping files: every crouch is a take-off's, every
    # rise from a low posture a landing's (the rules once read them as sitting down,
    # standing up and squatting).
    for seq in by_folder['jumping']:
        labels = lb.kinematic_labels(seq.joints)
        assert _share(labels, 'sitting down', 'standing up', 'squatting', 'sitting') == 0.0, \
            seq.name


def test_synthetic_labels_ignore_body_size_and_floor_offset():
    joints = _motion([STAND, STAND, SIT, SIT], [1.0, 1.5, 2.0])
    base = lb.kinematic_labels(joints)
    scaled = lb.kinematic_labels(1.2 * joints + np.array([0.0, 0.0, -0.4]))
    assert [n for n, _ in _segments(scaled)] == [n for n, _ in _segments(base)]
    assert np.mean(scaled == base) >= 0.95


def test_standing_still_is_standing():
    labels = lb.kinematic_labels(_motion([STAND, STAND], [3.0]))
    assert np.all(labels == _id('standing'))


def test_rejects_bad_shapes():
    with pytest.raises(ValueError, match='17, 3'):
        lb.kinematic_labels(np.zeros((10, 16, 3)))


def test_mode_filter_and_short_segments():
    labels = np.array([0] * 20 + [1] * 3 + [0] * 20 + [2] * 30)
    np.testing.assert_array_equal(lb.mode_filter(labels, 3, 3),
                                  [0] * 43 + [2] * 30)
    merged = lb.merge_short_segments(np.array([0] * 20 + [1] * 4 + [2] * 30), 10)
    np.testing.assert_array_equal(merged, [0] * 20 + [2] * 34)


def _random_walks(seed, count=3, frames=120):
    rng = np.random.default_rng(seed)
    base = _pose()
    out = []
    for _ in range(count):
        drift = np.cumsum(rng.normal(0.0, 0.01, (frames, 17, 3)), axis=0)
        out.append(base + drift + np.array([rng.normal(), rng.normal(), 0.0]))
    return out


def test_cluster_features_repeat_the_last_pose():
    joints = _random_walks(1, 1, 30)[0]
    feats = clusters._cluster_features(joints, 10)
    assert feats.shape == (30, 11 * 51)
    last = feats[-1].reshape(11, 17, 3)
    np.testing.assert_allclose(last, np.broadcast_to(last[0], last.shape))
    # Heading-aligned and pelvis-relative: the pose's own pelvis is above the origin.
    np.testing.assert_allclose(feats[:, :2], 0.0, atol=1e-9)


def test_kmeans_is_deterministic_and_predicts_nearest_centre():
    train = _random_walks(2)
    a = lb.ClusterLabeler(5, pca_dims=8, seed=3).fit(train)
    b = lb.ClusterLabeler(5, pca_dims=8, seed=3).fit(train)
    np.testing.assert_array_equal(a.centres, b.centres)
    test = _random_walks(4, 1)[0]
    ids = a.predict(test)
    np.testing.assert_array_equal(ids, b.predict(test))
    assert ids.shape == (len(test),) and set(ids) <= set(range(5))
    x = (clusters._cluster_features(test, 10) - a.mean) @ a.components.T
    dist = np.linalg.norm(x[:, None] - a.centres[None], axis=-1)
    np.testing.assert_array_equal(ids, dist.argmin(axis=1))
    assert a.label_names == tuple(f'cluster {i}' for i in range(5))
    assert a.components.shape == (8, 11 * 51)


def test_kmeans_restarts_give_every_seed_the_same_cmu_clusters(cmu_root, capsys):
    # One k-means start with seed 2 lands in a local optimum on the CMU train files (one
    # walking cluster, gesturing split in two): a labels model's clusters followed its
    # training seed. Ten restarts keep the least within-cluster sum of squares.
    assert lb.main(['--data', str(cmu_root), '--split', 'train', '--fits', '4',
                    '--seeds', '0', '2']) == 0
    rows = [line.split(' | ') for line in capsys.readouterr().out.splitlines()[3:]]
    fits = {(int(r[0].strip('| ')), int(r[1])): (float(r[2]), float(r[3].rstrip(' %')), r[4])
            for r in rows}
    assert fits[0, 10][1] == fits[2, 10][1] == 100.0
    assert fits[2, 10][0] == pytest.approx(fits[0, 10][0], rel=1e-6)
    assert fits[2, 1][0] > 1.05 * fits[2, 10][0] and fits[2, 1][1] < 90.0
    assert 'walking, left foot ahead' in fits[2, 10][2]
    assert 'walking, right foot ahead' in fits[2, 10][2]


def test_partition_agreement_ignores_the_numbering():
    a = np.array([0, 0, 1, 1, 2, 2])
    assert clusters.partition_agreement(a, np.array([2, 2, 0, 0, 1, 1])) == 1.0
    assert clusters.partition_agreement(a, np.array([0, 0, 0, 0, 1, 1])) == 1.0
    assert clusters.partition_agreement(np.array([0, 0, 0, 0, 1, 1]), a) == pytest.approx(4 / 6)


def test_cluster_state_round_trip(tmp_path):
    train = _random_walks(5)
    labeler = lb.ClusterLabeler(4, pca_dims=6, seed=0).fit(train)
    np.savez(tmp_path / 'clusters.npz', **labeler.state_dict())
    with np.load(tmp_path / 'clusters.npz', allow_pickle=False) as data:
        restored = lb.ClusterLabeler.from_state(dict(data))
    np.testing.assert_array_equal(restored.predict(train[0]), labeler.predict(train[0]))
    assert restored.label_names == labeler.label_names
    with pytest.raises(RuntimeError):
        lb.ClusterLabeler(3).predict(train[0])


def test_clusters_are_named_by_the_rule_label_they_hold():
    standing, sitting = _motion([STAND, STAND], [3.0]), _motion([SIT, SIT], [3.0])
    scheme = lb.LabelScheme.create('clusters', [standing, sitting], k=2)
    ids = [scheme.label(standing)[0], scheme.label(sitting)[0]]
    assert ids[0] != ids[1]
    assert scheme.label_names[ids[0]] == f'cluster {ids[0]}: standing'
    assert scheme.label_names[ids[1]] == f'cluster {ids[1]}: sitting'


def test_gait_clusters_label_the_gait_and_the_pose_cluster_together():
    # Gait labels say where the person goes, pose clusters how the body is held: one label
    # carries both, each gait label split by each cluster.
    standing, sitting = _motion([STAND, STAND], [3.0]), _motion([SIT, SIT], [3.0])
    scheme = lb.LabelScheme.create('gait_clusters', [standing, sitting], k=2)
    assert scheme.num_labels == 2 * len(lb.GAIT_LABELS) and scheme.from_joints
    for joints in (standing, sitting):
        ids = scheme.label(joints)
        np.testing.assert_array_equal(ids // 2, lb.gait_labels(joints))
        np.testing.assert_array_equal(ids % 2, scheme.clusters.predict(joints))
    first = scheme.label(sitting)[0]
    cluster = first % 2
    assert scheme.label_names[first] == f'sitting + cluster {cluster}: sitting'
    # A model file numbers the labels by the gait labels of its time: others are refused.
    state = scheme.state_dict()
    state['label_names'] = np.array(scheme.label_names[2:] + scheme.label_names[:2])
    with pytest.raises(ValueError, match='differ'):
        lb.LabelScheme.from_state(state)
    rules = lb.LabelScheme.create('gait').state_dict()
    rules['label_names'] = rules['label_names'][::-1]
    with pytest.raises(ValueError, match='differ'):
        lb.LabelScheme.from_state(rules)


def test_the_report_fits_a_cluster_scheme_as_training_does(cmu_root, capsys):
    # k-means labels exist only as fitted: the report fits them on the train split as a
    # training run does (cluster_seed 0), so its shares are those of the trained models.
    pytest.importorskip('torch')
    from symlabel_ros import dataset, training
    assert lb.main(['--data', str(cmu_root), '--split', 'train', '--scheme', 'gait_clusters',
                    '--clusters', '4']) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == 'gait_clusters labels, CMU train split (50 Hz frames)'
    # A training run of any seed on the train files (the fit takes cluster_seed).
    config = training.TrainConfig(label_scheme='gait_clusters', clusters=4, seed=5)
    trained = training.initial_model(config, dataset.load_cmu(cmu_root, 'train'))[1]
    train = lb.load_by_folder(cmu_root, 'train')
    assert out[-1].endswith('each: ' + '; '.join(lb.common_labels(train, trained)))
    common = out[-1].split(': ', 1)[1].split('; ')
    assert len(common) >= 4, out[-1]
    assert all(' + cluster ' in label for label in common)
    assert any(label.startswith('walking, left foot ahead + ') for label in common)
    with pytest.raises(SystemExit):
        lb.main(['--data', str(cmu_root), '--scheme', 'clusters', '--clusters', '0'])


def _seq(action, frames=5, labels=None):
    return Sequence50(np.zeros((frames, 17, 3)), f'{action}_1', action, labels)


def test_action_labels():
    seqs = [_seq('walking', 3), _seq('jumping', 2)]
    ids, vocab = lb.action_labels(seqs)
    assert vocab == ('jumping', 'walking')
    np.testing.assert_array_equal(ids[0], [1, 1, 1])
    np.testing.assert_array_equal(ids[1], [0, 0])
    ids, vocab = lb.action_labels(seqs, ('walking', 'jumping', 'soccer'))
    np.testing.assert_array_equal(ids[1], [1, 1])
    with pytest.raises(ValueError, match='vocabulary'):
        lb.action_labels(seqs, ('walking',))


def test_h36m_frame_labels(tmp_path, h36m_skeleton):
    onehot = np.eye(11)[[7, 7, 4, 3]]
    path = tmp_path / 'label11_S1_sitting_1.txt'
    path.write_text('\n'.join(' '.join(f'{v:g}' for v in row) for row in onehot))
    np.testing.assert_array_equal(lb.h36m_frame_labels(path, 4), [7, 7, 4, 3])
    np.testing.assert_array_equal(lb.h36m_frame_labels([1, 2]), [1, 2])
    with pytest.raises(ValueError, match='motion frames'):
        lb.h36m_frame_labels(path, 5)
    with pytest.raises(ValueError, match='0..10'):
        lb.h36m_frame_labels([11])
    scheme = lb.LabelScheme.create('h36m11', skeleton_json=h36m_skeleton)
    assert scheme.label_names == lb.H36M_LABELS11
    seq = _seq('sitting', 4, np.array([7, 7, 4, 3]))
    np.testing.assert_array_equal(scheme.label_sequence(seq), [7, 7, 4, 3])


def test_label_schemes_round_trip(tmp_path):
    train = [Sequence50(j, f'walk_{i}', 'walking') for i, j in enumerate(_random_walks(6))]
    for name in lb.SCHEMES:
        scheme = lb.LabelScheme.create(name, train, k=3)
        np.savez(tmp_path / f'{name}.npz', **scheme.state_dict())
        with np.load(tmp_path / f'{name}.npz', allow_pickle=False) as data:
            restored = lb.LabelScheme.from_state(dict(data))
        assert (restored.name, restored.label_names) == (scheme.name, scheme.label_names)
        if name == 'h36m11':
            continue
        np.testing.assert_array_equal(restored.label_sequence(train[0]),
                                      scheme.label_sequence(train[0]))
    assert lb.LabelScheme.create('kinematic').from_joints
    with pytest.raises(ValueError, match='label_sequence'):
        lb.LabelScheme.create('actions', train).label(train[0].joints)
    with pytest.raises(ValueError, match='unknown label scheme'):
        lb.LabelScheme.create('verbs')


def test_label_report(by_folder):
    seqs = by_folder['running'] + by_folder['walking']
    report = lb.label_report(seqs)
    lines = report.splitlines()
    assert lines[0] == '| action | frames | label shares |'
    running = next(line for line in lines if line.startswith('| running |'))
    assert 'running 100%' in running or 'running 9' in running
    shares = lb.label_shares(seqs)
    assert set(shares) == {'running', 'walking'}
    assert abs(shares['walking'][1].sum() - 1.0) < 1e-9


def test_gait_labels_spread_the_test_split_over_at_least_four_labels(cmu_root, capsys):
    # Issue 13: labels that are nearly always one value carry nothing; 'walking' alone
    # was 60 % of the test frames.
    assert lb.main(['--data', str(cmu_root), '--split', 'test', '--scheme', 'gait']) == 0
    last = capsys.readouterr().out.splitlines()[-1]
    assert int(last.split()[0]) >= 4, last
    assert 'walking, left foot ahead' in last and 'walking, right foot ahead' in last


def test_the_labels_of_a_model_file_are_reported(cmu_root, tmp_path, capsys):
    """K-means labels exist only as fitted in training: --model reports a file's scheme."""
    torch = pytest.importorskip('torch')
    from symlabel_ros.model import model_file, network
    torch.manual_seed(0)
    fitted = lb.LabelScheme.create('clusters', lb.load_by_folder(cmu_root, 'train')[:3], k=4)
    net = network.SymLabelNet(network.NetConfig(
        num_labels=4, tcn_channels=8, forecaster_hidden=8, label_encoder_hidden=8,
        pose_encoder_hidden=8))
    model_file.save_model(tmp_path / 'k4.pt', net, fitted, 50, 24, {})
    assert lb.main(['--data', str(cmu_root), '--split', 'test', '--model',
                    str(tmp_path / 'k4.pt')]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == 'clusters labels, CMU test split (50 Hz frames)'
    assert 'cluster ' in out[-1] and 1 <= int(out[-1].split()[0]) <= 4


def test_the_steps_of_directing_traffic_are_steps_on_the_spot(by_folder):
    # Issue 13 asked whether directing traffic is wrongly read as steps: its steps move
    # as the steps of the walking_extra files do (the feet travel, the hip hardly), and
    # nearly all their frames have a foot on the floor.
    seqs = by_folder['directing_traffic'] + by_folder['walking_extra']
    stats = lb.segment_stats(seqs, lb.LabelScheme.create('gait'), 'steps')
    for action in ('directing_traffic', 'walking_extra'):
        seconds, hip, foot, unsupported = stats[action].T
        assert len(seconds) >= 10, action
        assert np.median(hip) < 0.25 and np.median(foot) > 0.3, action
        assert unsupported.sum() < 0.05 * 50 * seconds.sum(), action


def test_the_segment_audit_counts_frames_with_no_foot_on_the_floor():
    joints = _motion([STAND, STAND], [3.0])
    joints[50:80, [J['r_ankle'], J['l_ankle']], 2] += 0.2   # 0.6 s of both feet off
    scheme = lb.LabelScheme.create('kinematic')
    seq = Sequence50(joints, 'fault', 'synthetic')
    present = {NAMES[i] for i in lb.kinematic_labels(joints)}
    stats = [lb.segment_stats([seq], scheme, name)['synthetic'] for name in present]
    assert sum(s[:, 0].sum() for s in stats) == pytest.approx(len(joints) / 50)
    assert 28 <= sum(s[:, 3].sum() for s in stats) <= 32
    with pytest.raises(ValueError, match="no label 'leaning'"):
        lb.segment_stats([seq], scheme, 'leaning')


def test_the_report_audits_a_label_on_request(cmu_root, capsys):
    assert lb.main(['--data', str(cmu_root), '--split', 'test', '--scheme', 'gait',
                    '--segments', 'jumping']) == 0
    out = capsys.readouterr().out
    assert "'jumping' segments, CMU test split" in out
    assert '| jumping |' in out.split("'jumping' segments")[1]
    with pytest.raises(SystemExit):
        lb.main(['--data', str(cmu_root), '--split', 'test', '--segments', 'leaning'])
    assert "kinematic has no label 'leaning'" in capsys.readouterr().err
