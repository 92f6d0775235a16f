# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Streaming 50 Hz histories: exact interpolation at any rate and every bad-input case."""

import numpy as np
import pytest

from symlabel_ros.resample import DT
from symlabel_ros.tracking import fill_missing, PersonTracks, Reason

START = 1000.0


def signal(times: np.ndarray) -> np.ndarray:
    """Make a smooth known motion [N, 17, 3] of body size: a sine for every coordinate."""
    phase = np.arange(17 * 3).reshape(17, 3)
    return 0.05 * np.sin(2.0 * np.pi * 0.7 * times[:, None, None] + phase) + phase * 0.01


def feed(tracks: PersonTracks, times, person_id: int = 1):
    return [tracks.add(person_id, t, x) for t, x in zip(times, signal(np.asarray(times)))]


def history(tracks: PersonTracks, person_id: int = 1) -> np.ndarray:
    return np.array(tracks.tracks[person_id].frames)


@pytest.mark.parametrize('rate', [30.0, 120.0, 50.0])
def test_regular_input_becomes_exact_50hz(rate):
    times = START + np.arange(int(rate * 2)) / rate
    tracks = PersonTracks(capacity=1000)
    results = feed(tracks, times)
    assert all(r.accepted and not r.reasons for r in results)
    grid = START + np.arange(0, int(np.floor((times[-1] - START) / DT + 1e-6)) + 1) * DT
    expected = np.stack([np.interp(grid, times, column)
                         for column in signal(times).reshape(len(times), -1).T], -1)
    frames = history(tracks)
    assert sum(r.new_frames for r in results) == len(grid) == len(frames)
    np.testing.assert_allclose(frames.reshape(len(grid), -1), expected, atol=1e-9)
    assert tracks.tracks[1].last_time == pytest.approx(grid[-1])


def test_irregular_stamps_interpolate_linearly():
    rng = np.random.default_rng(3)
    times = START + 0.013 + np.cumsum(rng.uniform(0.005, 0.06, 80))
    tracks = PersonTracks(capacity=1000)
    feed(tracks, times)
    # The grid starts at the first stamp; its first frame is that sample itself.
    grid = times[0] + np.arange(len(history(tracks))) * DT
    assert grid[-1] <= times[-1] < grid[-1] + DT
    expected = np.stack([np.interp(grid, times, column)
                         for column in signal(times).reshape(len(times), -1).T], -1)
    np.testing.assert_allclose(history(tracks).reshape(len(grid), -1), expected, atol=1e-9)


def test_ring_buffer_keeps_the_latest_frames():
    times = START + np.arange(100) * DT
    tracks = PersonTracks(capacity=30)
    feed(tracks, times)
    np.testing.assert_allclose(history(tracks), signal(times[-30:]), atol=1e-12)


def test_persons_share_one_grid():
    tracks = PersonTracks(capacity=100)
    feed(tracks, START + np.arange(10) / 30.0, person_id=1)
    feed(tracks, START + 0.011 + np.arange(10) / 30.0, person_id=2)
    phases = [(t.last_time - START) / DT for t in tracks.tracks.values()]
    np.testing.assert_allclose(phases, np.round(phases), atol=1e-6)


