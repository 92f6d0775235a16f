# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Test symlabel_replay.

Schedule and pacing (exactly, then on the real clock), clip and bag sources, and one
short replay over DDS.
"""

import subprocess
import sys
import time

from domains import domain
from geometry_msgs.msg import PoseArray
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from rclpy.time import Time
from ros_helpers import ros_context, ros_env
from rosgraph_msgs.msg import Clock

from symlabel_ros import data
from symlabel_ros.ros import bag, messages, replay
from symlabel_ros.skeleton import JOINT_INDEX


class FakeClock:
    """A monotonic clock whose sleeps overshoot by a fixed amount, as real ones do."""

    def __init__(self, overshoot: float = 0.0):
        self.now, self.overshoot, self.sleeps = 100.0, overshoot, []

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.now += seconds + self.overshoot


@pytest.fixture(scope='module')
def clip():
    return data.load_demo_clip()


def stamp_ns(msg) -> int:
    return Time.from_msg(msg.header.stamp).nanoseconds


def test_demo_clip_is_real_cmu_walking(clip):
    assert clip.rate == 120.0 and len(clip.joints) == 358
    speed = np.linalg.norm(clip.joints[-1, 0, :2] - clip.joints[0, 0, :2]) / clip.duration
    assert 1.1 < speed < 1.4
    assert 'mocap.cs.cmu.edu' in (data.DATA_DIR / 'README.md').read_text()


def test_ticks_follow_the_source_and_loop_one_frame_apart():
    times = 5.0 + np.arange(4) / 30.0
    once = list(replay.ticks(times))
    assert [t.index for t in once] == [0, 1, 2, 3]
    np.testing.assert_allclose([t.time for t in once], np.arange(4) / 30.0)
    looped = [t for _, t in zip(range(10), replay.ticks(times, loop=True))]
    assert [t.index for t in looped] == [0, 1, 2, 3, 0, 1, 2, 3, 0, 1]
    np.testing.assert_allclose(np.diff([t.time for t in looped]), 1 / 30.0)


def test_pacer_deadlines_are_absolute_so_overshoot_never_adds_up():
    clock = FakeClock(overshoot=0.004)
    pacer = replay.Pacer(rate=2.0, clock=clock, sleep=clock.sleep)
    lateness = [pacer.wait(t) for t in np.arange(100) / 50.0]
    # rate 2: source time t is due at start + t / 2; each wait is at most 4 ms late.
    np.testing.assert_allclose(lateness[1:], 0.004, atol=1e-9)
    assert clock.now == pytest.approx(100.0 + 99 / 50.0 / 2.0 + 0.004)
    assert pacer.deadline(1.0) == pytest.approx(100.5)


def test_pacer_on_the_real_clock():
    pacer = replay.Pacer(rate=4.0)
    times = np.arange(40) / 100.0  # 40 frames at 100 Hz, played 4x: 0.1 s
    woke = []
    for t in times:
        pacer.wait(t)
        woke.append(time.monotonic())
    late = np.array(woke) - pacer.deadline(times)
    # Never early. How late is the machine's load (the fake clock above checks that
    # lateness never adds up); speed belongs to make bench.
    assert late.min() >= -1e-4, f'woke {-late.min() * 1000:.2f} ms before a deadline'


def test_clip_stream_persons_rate_and_messages(clip):
    stream = replay.ClipStream.from_clip(clip, 'k4a_markers', persons=3, rate=30.0)
    assert stream.body_ids == (1, 2, 3)
    np.testing.assert_allclose(np.diff(stream.times), 1 / 30.0)
    assert stream.times[-1] == pytest.approx(clip.duration, abs=1 / 30.0)
    np.testing.assert_allclose(stream.joints[:, 2, :, 1] - stream.joints[:, 0, :, 1], 3.0)
    msg = stream.message(0, 1_500_000_000_123_456_789, 'map')
    assert len(msg.markers) == 3 * 32
    assert {m.header.frame_id for m in msg.markers} == {'map'}
    assert {stamp_ns(m) for m in msg.markers} == {1_500_000_000_123_456_789}
    pelvis = next(m for m in msg.markers if m.id == 2 * 100 + 0)  # body 2, k4abt PELVIS
    p = pelvis.pose.position
    np.testing.assert_allclose([p.x, p.y, p.z], stream.joints[0, 1, JOINT_INDEX['pelvis']])
    decoded = messages.from_k4a_markers(msg)
    assert sorted(decoded.bodies) == [1, 2, 3]
    np.testing.assert_allclose(decoded.bodies[3], stream.joints[0, 2], atol=1e-12)


def test_pose_array_stream_holds_one_person(clip):
    stream = replay.ClipStream.from_clip(clip, 'pose_array')
    assert len(stream.times) == len(clip.joints)
    msg = stream.message(5, 7, 'world')
    np.testing.assert_allclose([[q.position.x, q.position.y, q.position.z] for q in msg.poses],
                               clip.joints[5])
    with pytest.raises(ValueError, match='one person'):
        replay.ClipStream.from_clip(clip, 'pose_array', persons=2)


def test_bag_stream_is_restamped_as_if_recorded_now(tmp_path):
    path = tmp_path / 'k4a'
    bag.make(data.DEMO_CLIP, path, 'k4a_markers', persons=2, rate=30.0)
    stream = replay.BagStream.read(path)
    assert stream.msg_type.__name__ == 'MarkerArray' and len(stream.msgs) == 90
    np.testing.assert_allclose(np.diff(stream.times), 1 / 30.0, atol=1e-9)
    now = 1_800_000_000_000_000_000
    for lap in range(2):  # replaying twice must not move the stored stamps
        msg = stream.message(3, now + lap)
        assert {stamp_ns(m) for m in msg.markers} == {now + lap}
    assert {m.header.frame_id for m in msg.markers} == {'world'}


def test_replay_over_dds_paced_and_stamped(clip):
    skeletons, clocks = [], []
    with ros_context(domain()) as context:
        node = rclpy.create_node('replay_probe', context=context)
        node.create_subscription(PoseArray, 'skeletons',
                                 lambda m: skeletons.append((time.monotonic(), m)),
                                 QoSProfile(depth=200))
        node.create_subscription(Clock, '/clock', clocks.append, QoSProfile(depth=200))
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        process = subprocess.Popen(
            [sys.executable, '-m', 'symlabel_ros.ros.replay', '--format', 'pose_array',
             '--publish-rate', '30', '--rate', '2', '--clock', '--wait', '30',
             '--ros-args', '-p', 'frame_id:=map'],
            env=ros_env(domain()), stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 60.0
            while process.poll() is None and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.01)
            for _ in range(50):
                executor.spin_once(timeout_sec=0.01)
        finally:
            process.kill()
            errors = process.communicate()[1]
            executor.shutdown()
            node.destroy_node()
    assert process.returncode == 0, errors
    frames = int(np.floor(clip.duration * 30.0)) + 1  # 90 frames of 2.98 s at 30 Hz
    # The subscriber's side of discovery may still settle during the first frame or two.
    assert frames - 3 <= len(skeletons) <= frames
    stamps = np.array([stamp_ns(m) for _, m in skeletons])
    np.testing.assert_allclose(np.diff(stamps), 1e9 / 30.0, atol=1.0)  # none lost later
    assert set(stamps.tolist()) <= {Time.from_msg(c.clock).nanoseconds for c in clocks}
    assert {m.header.frame_id for _, m in skeletons} == {'map'}
    # --rate 2: frame i is due i / 60 s after the first. On a busy machine delivery
    # comes in bursts, so check the rate of the whole stream, not single intervals.
    arrivals = np.array([t for t, _ in skeletons]) - skeletons[0][0]
    index = np.arange(len(arrivals))
    assert np.polyfit(index, arrivals, 1)[0] == pytest.approx(1 / 60.0, rel=0.1)
    assert arrivals[-1] == pytest.approx(index[-1] / 60.0, rel=0.1)
