# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The guard node over DDS: a speed scale from forecast clouds, failing safe.

A probe plays the forecaster: it publishes forecast clouds (the layout of the node's
``~/forecast/points``) of a walker coming at a robot sphere at 1.4 m/s, forecast
perfectly, and records what the guard publishes.
"""

import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from domains import domain
import numpy as np
import pytest
from rclpy.qos import QoSProfile
from ros_helpers import ros_context, ros_env, spin_until
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Float64, String

from symlabel_ros.pipeline import stamp_seconds
from symlabel_ros.ros import messages

DOMAIN = domain(3)
SPHERE = [0.0, 0.0, 1.0, 0.1]          # the robot: one sphere at the origin, 1 m up
SPEED, START_X, RATE = 1.4, 4.0, 30.0
TIMES = np.arange(0, 51) * 0.02        # t = 0 (the current pose) up to 1 s ahead


def _start_guard(name='symlabel_guard', topic='/probe/forecast', **parameters):
    command = [sys.executable, '-m', 'symlabel_ros.ros.guard', '--ros-args',
               '-r', f'__node:={name}', '-r', f'forecast:={topic}',
               '-p', f'spheres:={SPHERE}', '-p', 'frame_id:=map']
    for name, value in parameters.items():
        command += ['-p', f'{name}:={value}']
    return subprocess.Popen(command, env=ros_env(DOMAIN), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def _cloud(x_now, stamp, frame='map', persons=1):
    """Forecast walkers along -x perfectly, from x_now now (pelvis 1 m up)."""
    x = x_now - SPEED * TIMES
    poses = np.zeros((persons, len(TIMES), 17, 3))
    poses[..., 0] = x[None, :, None]
    poses[..., 1] = np.arange(persons)[:, None, None] * 3.0
    poses[..., 2] = 1.0
    return messages.forecast_cloud(messages.make_header(frame, stamp), list(range(persons)),
                                   poses, np.tile(TIMES, (persons, 1)),
                                   np.zeros((persons, len(TIMES)), dtype=int))


class _Probe:

    def __init__(self, context):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.node = rclpy.create_node('guard_probe', context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.publisher = self.node.create_publisher(PointCloud2, '/probe/forecast',
                                                    QoSProfile(depth=5))
        self.log = []
        self.latest = {}
        for name, kind in (('speed_scale', Float64), ('state', String),
                           ('time_to_contact', Float64), ('min_distance', Float64)):
            self.node.create_subscription(kind, f'/symlabel_guard/{name}',
                                          lambda msg, name=name: self._keep(name, msg),
                                          QoSProfile(depth=50))
        self.states = []      # (stamp, state) of the guard's /diagnostics, on its own clock
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._keep_state,
                                      QoSProfile(depth=50))

    def _keep_state(self, msg):
        values = {kv.key: kv.value for kv in msg.status[0].values}
        self.states.append((stamp_seconds(msg.header.stamp), values['state']))

    def _keep(self, name, msg):
        self.latest[name] = msg.data
        self.log.append((time.monotonic(), name, msg.data))

    def spin_until(self, predicate, timeout):
        return spin_until(self.executor, predicate, timeout, step=0.01)

    def now(self):
        return self.node.get_clock().now().nanoseconds * 1e-9

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture(scope='module')
def guard():
    process = _start_guard(stale_timeout=0.3)
    with ros_context(DOMAIN) as context:
        probe = _Probe(context)
        up = probe.spin_until(lambda: probe.publisher.get_subscription_count() > 0
                              and {'state', 'speed_scale'} <= set(probe.latest), 60.0)
        assert up, 'the guard did not come up'
        yield probe
        probe.close()
    process.terminate()
    process.wait(10)


def _walk(probe, seconds, start_x=START_X):
    """Publish a walker's forecasts at RATE Hz; (time, actual x, stamp) of each."""
    sent, start = [], time.monotonic()
    for k in range(int(seconds * RATE)):
        x = start_x - SPEED * k / RATE
        stamp = probe.now()
        probe.publisher.publish(_cloud(x, stamp))
        sent.append((time.monotonic(), x, stamp))
        probe.spin_until(lambda: time.monotonic() >= start + (k + 1) / RATE, 1.0)
    return sent


def test_before_any_forecast_the_guard_is_stale(guard):
    assert guard.latest['state'] == 'stale' and guard.latest['speed_scale'] == 0.0


