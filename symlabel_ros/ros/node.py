# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The ``symlabel`` node: tracked skeletons in, forecast poses, labels and markers out.

Input callbacks only update the per-person histories, so they never fall behind; they
wake the inference thread, which forecasts the newest due state of every person in one
batch and publishes it. Due states that newer input overtook before inference took them
are counted as skipped forecasts.

ROS callbacks run on a single-threaded executor and inference on a plain thread of its
own: rclpy's MultiThreadedExecutor re-polls in Python while a callback of a busy group
is ready, which holds the GIL and slowed inference about four-fold.
"""

from collections import Counter, deque
import signal
import sys
import textwrap
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseArray
import numpy as np
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data, QoSProfile
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Header, String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from symlabel_ros.predictor import ENGINES, ModelFileError, Predictor
from symlabel_ros.resample import DT, RATE_HZ
from symlabel_ros.ros import markers, messages
from symlabel_ros.ros.parameters import descriptor
from symlabel_ros.skeleton import JOINT_NAMES, NUM_JOINTS
from symlabel_ros.tracking import PersonTracks, Reason, RESETS

INPUT_FORMATS = ('k4a_markers', 'pose_array')
# Sensor-data QoS (best effort, volatile), but deep enough to hold a second of 60 Hz
# input: a node that stalls for a moment must not lose frames into a gap that resets
# the histories. (A node that cannot keep up at all then lags by up to that second.)
INPUT_QOS = QoSProfile(depth=60, reliability=qos_profile_sensor_data.reliability,
                       durability=qos_profile_sensor_data.durability,
                       history=qos_profile_sensor_data.history)
DEVICES = ('cpu', 'cuda')
LATENCY_WINDOW = 200
SKIPPED = 'skipped_forecasts'
COUNTERS = tuple(r.value for r in Reason) + (
    messages.BAD_MARKER_ID, messages.WRONG_JOINT_COUNT, messages.MALFORMED_MESSAGE, SKIPPED)
# Counters that are routine (occluded joints, persons leaving), not a sign of trouble.
ROUTINE = (Reason.NAN_FILLED.value, Reason.EXPIRED.value)
WARNINGS = {
    Reason.NAN_FILLED: 'filled NaN joints from the last pose',
    Reason.NAN_DROPPED: 'dropped a frame with too many NaN joints',
    Reason.STAMP_DUPLICATE: 'dropped a frame with a duplicated stamp',
    Reason.STAMP_BACKWARDS: 'dropped a frame whose stamp went backwards',
    Reason.GAP_RESET: 'reset a history after a gap longer than max_gap',
    Reason.FRAME_RESET: 'input frame_id changed: reset every history',
    Reason.MAX_PERSONS: 'ignored a person beyond max_persons',
    messages.BAD_MARKER_ID: 'skipped markers whose id is no body_id * 100 + k4abt joint',
    messages.WRONG_JOINT_COUNT: 'dropped a PoseArray whose length does not match joint_names',
    messages.MALFORMED_MESSAGE: 'dropped a message that is no well-formed MarkerArray',
}


# (name, default, description, range): read once at start-up, read-only afterwards.
START_UP_PARAMETERS = (
    ('input_format', 'k4a_markers', 'skeletons message: ' + ' or '.join(INPUT_FORMATS), None),
    ('joint_names', list(JOINT_NAMES), 'pose_array: the joint of each pose (every canonical '
     'joint once; other names are ignored)', None),
    ('model_path', '', 'model file; empty: the bundled weights', None),
    ('device', 'cpu', 'inference device: cpu or cuda', None),
    ('engine', 'process', 'CPU inference: ' + ', '.join(ENGINES)
     + " (process: numpy in a child process, free of the executor's GIL)", None),
    ('threads', 1, 'CPU threads of inference (numpy BLAS and torch)', (1, 64)),
    ('max_persons', 8, 'persons tracked at most', (1, 64)),
    ('track_timeout', 1.0, 's a person may go unseen before it is dropped', (0.05, 60.0)),
    ('max_gap', 0.25, 's between frames above which a history restarts', (0.02, 2.0)),
)
# Changeable at run time (ros2 param set); warmup too, whose default is the model's.
RUN_TIME_PARAMETERS = (
    ('horizon', 1.0, 's forecast ahead', (0.1, 4.0)),
    ('predict_every', 1, 'forecast every n-th new 50 Hz frame', (1, 50)),
    ('publish_markers', True, 'publish RViz markers on ~/markers', None),
)
WARMUP_DESCRIPTION = 'frames f_G re-estimates before forecasting'


class StartupError(RuntimeError):
    """A parameter combination the node cannot start with."""


class SymlabelNode(Node):
    """Forecasts the future skeletons and action labels of every tracked person."""

    def __init__(self):
        super().__init__('symlabel')
        self._declare_start_up_parameters()
        self._decode = self._decoder()
        self._predictor = self._load_predictor()
        self._declare_model_parameters(self._predictor)
        # The first forecast initialises torch (slow); do it before input arrives.
        self._predictor.forecast(np.zeros((1, self._predictor.history_frames, NUM_JOINTS, 3)), 1)
        self._lock = threading.Lock()
        self._tracks = PersonTracks(
            self._predictor.history_frames, self._param('max_gap'),
            self._param('track_timeout'), self._param('max_persons'),
            self._param('predict_every'))
        self._horizon, self._warmup = self._param('horizon'), self._param('warmup')
        self._publish_markers = self._param('publish_markers')
        refusal = self._refusal(self._horizon, self._tracks.predict_every)
        if refusal:
            raise StartupError(refusal)
        self._counts = Counter(dict.fromkeys(COUNTERS, 0))
        self._reported = Counter(self._counts)
        self._latencies = deque(maxlen=LATENCY_WINDOW)
        self._window = {'inputs': 0, 'forecasts': 0, 'since': time.monotonic()}
        self._last_header, self._anchor = None, None
        self._warn_loggers = {}
        self._create_interfaces()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(
            f'forecasting {self._horizon:.2f} s ahead from {self._predictor.history_frames} '
            f'frames of {self._param("input_format")} on {self._subscription.topic_name}; '
            f'labels: {", ".join(self._predictor.label_names)}')

    # --- set-up ---------------------------------------------------------------------------

    def _declare_start_up_parameters(self):
        """Parameters read once at start-up (read-only afterwards)."""
        for name, default, description, span in START_UP_PARAMETERS:
            self._declare(name, default, description, True, span)

    def _declare_model_parameters(self, predictor: Predictor):
        """Parameters the weights fix or bound; the run-time ones."""
        history = predictor.history_frames
        self._declare('history', history, '50 Hz frames the model observes (from the weights)',
                      True, ignore_override=True)
        self._declare('label_names', list(predictor.label_names),
                      'label of each label id (from the weights)', True, ignore_override=True)
        self._declare('warmup', predictor.default_warmup, WARMUP_DESCRIPTION,
                      span=(0, history - 1))
        for name, default, description, span in RUN_TIME_PARAMETERS:
            self._declare(name, default, description, span=span)

    def _declare(self, name, default, description, read_only=False, span=None,
                 ignore_override=False):
        self.declare_parameter(name, default, descriptor(description, read_only, span),
                               ignore_override=ignore_override)

    def _param(self, name):
        return self.get_parameter(name).value

    def _load_predictor(self) -> Predictor:
        device = self._param('device')
        if device not in DEVICES:
            raise StartupError(f'device must be one of {DEVICES}, got {device!r}')
        engine = self._param('engine')
        if engine not in ENGINES:
            raise StartupError(f'engine must be one of {ENGINES}, got {engine!r}')
        return Predictor.load(self._param('model_path') or None, device,
                              self._param('threads'), engine)

    def _decoder(self):
        input_format = self._param('input_format')
        if input_format == 'k4a_markers':  # read from the serialised bytes (raw=True)
            return messages.k4a_cdr_observation
        if input_format == 'pose_array':
            try:
                layout = messages.PoseArrayLayout(self._param('joint_names'))
            except ValueError as error:
                raise StartupError(str(error)) from None
            return lambda msg: messages.from_pose_array(msg, layout)
        raise StartupError(f'input_format must be one of {INPUT_FORMATS}, '
                           f'got {input_format!r}')

    def _create_interfaces(self):
        raw = self._param('input_format') == 'k4a_markers'
        self._subscription = self.create_subscription(
            MarkerArray if raw else PoseArray, 'skeletons', self._on_skeletons, INPUT_QOS,
            raw=raw)
        reliable = QoSProfile(depth=10)
        self._points_pub = self.create_publisher(PointCloud2, '~/forecast/points', reliable)
        self._trajectory_pub = self.create_publisher(
            MultiDOFJointTrajectory, '~/forecast/trajectory', reliable)
        self._labels_pub = self.create_publisher(String, '~/labels', reliable)
        self._markers_pub = self.create_publisher(MarkerArray, '~/markers', reliable)
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', reliable)
        self._wake, self._stopping = threading.Event(), False
        self._inference = threading.Thread(target=self._inference_loop,
                                           name='symlabel_inference', daemon=True)
        self._inference.start()
        self.create_timer(1.0, self._diagnose, clock=Clock(clock_type=ClockType.STEADY_TIME))

    # --- parameters -----------------------------------------------------------------------

    @staticmethod
    def _refusal(horizon: float, predict_every: int) -> str:
        """Why a horizon / predict_every pair is unusable, or ''."""
        if predict_every * DT > horizon + 1e-9:
            return (f'predict_every {predict_every} ({predict_every * DT:.2f} s) is longer '
                    f'than horizon {horizon:.2f} s: each forecast would run out before the '
                    'next one')
        return ''

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        changes = {p.name: p.value for p in parameters}
        refusal = self._refusal(changes.get('horizon', self._horizon),
                                changes.get('predict_every', self._tracks.predict_every))
        if refusal:
            return SetParametersResult(successful=False, reason=refusal)
        if changes.get('publish_markers') is False:
            self._markers_pub.publish(markers.delete_all(self._header()))
        self._apply(changes)
        return SetParametersResult(successful=True)

    def _apply(self, changes):
        with self._lock:
            self._horizon = changes.get('horizon', self._horizon)
            self._warmup = changes.get('warmup', self._warmup)
            self._publish_markers = changes.get('publish_markers', self._publish_markers)
            self._tracks.predict_every = changes.get('predict_every',
                                                     self._tracks.predict_every)

    # --- input ----------------------------------------------------------------------------

    def _on_skeletons(self, msg):
        observation = self._decode(msg)
        with self._lock:
            vanished = self._ingest(observation)
            nobody = observation.header is not None and not self._tracks.tracks
        if nobody:  # a guard must tell "nobody there" from "the forecaster died"
            self._points_pub.publish(messages.empty_cloud(observation.header))
        self._wake.set()
        self._delete_markers(vanished)

    def _ingest(self, observation: messages.Observation):
        """Add one message to the histories; ids whose markers must go (lock held)."""
        self._window['inputs'] += 1
        for reason, count in observation.rejected.items():
            self._count(reason, count)
        if observation.header is None:
            return []
        header = observation.header
        stamp = messages.stamp_seconds(header.stamp)
        vanished = self._tracks.set_frame(header.frame_id)
        if vanished:
            self._count(Reason.FRAME_RESET)
        for person_id, joints in observation.bodies.items():
            result = self._tracks.add(person_id, stamp, joints)
            if result.accepted:  # outputs carry the stamp of the newest accepted input
                self._last_header, self._anchor = header, (stamp, time.monotonic())
            for reason in result.reasons:
                self._count(reason)
                if reason in RESETS:
                    vanished.append(person_id)
        return vanished + self._expire(stamp)

    def _expire(self, now: float):
        expired = self._tracks.expire(now)
        self._count(Reason.EXPIRED, len(expired))
        return expired

    def _count(self, reason: str, count: int = 1):
        if not count:
            return
        self._counts[reason] += count
        if reason in WARNINGS:
            self._warn_logger(reason).warning(
                f'{WARNINGS[reason]} ({self._counts[reason]} so far)',
                throttle_duration_sec=2.0)

    def _warn_logger(self, reason: str):
        """One child logger per reason, so that throttling one does not mute the others."""
        if reason not in self._warn_loggers:
            self._warn_loggers[reason] = self.get_logger().get_child(reason)
        return self._warn_loggers[reason]

    # --- forecast -------------------------------------------------------------------------

    def _inference_loop(self):
        """Forecast whatever is due each time input arrives, until the node is destroyed."""
        while True:
            self._wake.wait()
            self._wake.clear()
            if self._stopping or not self.context.ok():
                return
            try:
                self._forecast()
            except Exception as error:  # a dead inference thread would forecast nothing
                if self._stopping or not self.context.ok():
                    return
                self.get_logger().error(f'forecast failed: {error!r}',
                                        throttle_duration_sec=2.0)

    def destroy_node(self):
        # A node refused at start-up reaches here half built, from rclpy's shutdown.
        self._stopping = True
        if hasattr(self, '_wake'):
            self._wake.set()
            self._inference.join(5.0)
        if hasattr(self, '_predictor'):
            self._predictor.close()
        return super().destroy_node()

    def _forecast(self):
        with self._lock:
            due = self._tracks.take_due()
            header, horizon, warmup = self._last_header, self._horizon, self._warmup
        if not due.ids:
            return
        start = time.perf_counter()
        forecast = self._predictor.forecast(due.history, int(round(horizon * RATE_HZ)), warmup)
        with self._lock:
            self._latencies.append(time.perf_counter() - start)
            self._window['forecasts'] += len(due.ids)
        self._publish(header, due, forecast, horizon)

    def _publish(self, header, due, forecast, horizon: float):
        ahead = messages.seconds_ahead(forecast.times, due.times,
                                       messages.stamp_seconds(header.stamp))
        self._points_pub.publish(messages.forecast_points(
            header, due.ids, due.observed, forecast.observed_labels[:, -1], forecast.poses,
            ahead, forecast.labels))
        if self._trajectory_pub.get_subscription_count():
            self._trajectory_pub.publish(messages.forecast_trajectory(
                header, due.ids, forecast.poses, ahead.max(axis=0)))
        lines = messages.label_lines(due.ids, self._predictor.label_names,
                                     forecast.observed_labels, forecast.labels, ahead)
        self._labels_pub.publish(messages.labels_message(lines))
        if self._publish_markers and self._markers_pub.get_subscription_count():
            self._markers_pub.publish(markers.forecast_markers(
                header, due.ids, due.observed, forecast.poses, horizon, lines))

    def _delete_markers(self, person_ids):
        if person_ids and self._publish_markers:
            self._markers_pub.publish(markers.deleted_markers(self._header(), person_ids))

    def _header(self):
        return self._last_header or messages.make_header('', 0.0)

    # --- diagnostics ----------------------------------------------------------------------

    def _diagnose(self):
        with self._lock:
            vanished = self._expire_idle()
            values, level, summary = self._report()
        self._delete_markers(vanished)
        header = Header(stamp=self.get_clock().now().to_msg())
        self._diagnostics_pub.publish(messages.diagnostics(
            header, f'{self.get_name()}: forecaster', level, summary, values))

    def _expire_idle(self):
        """Expire persons by the stamp clock extrapolated since the last input."""
        if self._anchor is None:
            return []
        stamp, arrival = self._anchor
        return self._expire(stamp + time.monotonic() - arrival)

    def _report(self):
        """Diagnostic values, level and summary of the window since the last report."""
        now = time.monotonic()
        elapsed = max(now - self._window['since'], 1e-9)
        latencies = np.array(self._latencies) * 1000.0 if self._latencies else np.zeros(1)
        self._counts[SKIPPED] = self._tracks.skipped
        values = {
            'input_rate_hz': f'{self._window["inputs"] / elapsed:.1f}',
            'forecasts_per_s': f'{self._window["forecasts"] / elapsed:.1f}',
            'inference_latency_median_ms': f'{np.median(latencies):.1f}',
            'inference_latency_p99_ms': f'{np.percentile(latencies, 99):.1f}',
            'tracked_persons': len(self._tracks),
            **self._counts,
        }
        self._window = {'inputs': 0, 'forecasts': 0, 'since': now}
        new = {k: self._counts[k] - self._reported[k] for k in COUNTERS
               if k not in ROUTINE and self._counts[k] > self._reported[k]}
        self._reported = Counter(self._counts)
        problems = []
        skipped = new.pop(SKIPPED, 0)
        if skipped:  # overload, not bad input: say what it means
            problems.append(f'behind the input: {skipped} due forecasts skipped (newest '
                            f'input first), {values["forecasts_per_s"]} person forecasts/s, '
                            f'inference {values["inference_latency_median_ms"]} ms')
        if new:
            problems.append('input problems: ' + ', '.join(f'{k} +{n}' for k, n in new.items()))
        if problems:
            return values, DiagnosticStatus.WARN, '; '.join(problems)
        return values, DiagnosticStatus.OK, f'tracking {len(self._tracks)} persons'


def usage() -> str:
    """Return the node's --help: its topics and every parameter with default and range."""
    def row(name, default, description, span):
        bounds = f'; range {span[0]} - {span[1]}' if span else ''
        shown = {'joint_names': 'the canonical 17', 'warmup': "the model's"}.get(
            name, repr(default))
        return textwrap.fill(f'{name:17s} {description} (default {shown}{bounds})', 88,
                             initial_indent='  ', subsequent_indent=' ' * 20)
    return '\n'.join([
        'usage: symlabel_node [--ros-args [-p NAME:=VALUE] [--params-file FILE] '
        '[-r skeletons:=TOPIC]]',
        '       ros2 run symlabel_ros symlabel_node --ros-args ...',
        '       ros2 launch symlabel_ros symlabel.launch.py (config/symlabel.yaml)',
        '',
        'Forecasts the poses and action labels of every tracked person. In: skeletons',
        '(k4a MarkerArray or PoseArray). Out: ~/forecast/points, ~/forecast/trajectory,',
        '~/labels, ~/markers, /diagnostics.',
        '',
        'start-up parameters:',
        *(row(*entry) for entry in START_UP_PARAMETERS),
        'run-time parameters (ros2 param set /symlabel NAME VALUE):',
        *(row(*entry) for entry in RUN_TIME_PARAMETERS),
        row('warmup', None, WARMUP_DESCRIPTION, (0, 'history - 1')),
        'read-only, from the weights: history, label_names.',
    ])


def main(args=None) -> int:
    """Run the node until shutdown; 1 when it cannot start (model, parameters)."""
    argv = sys.argv if args is None else args
    own = argv[1:argv.index('--ros-args')] if '--ros-args' in argv else argv[1:]
    if '-h' in own or '--help' in own:
        print(usage())
        return 0
    rclpy.init(args=args)
    try:
        node = SymlabelNode()
    except (StartupError, ModelFileError, ParameterException) as error:
        rclpy.logging.get_logger('symlabel').fatal(f'cannot start: {error}')
        rclpy.try_shutdown()
        return 1
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        # Ctrl-C under ros2 launch arrives twice (the terminal signals the process group,
        # launch forwards another): the second must not cut the clean-up short and leave
        # the inference process behind.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
