# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The one path of node and bag analysis: stamps believed or refused, forecasts published."""

from types import SimpleNamespace

import numpy as np
import pytest

from symlabel_ros import dataset, up_axis
from symlabel_ros.pipeline import Doubt, ForecastPipeline, label_line, Publication, Refusal
from symlabel_ros.predictor import Forecast
from symlabel_ros.resample import DT
from symlabel_ros.tracking import PersonTracks, Reason

START = 1000.0
LABELS = ('standing', 'walking', 'sitting down')


def header(stamp: float, frame_id: str = 'camera', nanosec=None):
    sec = int(np.floor(stamp))
    nsec = int(round((stamp - sec) * 1e9)) if nanosec is None else nanosec
    return SimpleNamespace(frame_id=frame_id, stamp=SimpleNamespace(sec=sec, nanosec=nsec))


def body(t: float, x: float = 0.0) -> np.ndarray:
    """Make a person-sized [17, 3] body swaying along x."""
    return np.arange(17 * 3).reshape(17, 3) * 0.01 + [x + 0.5 * np.sin(t - START), 0.0, 0.0]


def observation(stamp: float, persons=(1,), **head):
    return SimpleNamespace(header=header(stamp, **head), rejected={},
                           bodies={p: body(stamp, 2.0 * p) for p in persons})


def pipeline(history: int = 10, stamp_tolerance: float = 1.0, require_frame_id: bool = True,
             **tracking) -> ForecastPipeline:
    return ForecastPipeline(PersonTracks(history, **tracking), LABELS, stamp_tolerance,
                            require_frame_id)


def feed(pipe: ForecastPipeline, times, persons=(1,), clock=None):
    return [pipe.ingest(observation(t, persons), clock) for t in times]


def test_a_far_future_stamp_is_refused_and_expires_nobody():
    pipe = pipeline(track_timeout=1.0)
    feed(pipe, START + np.arange(20) * DT, persons=(1, 2))
    result = pipe.ingest(observation(2.0 ** 31 - 1, persons=(3,)))
    assert result.counted == {Refusal.STAMP_JUMP.value: 1} and not result.vanished
    assert sorted(pipe.tracks.tracks) == [1, 2]  # no phantom, nobody expired
    assert all(r.accepted for r in feed(pipe, [START + 20 * DT], persons=(1, 2)))


def test_a_jump_that_the_next_message_confirms_restarts_the_histories():
    pipe = pipeline()
    feed(pipe, START + np.arange(20) * DT, persons=(1, 2))
    later = START + 60.0  # a looped bag or a restarted tracker
    assert pipe.ingest(observation(later)).counted == {Refusal.STAMP_JUMP.value: 1}
    result = pipe.ingest(observation(later + DT))
    assert result.accepted and result.vanished == [1, 2]
    assert result.counted[Refusal.TIMELINE_RESET.value] == 1
    assert list(pipe.tracks.tracks) == [1]


def test_stamps_ahead_of_the_receivers_clock_are_refused():
    pipe = pipeline(stamp_tolerance=0.5)
    clock = START
    assert pipe.ingest(observation(START + 0.4), clock).accepted
    refused = pipe.ingest(observation(START + 0.9), clock)
    assert refused.counted == {Refusal.STAMP_AHEAD.value: 1} and not refused.accepted
    assert pipe.ingest(observation(START + 0.9), None).accepted  # no clock: not judged


@pytest.mark.parametrize('head, refusal', [({'nanosec': 4294967295}, Refusal.STAMP_INVALID),
                                           ({'frame_id': ''}, Refusal.FRAME_ID_EMPTY)])
def test_headers_that_cannot_be_believed_are_refused(head, refusal):
    pipe = pipeline()
    result = pipe.ingest(observation(START, **head))
    assert result.counted == {refusal.value: 1} and not result.accepted
    assert len(pipe.tracks) == 0 and pipe.header is None
    assert pipe.counts[refusal.value] == 1


def test_a_recordings_analysis_takes_input_without_a_frame_id_and_counts_it():
    pipe = pipeline(require_frame_id=False)
    result = pipe.ingest(observation(START, frame_id=''))
    assert result.accepted and result.counted == {Refusal.FRAME_ID_EMPTY.value: 1}


def test_implausible_joints_are_counted_per_person():
    pipe = pipeline()
    feed(pipe, START + np.arange(5) * DT, persons=(1, 2))
    bad = observation(START + 5 * DT, persons=(1, 2))
    bad.bodies[2][16] = 1e30
    result = pipe.ingest(bad)
    assert result.accepted and result.counted == {Reason.FAR_AWAY.value: 1}
    assert pipe.tracks.tracks[2].stamp == START + 4 * DT