def test_an_approaching_walker_is_warned_about_early_and_stopped_before_contact(guard):
    sent = _walk(guard, 2.9)     # from 4 m to the sphere's centre
    # From the guard's first output that is no longer 'stale' (it was before the walk; a
    # busy machine may deliver one more stale reading after the first forecast went out).
    awake = next(t for t, name, v in guard.log
                 if name == 'state' and v != 'stale' and t >= sent[0][0])
    scale = [(t, v) for t, name, v in guard.log if name == 'speed_scale' and t >= awake]

    def when(distance):  # the first publication at which the walker is that close
        return next(t for t, x, _ in sent if x - SPHERE[3] <= distance)
    # Far: more than slow_distance + 1 s of walking (the look-ahead) from the robot.
    far = [v for t, v in scale if t < when(1.0 + SPEED + 0.1)]
    assert far and min(far) == 1.0, 'reads 1 while the person is far'
    first_warning = next(t for t, v in scale if v < 1.0)
    assert when(1.0) - first_warning >= 0.4, 'warns 0.4 s before the slow distance'
    first_stop = next(t for t, v in scale if v == 0.0)
    assert first_stop < when(0.0), 'stops before contact'
    assert guard.latest['state'] == 'stop'
    assert guard.latest['time_to_contact'] == 0.0


def test_when_forecasts_stop_the_guard_goes_stale_in_time(guard):
    last_stamp = _walk(guard, 0.5, start_x=6.0)[-1][2]
    assert guard.latest['state'] == 'clear'
    assert guard.spin_until(lambda: guard.latest['state'] == 'stale', 10.0)
    assert guard.spin_until(lambda: any(s == 'stale' and t > last_stamp
                                        for t, s in guard.states), 10.0)
    went_stale = next(t for t, s in guard.states if s == 'stale' and t > last_stamp)
    # By the guard's own clock: never before stale_timeout after the last forecast's
    # stamp, and then at its next timer tick (20 Hz) on an idle machine.
    print(f'stale {went_stale - last_stamp:.3f} s after the last forecast')
    assert went_stale >= last_stamp + 0.3 - 1e-3
    assert guard.latest['speed_scale'] == 0.0


def test_nobody_in_view_is_clear_and_another_frame_is_refused(guard):
    empty = _cloud(5.0, guard.now(), persons=0)
    guard.publisher.publish(empty)
    assert guard.spin_until(lambda: guard.latest['state'] == 'clear', 2.0)
    assert guard.latest['speed_scale'] == 1.0
    for _ in range(15):
        guard.publisher.publish(_cloud(5.0, guard.now(), frame='odom'))
        guard.spin_until(lambda: False, 1 / RATE)
    assert guard.latest['state'] == 'stale', 'a cloud in another frame is not compared'


def test_help_lists_parameters_without_starting():
    out = subprocess.run([sys.executable, '-m', 'symlabel_ros.ros.guard', '--help'],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0
    for name in ('stop_distance', 'slow_distance', 'lookahead', 'stale_timeout',
                 'stale_speed_scale', 'spheres', 'capsules', 'robot_links'):
        assert name in out.stdout


def test_ctrl_c_while_forecasts_arrive_exits_cleanly():
    """Ctrl-C lands while forecasts are being assessed and published: exit 0, no traceback."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    topic = '/interrupted/forecast'
    for attempt in range(10):
        process = _start_guard(name='symlabel_guard_interrupted', topic=topic)
        with ros_context(DOMAIN) as context:
            node = rclpy.create_node('interrupter', context=context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            publisher = node.create_publisher(PointCloud2, topic, QoSProfile(depth=5))
            assert spin_until(executor, lambda: publisher.get_subscription_count() > 0, 60.0), \
                'the guard did not come up'
            cloud = _cloud(3.0, node.get_clock().now().nanoseconds * 1e-9, persons=64)
            start, interrupted = time.monotonic(), False
            while time.monotonic() - start < 0.6:   # about 500 forecasts a second
                publisher.publish(cloud)
                if not interrupted and time.monotonic() - start > 0.3:
                    process.send_signal(signal.SIGINT)   # once, as Ctrl-C does
                    interrupted = True
                time.sleep(0.002)
            executor.shutdown()
            node.destroy_node()
        output, _ = process.communicate(timeout=30)
        assert 'Traceback' not in output, f'attempt {attempt}: {output}'
        assert process.returncode == 0, f'attempt {attempt}: {output}'