def test_a_few_nan_joints_are_filled_from_the_moving_body():
    tracks = PersonTracks(capacity=100)
    previous = signal(np.array([START]))[0]
    tracks.add(1, START, previous)
    current = previous + np.array([0.1, 0.0, 0.0])
    current[[3, 13]] = np.nan
    result = tracks.add(1, START + DT, current)
    assert result.accepted and result.reasons == (Reason.NAN_FILLED,)
    np.testing.assert_allclose(history(tracks)[-1], previous + [0.1, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(fill_missing(current, previous), history(tracks)[-1])


def test_too_many_nan_joints_drop_the_frame():
    tracks = PersonTracks(capacity=100)
    feed(tracks, [START])
    joints = signal(np.array([START + DT]))[0]
    joints[:6] = np.nan  # more than a third of 17
    result = tracks.add(1, START + DT, joints)
    assert not result.accepted and result.reasons == (Reason.NAN_DROPPED,)
    assert len(history(tracks)) == 1


def test_nan_joints_of_a_new_person_cannot_be_filled():
    joints = signal(np.array([START]))[0]
    joints[2] = np.nan
    tracks = PersonTracks(capacity=100)
    assert tracks.add(1, START, joints).reasons == (Reason.NAN_DROPPED,)
    assert len(tracks) == 0


@pytest.mark.parametrize('stamp, reason', [(START + 0.1, Reason.STAMP_DUPLICATE),
                                           (START + 0.05, Reason.STAMP_BACKWARDS)])
def test_stamps_going_backwards_or_repeated_are_rejected(stamp, reason):
    tracks = PersonTracks(capacity=100)
    feed(tracks, START + np.arange(6) * DT)
    before = history(tracks)
    result = tracks.add(1, stamp, signal(np.array([stamp]))[0])
    assert result == (False, 0, (reason,))
    np.testing.assert_array_equal(history(tracks), before)


def test_a_long_gap_restarts_the_history():
    tracks = PersonTracks(capacity=100, max_gap=0.25)
    feed(tracks, START + np.arange(20) * DT)
    result = feed(tracks, [START + 19 * DT + 0.3])[0]
    assert result.accepted and result.reasons == (Reason.GAP_RESET,)
    assert len(history(tracks)) == 1


def test_a_frame_id_change_drops_every_track():
    tracks = PersonTracks(capacity=100)
    assert tracks.set_frame('camera') == []
    feed(tracks, [START], person_id=4)
    feed(tracks, [START], person_id=2)
    assert tracks.set_frame('camera') == []
    assert tracks.set_frame('map') == [2, 4]
    assert len(tracks) == 0


def test_unseen_persons_expire():
    tracks = PersonTracks(capacity=100, track_timeout=1.0)
    feed(tracks, [START], person_id=1)
    feed(tracks, [START + 0.5], person_id=2)
    assert tracks.expire(START + 1.2) == [1]
    assert list(tracks.tracks) == [2]


def test_persons_beyond_max_persons_are_refused():
    tracks = PersonTracks(capacity=100, max_persons=2)
    feed(tracks, [START], person_id=1)
    feed(tracks, [START], person_id=2)
    assert feed(tracks, [START], person_id=3)[0] == (False, 0, (Reason.MAX_PERSONS,))
    assert feed(tracks, [START + DT], person_id=1)[0].accepted
    tracks.expire(START + 5.0)
    assert feed(tracks, [START + 5.0], person_id=3)[0].accepted


def test_due_every_predict_every_frames_once_full():
    tracks = PersonTracks(capacity=10, predict_every=5)
    times = START + np.arange(30) * DT
    due_at = []
    for i, t in enumerate(times):
        feed(tracks, [t])
        due = tracks.take_due()
        if due.ids:
            due_at.append(i)
            assert due.history.shape == (1, 10, 17, 3)
            assert due.times[0] == pytest.approx(t)
            np.testing.assert_allclose(due.history[0], signal(times[i - 9:i + 1]))
    assert due_at == [9, 14, 19, 24, 29]
    assert tracks.skipped == 0


def test_a_late_take_keeps_the_forecast_phase():
    tracks = PersonTracks(capacity=10, predict_every=5)
    feed(tracks, START + np.arange(11) * DT)  # due at frame 10, taken one frame late
    assert tracks.take_due().ids == (1,)
    feed(tracks, START + np.arange(11, 14) * DT)
    assert tracks.take_due().ids == ()
    feed(tracks, [START + 14 * DT])  # frame 15: due again on the original phase
    assert tracks.take_due().ids == (1,)


def test_due_points_passed_without_a_take_count_as_skipped():
    tracks = PersonTracks(capacity=10, predict_every=2)
    feed(tracks, START + np.arange(20) * DT)
    # Due at frame 10; frames 12, 14, 16, 18 and 20 passed while nobody took it.
    assert tracks.skipped == 5
    assert tracks.take_due().ids == (1,)
    assert tracks.take_due().ids == ()


def test_joints_of_the_wrong_shape_are_a_caller_bug():
    with pytest.raises(ValueError, match='17, 3'):
        PersonTracks(capacity=10).add(1, START, np.zeros((32, 3)))


@pytest.mark.parametrize('change, reason', [
    (lambda x: x + [60.0, 0.0, 0.0], Reason.FAR_AWAY),
    (lambda x: np.where(np.arange(17)[:, None] == 16, 1e30, x), Reason.FAR_AWAY),
    (lambda x: np.where(np.arange(17)[:, None] == 3, x + 1.5, x), Reason.LONG_BONES),
    (lambda x: x + [2.0, 0.0, 0.0], Reason.TOO_FAST),
])
def test_frames_no_person_could_make_are_dropped(change, reason):
    tracks = PersonTracks(capacity=100, max_range=50.0)
    feed(tracks, START + np.arange(6) * DT)
    before = history(tracks)
    stamp = START + 6 * DT
    result = tracks.add(1, stamp, change(signal(np.array([stamp]))[0]))
    assert result == (False, 0, (reason,))
    np.testing.assert_array_equal(history(tracks), before)
    assert feed(tracks, [stamp + DT])[0].accepted  # the person goes on


def test_a_person_who_really_moved_away_comes_back_after_a_gap():
    tracks = PersonTracks(capacity=100, max_gap=0.25)
    feed(tracks, START + np.arange(6) * DT)
    far = signal(np.array([START + 0.5]))[0] + [2.0, 0.0, 0.0]
    result = tracks.add(1, START + 0.5, far)  # an id the tracker handed to someone else
    assert result.accepted and result.reasons == (Reason.GAP_RESET,)


def test_a_new_person_far_from_the_sensor_is_refused():
    tracks = PersonTracks(capacity=100, max_range=5.0)
    result = tracks.add(1, START, signal(np.array([START]))[0] + [6.0, 0.0, 0.0])
    assert result == (False, 0, (Reason.FAR_AWAY,))
    assert len(tracks) == 0