def test_a_message_with_nobody_left_says_so():
    pipe = pipeline(track_timeout=0.5)
    feed(pipe, [START])
    result = pipe.ingest(SimpleNamespace(header=header(START + 0.6), rejected={}, bodies={}))
    assert result.nobody and result.vanished == [1]


def forecast(persons: int, frames: int = 5) -> Forecast:
    poses = np.random.default_rng(0).normal(size=(persons, frames, 17, 3))
    labels = np.ones((persons, frames), int)
    labels[:, 3:] = 0
    observed = np.ones((persons, 10), int)  # walking
    return Forecast(poses, labels, np.eye(3)[labels], observed, np.eye(3)[observed],
                    np.arange(1, frames + 1) * DT)


def test_a_publication_counts_times_from_the_stamp_and_names_label_changes():
    pipe = pipeline()
    f = forecast(2)
    out = pipe.publication(header(START + 0.013), (4, 9), np.array([START, START]),
                           np.zeros((2, 17, 3)), f, 0.1)
    assert isinstance(out, Publication) and out.ids == (4, 9)
    np.testing.assert_allclose(out.ahead[0], f.times - 0.013)
    assert out.lines == ['4: walking -> standing in 0.07 s', '9: walking -> standing in 0.07 s']


def test_a_non_finite_forecast_is_never_published():
    pipe = pipeline()
    f = forecast(3)
    f.poses[1, 2, 5, 0] = np.nan
    out = pipe.publication(header(START), (1, 2, 3), np.full(3, START), np.zeros((3, 17, 3)),
                           f, 0.1)
    assert out.ids == (1, 3) and np.isfinite(out.poses).all()
    assert pipe.counts[Refusal.FORECAST_NOT_FINITE.value] == 1
    f.poses[:] = np.inf
    assert pipe.publication(header(START), (1, 2, 3), np.full(3, START),
                            np.zeros((3, 17, 3)), f, 0.1) is None


def test_label_lines_name_the_current_label_and_the_changes():
    names = ('standing', 'walking', 'sitting down')
    times = np.arange(1, 51) * 0.02
    future = np.array([1] * 31 + [0] * 19)
    assert label_line(7, names, 1, future, times) == '7: walking -> standing in 0.64 s'
    assert label_line(2, names, 0, np.zeros(50, int), times) == '2: standing'
    flicker = np.arange(50) % 3
    line = label_line(1, names, 0, flicker, times, max_changes=2)
    assert line == '1: standing -> walking in 0.04 s -> sitting down in 0.06 s'


def walking_observations(cmu_root, frame_id: str, view=lambda joints: joints):
    (seq,) = [s for s in dataset.load_cmu(cmu_root, 'test') if s.name == 'walking_1']
    joints = view(seq.joints[:60])
    return [SimpleNamespace(header=header(START + k * DT, frame_id), rejected={},
                            bodies={1: frame}) for k, frame in enumerate(joints)]


def test_people_standing_along_another_axis_than_z_are_counted(cmu_root):
    camera, robot = pipeline(history=50), pipeline(history=50)
    doubted = [camera.ingest(o).counted[Doubt.NOT_Z_UP.value] for o in walking_observations(
        cmu_root, 'depth_camera_link', up_axis.optical_view)]
    settled = up_axis.SETTLED_TORSOS
    assert not any(doubted[:settled - 1]) and all(doubted[settled + 5:])   # once it settled
    for o in walking_observations(cmu_root, 'base_link'):
        assert Doubt.NOT_Z_UP.value not in robot.ingest(o).counted
    assert camera.upright_rotation() is None   # up_axis z never turns the input


def test_up_axis_auto_turns_the_camera_frame_upright_and_a_new_frame_starts_over(cmu_root):
    pipe = ForecastPipeline(PersonTracks(50), LABELS, up_axis='auto')
    for o in walking_observations(cmu_root, 'depth_camera_link', up_axis.optical_view):
        assert not pipe.ingest(o).counted
    rotation = pipe.upright_rotation()
    camera_up = up_axis.optical_axes() @ [0.0, 0.0, 1.0]
    assert np.degrees(np.arccos((rotation @ camera_up)[2])) < 5.0
    assert pipe.ingest(walking_observations(cmu_root, 'base_link')[-1]).accepted
    assert pipe.upright_rotation() is None   # one torso of the new frame: not settled yet
    with pytest.raises(ValueError, match='up_axis'):
        ForecastPipeline(PersonTracks(50), LABELS, up_axis='y')
