# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Human3.6M: loading, training and evaluating on a root written in its format.

No Human3.6M data ships (its licence), so the tests write the literature's layout
themselves: subject folders of 99-column expmap files at 50 Hz, the format's
skeleton.json and the authors' one-hot label11 files.
"""

import json
import shutil

import numpy as np
import pytest

from symlabel_ros import dataset, evaluation, mocap, training
from symlabel_ros.predictor import Predictor
from symlabel_ros.skeleton import JOINT_INDEX

FRAMES = 300                       # 6 s at 50 Hz
STANDING, WALKING = 7, 10          # ids of the authors' labels (skeleton.json 'labels11')
TINY = {'batch_size': 8, 'tcn_channels': 16, 'forecaster_hidden': 16,
        'label_encoder_hidden': 8, 'pose_encoder_hidden': 16, 'speeds': [1.0], 'threads': 1}


def _walk(phase: float) -> np.ndarray:
    """Expmap rows of a person walking forward at 1.2 m/s, thighs and knees swinging."""
    t = np.arange(FRAMES) / 50.0
    rows = np.zeros((FRAMES, 99))
    rows[:, 1] = 900.0                            # root height (mm; the tree's y is up)
    rows[:, 2] = 1200.0 * t                       # forward: the rest pose faces +z
    rows[:, 4] = 0.3 + 0.05 * np.sin(t)           # heading (a zero root is a rest pose)
    swing = 0.4 * np.sin(2 * np.pi * t + phase)
    for hip, knee, sign in ((1, 2, 1.0), (6, 7, -1.0)):   # r_hip, r_knee, l_hip, l_knee
        rows[:, 3 + 3 * hip] = sign * swing
        rows[:, 3 + 3 * knee] = 0.3 * (1.0 + sign * np.sin(2 * np.pi * t + phase))
    return rows


def _labels(frames: int = FRAMES) -> np.ndarray:
    """One-hot label rows: standing for the first 2 s, then walking."""
    rows = np.zeros((frames, 11))
    rows[:100, STANDING] = 1.0
    rows[100:, WALKING] = 1.0
    return rows


def _write(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text('\n'.join(','.join(f'{v:.6f}' for v in row) for row in rows) + '\n')


@pytest.fixture
def h36m_root(tmp_path, h36m_skeleton):
    """S1 (train), S11 (validation), S5 (test); labels in a folder, or beside the motion."""
    root = tmp_path / 'h36m'
    takes = {'S1': ['walking_1', 'eating_1'], 'S11': ['walking_1'],
             'S5': ['walking_1', 'walking_2']}
    for subject, names in takes.items():
        for k, name in enumerate(names):
            _write(root / subject / f'{name}.txt', _walk(phase=0.7 * k))
            labels = root / ('labels' if subject != 'S5' else subject)   # beside, for S5
            _write(labels / f'label11_{subject}_{name}.txt', _labels())
    shutil.copy(h36m_skeleton, root / 'skeleton.json')
    return root


def test_a_human36m_root_splits_by_subject_with_the_authors_labels(h36m_root, cmu_root):
    assert dataset.is_h36m(h36m_root) and not dataset.is_h36m(cmu_root)
    train = dataset.load(h36m_root, 'train')
    assert [(s.name, s.action) for s in train] == [('S1/eating_1', 'eating'),
                                                   ('S1/walking_1', 'walking')]
    assert [s.name for s in dataset.load(h36m_root, 'test')] == ['S5/walking_1',
                                                                 'S5/walking_2']
    (walk,) = dataset.load(h36m_root, 'validation')
    assert walk.joints.shape == (FRAMES, 17, 3) and walk.labels.shape == (FRAMES,)
    assert (walk.labels[:100] == STANDING).all() and (walk.labels[100:] == WALKING).all()
    # Metres, REP 103: the pelvis 0.9 m up, walking 1.2 m/s over the floor.
    pelvis = walk.joints[:, JOINT_INDEX['pelvis']]
    assert np.allclose(pelvis[:, 2], 0.9)
    speed = np.linalg.norm(pelvis[-1, :2] - pelvis[0, :2]) / ((FRAMES - 1) / 50.0)
    assert abs(speed - 1.2) < 1e-3
    # CMU roots load as before.
    assert [s.name for s in dataset.load(cmu_root, 'test')] == \
        [s.name for s in dataset.load_cmu(cmu_root, 'test')]


def test_a_human36m_root_without_its_facts_or_with_a_short_label_file_is_refused(h36m_root):
    _write(h36m_root / 'S5' / 'label11_S5_walking_2.txt', _labels(FRAMES - 3))
    with pytest.raises(mocap.DataFileError, match='label11_S5_walking_2.txt: 297 label'):
        dataset.load(h36m_root, 'test')
    (h36m_root / 'skeleton.json').unlink()
    with pytest.raises(FileNotFoundError, match='skeleton.json is missing'):
        dataset.load(h36m_root, 'train')


def test_train_and_evaluate_on_human36m_with_the_authors_labels(h36m_root, tmp_path):
    model = tmp_path / 'h36m.pt'
    training.train(training.TrainConfig(
        **TINY, data=str(h36m_root), label_scheme='h36m11', adam_epochs=1, sgd_epochs=0,
        steps_per_epoch=2, output=str(model), checkpoint=str(tmp_path / 'ck.pt')))
    predictor = Predictor.load(model)
    assert list(predictor.label_names) == json.loads(
        (h36m_root / 'skeleton.json').read_text())['labels11']

    out = tmp_path / 'eval.json'
    rc = evaluation.main(['--data', str(h36m_root), '--model', str(model), '--methods',
                          'symlabel,symlabel_true_labels,zero_velocity', '--json', str(out)])
    report = json.loads(out.read_text())
    # Two test takes of 300 frames, 100-frame windows at stride 10.
    assert rc == 0 and report['windows'] == 2 * 21
    assert report['windows_per_action'] == {'walking': 42}
    assert report['scale'].startswith('Human3.6M')
    assert np.isfinite(report['methods']['symlabel_true_labels']['world']).all()
    # The labels are scored against the authors' labels of the test takes.
    assert 0.0 <= report['labels']['forecast_accuracy_1s'] <= 1.0


def test_training_on_the_authors_labels_needs_their_files(h36m_root, tmp_path):
    shutil.rmtree(h36m_root / 'labels')
    cfg = training.TrainConfig(**TINY, data=str(h36m_root), label_scheme='h36m11',
                               adam_epochs=1, sgd_epochs=0, steps_per_epoch=1,
                               output=str(tmp_path / 'm.pt'), checkpoint=str(tmp_path / 'c'))
    with pytest.raises(SystemExit, match='label11_S1_walking_1.txt for S1/walking_1'):
        training.train(cfg)


def test_label_shares_of_the_authors_labels(h36m_root, cmu_root, capsys):
    from symlabel_ros.labels import report
    assert report.main(['--data', str(h36m_root), '--split', 'test', '--scheme',
                        'h36m11']) == 0
    out = capsys.readouterr().out
    assert 'h36m11 labels, Human3.6M test split' in out
    assert '| walking | 600 | walking 67%; standing 33% |' in out
    with pytest.raises(SystemExit):   # CMU files have no frame-wise labels
        report.main(['--data', str(cmu_root), '--split', 'test', '--scheme', 'h36m11'])
    assert 'basketball_1 has no frame-wise labels' in capsys.readouterr().err
