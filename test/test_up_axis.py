# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The input frame's up from the people in it, and forecasts made upright."""

from float32 import assert_close, tolerance
import numpy as np
import pytest

from symlabel_ros import dataset, up_axis
from symlabel_ros.predictor import Predictor
from symlabel_ros.skeleton import JOINT_INDEX

CAMERA_UP = up_axis.optical_axes() @ [0.0, 0.0, 1.0]   # up, as the camera sees it


@pytest.fixture(scope='module')
def walking(cmu_root):
    (seq,) = [s for s in dataset.load_cmu(cmu_root, 'test') if s.name == 'walking_1']
    return seq.joints


def angle_deg(a, b) -> float:
    cos = np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b)
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


@pytest.mark.parametrize('up', [[0.0, -0.99, -0.1], [0.3, 0.2, 0.9], [0.0, 0.0, 1.0],
                                [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
def test_rotation_to_z_is_a_rotation_that_stands_up_on_z(up):
    rotation = up_axis.rotation_to_z(np.array(up))
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_allclose(rotation @ (np.array(up) / np.linalg.norm(up)), [0, 0, 1],
                               atol=1e-12)


def test_the_optical_view_looks_forward_along_z_with_y_down():
    ahead = up_axis.optical_view(np.array([3.0, 0.0, 1.5]), tilt_deg=0.0)
    np.testing.assert_allclose(ahead, [0.0, 0.0, 3.0], atol=1e-12)
    assert angle_deg(CAMERA_UP, [0.0, -1.0, 0.0]) == pytest.approx(up_axis.K4A_TILT_DEG)


def observe(estimate, joints, start: float = 0.0, person=1):
    """Feed one person's 50 Hz frames [F, 17, 3] to an estimate."""
    for k, frame in enumerate(joints):
        estimate.add(start + k * 0.02, {person: frame})


def test_a_walking_person_tells_a_camera_frame_from_a_z_up_one(walking):
    camera, robot = up_axis.UpEstimate(), up_axis.UpEstimate()
    seen = up_axis.optical_view(walking)
    for k in range(len(walking)):
        camera.add(k * 0.02, {1: seen[k]})
        robot.add(k * 0.02, {1: walking[k]})
        if k + 1 < up_axis.SETTLED_TORSOS:
            assert camera.up is None and robot.off_z_deg() is None
    assert angle_deg(camera.up, CAMERA_UP) < 5.0
    assert camera.off_z_deg() > up_axis.NOT_Z_UP_DEG
    assert robot.off_z_deg() < 5.0


def test_torsos_that_are_no_torsos_are_ignored_and_reset_forgets(walking):
    estimate = up_axis.UpEstimate()
    broken = walking[:40].copy()
    broken[:, JOINT_INDEX['neck']] = np.nan
    observe(estimate, broken)
    collapsed = walking[40:80].copy()
    collapsed[:, JOINT_INDEX['neck']] = collapsed[:, JOINT_INDEX['pelvis']]
    observe(estimate, collapsed, 0.8)
    assert estimate.up is None
    observe(estimate, walking[80:120], 1.6)
    assert estimate.up is not None
    estimate.reset()
    assert estimate.up is None


def test_old_torsos_fade(walking):
    estimate = up_axis.UpEstimate(time_constant=1.0)
    observe(estimate, up_axis.optical_view(walking[:100]))
    observe(estimate, walking[:100], 20.0)   # the camera was turned upright 20 s later
    assert estimate.off_z_deg() < 5.0


def test_resting_feet_correct_the_lean_of_people_at_play(cmu_root):
    """On every test recording, torsos and feet beat torsos alone, most where people lean."""
    torso_only, both = {}, {}
    for seq in dataset.load_cmu(cmu_root, 'test'):
        if len(seq.joints) < 100:
            continue
        estimate = up_axis.UpEstimate(time_constant=np.inf)
        observe(estimate, seq.joints)
        torsos = seq.joints[:, JOINT_INDEX['neck']] - seq.joints[:, JOINT_INDEX['pelvis']]
        mean = (torsos / np.linalg.norm(torsos, axis=-1, keepdims=True)).mean(axis=0)
        torso_only.setdefault(seq.action, []).append(angle_deg(mean, [0, 0, 1]))
        both.setdefault(seq.action, []).append(estimate.off_z_deg())
    for action in sorted(both):
        print(f'{action}: torsos {np.mean(torso_only[action]):.1f} deg, torsos and feet '
              f'{np.mean(both[action]):.1f} deg off up (mean over recordings)')
    over_actions = {name: np.mean([np.mean(v) for v in errors.values()])
                    for name, errors in (('torsos', torso_only), ('both', both))}
    print(f'mean over actions: {over_actions}')
    assert over_actions['both'] < 0.5 * over_actions['torsos']
    assert max(max(v) for v in both.values()) < 10.0
    assert np.mean(both['basketball']) < 0.5 * np.mean(torso_only['basketball'])


def test_a_camera_frame_forecasts_as_the_z_up_frame_does(walking):
    """Upright from the camera's own rotation, the forecast is the z-up one, seen."""
    predictor = Predictor.load(engine='numpy')
    history = walking[None, :50]
    seen = up_axis.optical_view(history)
    rotation = up_axis.rotation_to_z(CAMERA_UP)
    upright = up_axis.forecast_upright(predictor, seen, 50, rotation=rotation)
    # The upright frame is the z-up one turned about z and moved: the same forecast.
    plain = predictor.forecast(history, 50)
    expected = up_axis.optical_view(plain.poses)
    steps = predictor.history_frames + 50
    assert_close(upright.poses, expected, tolerance(np.abs(expected).max(), steps),
                 'camera-frame forecast (m)')
    assert_close(upright.label_probs, plain.label_probs, tolerance(1.0, steps),
                 'label probabilities')
