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
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data, QoSProfile
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from symlabel_ros.pipeline import COUNT_KEYS, Doubt, ForecastPipeline, horizon_frames, \
    HORIZON_RANGE_S, horizon_refusal, Refusal, stamp_seconds, UP_AXES
from symlabel_ros.predictor import ENGINES, ModelFileError, Predictor
from symlabel_ros.ros import markers, messages, outputs
from symlabel_ros.ros.input_watch import InputWatch
from symlabel_ros.ros.parameters import descriptor
from symlabel_ros.ros.stop_request import run_until_stopped, stop_requests
from symlabel_ros.skeleton import JOINT_NAMES, NUM_JOINTS, TRACKER_LAYOUTS
from symlabel_ros.tracking import PersonTracks, Reason
from symlabel_ros.up_axis import forecast_upright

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
DROPPED = 'inputs_dropped'
RESTARTS = 'inference_restarts'
COUNTERS = COUNT_KEYS + (
    messages.BAD_MARKER_ID, messages.WRONG_JOINT_COUNT, messages.MALFORMED_MESSAGE, SKIPPED,
    DROPPED, RESTARTS)
# Counters that are routine (occluded joints, persons leaving), not a sign of trouble.
ROUTINE = (Reason.NAN_FILLED.value, Reason.EXPIRED.value)
# /diagnostics levels of lag: the age of published forecasts (their input's stamp to
# publication, on the node's clock) and the time input waited before the node read it.
AGE_WARN_S, AGE_ERROR_S = 0.2, 1.0
QUEUE_WARN_S = 0.1
# Stamps further than this behind the node's clock are on another clock (a replay
# without use_sim_time), not a lag: the age is reported but not judged.
OTHER_CLOCK_S = 60.0
# The inference watchdog: a forecast that takes this many times the p99 latency, and
# at least WATCHDOG_MIN_S, has hung; the inference process is killed and restarted.
WATCHDOG_FACTOR, WATCHDOG_MIN_S, WATCHDOG_PERIOD_S = 10.0, 0.5, 0.25
WARNINGS = {
    Reason.NAN_FILLED: 'filled NaN joints from the last pose',
    Reason.NAN_DROPPED: 'dropped a frame with too many NaN joints',
    Reason.STAMP_DUPLICATE: 'dropped a frame with a duplicated stamp',
    Reason.STAMP_BACKWARDS: 'dropped a frame whose stamp went backwards',
    Reason.GAP_RESET: 'reset a history after a gap longer than max_gap',
    Reason.FRAME_RESET: 'input frame_id changed: reset every history',
    Reason.MAX_PERSONS: 'ignored a person beyond max_persons',
    Reason.FAR_AWAY: 'dropped a frame with joints beyond max_range of the sensor',
    Reason.LONG_BONES: 'dropped a frame with bones longer than any person has',
    Reason.TOO_FAST: 'dropped a frame that moved a person faster than anyone runs',
    Refusal.STAMP_INVALID: 'dropped a message whose stamp has nanosec >= 1e9',
    Refusal.STAMP_JUMP: 'dropped a message whose stamp jumped beyond stamp_tolerance',
    Refusal.STAMP_AHEAD: 'dropped a message stamped beyond stamp_tolerance ahead of the '
                         "node's clock",
    Refusal.FRAME_ID_EMPTY: 'dropped a message with an empty frame_id',
    Refusal.TIMELINE_RESET: 'input stamps moved for good: reset every history',
    Refusal.FORECAST_NOT_FINITE: 'dropped a forecast with non-finite values',
    Doubt.NOT_Z_UP: 'the people stand along another axis than +z of the input frame (a '
                    "camera's optical frame?): forecasts assume REP 103 axes with z up; "
                    'transform the skeletons first, or set up_axis:=auto',
    messages.BAD_MARKER_ID: 'skipped markers whose id is no body_id * 100 + joint index (of '
                            'k4abt or joint_layout)',
    messages.WRONG_JOINT_COUNT: 'dropped a PoseArray whose length does not match joint_names '
                                'or joint_layout',
    messages.MALFORMED_MESSAGE: 'dropped a message that is no well-formed MarkerArray',
}


# (name, default, description, range): read once at start-up, read-only afterwards.
START_UP_PARAMETERS = (
    ('input_format', 'k4a_markers', 'skeletons message: ' + ' or '.join(INPUT_FORMATS), None),
    ('joint_names', list(JOINT_NAMES), 'pose_array: the joint of each pose (every canonical '
     'joint once; other names are ignored)', None),
    ('joint_layout', '', "a tracker's joints instead (" + ', '.join(TRACKER_LAYOUTS)
     + '): k4a_markers ids body_id * 100 + its joint index, pose_array poses in its order; '
     "empty: the format's own (k4abt ids, joint_names)", None),
    ('model_path', '', 'model file; empty: the bundled weights', None),
    ('device', 'cpu', 'inference device: cpu or cuda', None),
    ('engine', 'process', 'CPU inference: ' + ', '.join(ENGINES)
     + " (process: numpy in a child process, free of the executor's GIL)", None),
    ('threads', 1, 'CPU threads of inference (numpy BLAS and torch)', (1, 64)),
    ('max_persons', 8, 'persons tracked at most', (1, 64)),
    ('track_timeout', 1.0, 's a person may go unseen before it is dropped', (0.05, 60.0)),
    ('max_gap', 0.25, 's between frames above which a history restarts', (0.02, 2.0)),
    ('stamp_tolerance', 1.0, 's a message stamp may jump from the ones before (unless the '
     "next message confirms the jump) or lie ahead of the node's clock", (0.1, 60.0)),
    ('max_range', 50.0, 'm from the input frame origin beyond which joints are rejected',
     (1.0, 1000.0)),
    ('up_axis', 'z', "the input frame's up: " + ' or '.join(UP_AXES)
     + " (z: REP 103; auto: the people's torsos and feet tell, for a camera's frame)", None),
)
# Changeable at run time (ros2 param set); warmup too, whose default is the model's.
RUN_TIME_PARAMETERS = (
    ('horizon', 1.0, 's forecast ahead', HORIZON_RANGE_S),
    ('predict_every', 1, 'forecast every n-th new 50 Hz frame', (1, 50)),
    ('publish_markers', True, 'publish RViz markers on ~/markers', None),
)
WARMUP_DESCRIPTION = ('frames f_G re-estimates before forecasting; the model was trained with '
                      'its default, and other values forecast worse')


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
        tracks = PersonTracks(self._predictor.history_frames, self._param('max_gap'),
                              self._param('track_timeout'), self._param('max_persons'),
                              self._param('predict_every'), self._param('max_range'))
        try:
            self._pipeline = ForecastPipeline(tracks, self._predictor.label_names,
                                              self._param('stamp_tolerance'),
                                              up_axis=self._param('up_axis'))
        except ValueError as error:   # an up_axis it does not know
            raise StartupError(str(error)) from None
        self._horizon, self._warmup = self._param('horizon'), self._param('warmup')
        self._publish_markers = self._param('publish_markers')
        refusal = horizon_refusal(self._horizon, self._pipeline.tracks.predict_every)
        if refusal:
            raise StartupError(refusal)
        self._reported = Counter(dict.fromkeys(COUNTERS, 0))
        self._latencies = deque(maxlen=LATENCY_WINDOW)
        self._ages = deque(maxlen=LATENCY_WINDOW)
        self._input_watch = InputWatch()
        self._window = {'inputs': 0, 'forecasts': 0, 'since': time.monotonic()}
        self._anchor = None
        self._in_flight = None    # monotonic start of the forecast running now
        self._stall = ''          # why the watchdog restarted inference, until reported
        self._warn_loggers = {}
        self._create_interfaces()
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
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
        if input_format not in INPUT_FORMATS:
            raise StartupError(f'input_format must be one of {INPUT_FORMATS}, '
                               f'got {input_format!r}')
        try:
            layout = messages.input_layout(input_format, self._param('joint_layout'),
                                           self._param('joint_names'))
        except ValueError as error:
            raise StartupError(str(error)) from None
        if input_format == 'k4a_markers':  # read from the serialised bytes (raw=True)
            return lambda data: messages.k4a_cdr_observation(data, layout)
        return lambda msg: messages.from_pose_array(msg, layout)

    def _create_interfaces(self):
        raw = self._param('input_format') == 'k4a_markers'
        self._subscription = self.create_subscription(
            MarkerArray if raw else PoseArray, 'skeletons', self._on_skeletons, INPUT_QOS,
            raw=raw)
        reliable = QoSProfile(depth=10)
        self._outputs = {name: self.create_publisher(kind, f'~/{topic}', reliable)
                         for name, (kind, topic) in outputs.TOPICS.items()}
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', reliable)
        self._wake, self._stopping = threading.Event(), False
        self._inference = threading.Thread(target=self._inference_loop,
                                           name='symlabel_inference', daemon=True)
        self._inference.start()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0, self._diagnose, clock=steady)
        self.create_timer(WATCHDOG_PERIOD_S, self._watchdog, clock=steady)

    # --- parameters -----------------------------------------------------------------------

    def _check_parameters(self, parameters) -> SetParametersResult:
        """Accept or refuse a change as a whole (ranges are the descriptors' job)."""
        changes = {p.name: p.value for p in parameters}
        tracks = self._pipeline.tracks
        refusal = horizon_refusal(changes.get('horizon', self._horizon),
                                  changes.get('predict_every', tracks.predict_every))
        return SetParametersResult(successful=not refusal, reason=refusal)

    def _apply_parameters(self, parameters):
        """Apply an accepted change."""
        changes = {p.name: p.value for p in parameters}
        with self._lock:
            self._horizon = changes.get('horizon', self._horizon)
            self._warmup = changes.get('warmup', self._warmup)
            self._publish_markers = changes.get('publish_markers', self._publish_markers)
            self._pipeline.tracks.predict_every = changes.get(
                'predict_every', self._pipeline.tracks.predict_every)
        if changes.get('publish_markers') is False:
            self._outputs['markers'].publish(markers.delete_all(self._header()))

    # --- input ----------------------------------------------------------------------------

    def _on_skeletons(self, msg, info):
        observation = self._decode(msg)
        clock = self.get_clock().now().nanoseconds * 1e-9
        with self._lock:
            self._window['inputs'] += 1
            self._input_watch.note(info)
            ingested = self._pipeline.ingest(observation, clock)
            if ingested.accepted:  # the stamp clock, for expiring persons between inputs
                self._anchor = (stamp_seconds(observation.header.stamp), time.monotonic())
        self._warn(ingested.counted)
        if ingested.nobody:  # a guard must tell "nobody there" from "the forecaster died"
            self._outputs['points'].publish(messages.empty_cloud(observation.header))
        self._wake.set()
        self._delete_markers(ingested.vanished)

    def _warn(self, counted: Counter):
        for reason, count in counted.items():
            if count and reason in WARNINGS:
                self._warn_logger(reason).warning(
                    f'{WARNINGS[reason]} ({self._pipeline.counts[reason]} so far)',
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
            self._predictor.kill()  # whatever the inference process does, it ends now
            self._inference.join(1.0)
        if hasattr(self, '_predictor'):
            self._predictor.close()
        return super().destroy_node()

    def _forecast(self):
        with self._lock:
            header, due = self._pipeline.take_due()
            rotation = self._pipeline.upright_rotation()
            horizon, warmup = self._horizon, self._warmup
            wanted = self._wanted_outputs()
        if not due.ids:
            return
        start = time.monotonic()
        self._in_flight = start
        try:
            forecast = forecast_upright(self._predictor, due.history, horizon_frames(horizon),
                                        warmup, rotation)
        finally:
            self._in_flight = None
        with self._lock:
            self._latencies.append(time.monotonic() - start)
            self._window['forecasts'] += len(due.ids)
            publication = self._pipeline.publication(header, due.ids, due.times, due.observed,
                                                     forecast, horizon)
        if publication is None:
            return
        for name, msg in outputs.build(publication, wanted):
            self._outputs[name].publish(msg)
        age = self.get_clock().now().nanoseconds * 1e-9 - stamp_seconds(header.stamp)
        with self._lock:
            self._ages.append(age)

    def _wanted_outputs(self):
        """Name the outputs someone listens to; the point cloud always (the guard's beat)."""
        wanted = {name for name, publisher in self._outputs.items()
                  if publisher.get_subscription_count()}
        if not self._publish_markers:
            wanted.discard('markers')
        return wanted | {'points'}

    def _delete_markers(self, person_ids):
        if person_ids and self._publish_markers:
            self._outputs['markers'].publish(markers.deleted_markers(self._header(), person_ids))

    def _header(self):
        return self._pipeline.header or messages.make_header('', 0.0)

    # --- watchdog and diagnostics ---------------------------------------------------------

    def _watchdog_bound(self) -> float:
        """Seconds after which a forecast counts as hung."""
        with self._lock:
            latencies = np.array(self._latencies) if self._latencies else np.zeros(1)
        return max(WATCHDOG_MIN_S, WATCHDOG_FACTOR * float(np.percentile(latencies, 99)))

    def _watchdog(self):
        started = self._in_flight
        if started is None or self._stall:
            return
        elapsed, bound = time.monotonic() - started, self._watchdog_bound()
        if elapsed <= bound:
            return
        restarted = self._predictor.kill()
        self._stall = (f'inference hung: no forecast for {elapsed:.2f} s (bound '
                       f'{bound:.2f} s); ' + ('inference process restarted' if restarted
                                              else 'engine cannot be restarted'))
        self.get_logger().error(self._stall)
        self._diagnose()  # say so now, not at the next report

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
        return self._pipeline.expire(stamp + time.monotonic() - arrival)

    def _counts(self) -> Counter:
        counts = Counter(dict.fromkeys(COUNTERS, 0))
        counts.update(self._pipeline.counts)
        counts[SKIPPED] = self._pipeline.tracks.skipped
        counts[DROPPED] = self._input_watch.dropped
        counts[RESTARTS] = self._predictor.restarts
        return counts

    def _report(self):
        """Diagnostic values, level and summary of the window since the last report."""
        now = time.monotonic()
        elapsed = max(now - self._window['since'], 1e-9)
        latencies = np.array(self._latencies) * 1000.0 if self._latencies else np.zeros(1)
        ages = np.array(self._ages) * 1000.0 if self._ages else np.zeros(1)
        counts = self._counts()
        values = {
            'input_rate_hz': f'{self._window["inputs"] / elapsed:.1f}',
            'forecasts_per_s': f'{self._window["forecasts"] / elapsed:.1f}',
            'inference_latency_median_ms': f'{np.median(latencies):.1f}',
            'inference_latency_p99_ms': f'{np.percentile(latencies, 99):.1f}',
            'forecast_age_median_ms': f'{np.median(ages):.1f}',
            'forecast_age_p99_ms': f'{np.percentile(ages, 99):.1f}',
            'input_queue_delay_p99_ms': f'{self._input_watch.delay_ms(99):.1f}',
            'tracked_persons': len(self._pipeline.tracks),
            **counts,
        }
        self._window = {'inputs': 0, 'forecasts': 0, 'since': now}
        new = {k: counts[k] - self._reported[k] for k in COUNTERS
               if k not in ROUTINE and counts[k] > self._reported[k]}
        self._reported = counts
        errors, warnings = self._lag(ages / 1000.0, new, values)
        if self._stall:
            errors.insert(0, self._stall)
            self._stall = ''
        new.pop(RESTARTS, None)
        if new:
            warnings.append('input problems: ' + ', '.join(f'{k} +{n}' for k, n in new.items()))
        if errors:
            return values, DiagnosticStatus.ERROR, '; '.join(errors + warnings)
        if warnings:
            return values, DiagnosticStatus.WARN, '; '.join(warnings)
        return values, DiagnosticStatus.OK, f'tracking {len(self._pipeline.tracks)} persons'

    def _lag(self, ages: np.ndarray, new: dict, values: dict):
        """(errors, warnings) about keeping up: skipped, dropped, waiting input, old output."""
        errors, warnings = [], []
        skipped = new.pop(SKIPPED, 0)
        if skipped:  # overload, not bad input: say what it means
            warnings.append(f'behind the input: {skipped} due forecasts skipped (newest '
                            f'input first), {values["forecasts_per_s"]} person forecasts/s, '
                            f'inference {values["inference_latency_median_ms"]} ms')
        dropped = new.pop(DROPPED, 0)
        if dropped:
            warnings.append(f'{dropped} input messages lost before the node read them')
        if self._input_watch.delay_ms(99) > QUEUE_WARN_S * 1000.0:
            warnings.append(f'input waits {values["input_queue_delay_p99_ms"]} ms (p99) '
                            'before it is read')
        if not self._ages:
            return errors, warnings
        median, p99 = float(np.median(ages)), float(np.percentile(ages, 99))
        if median > OTHER_CLOCK_S:
            warnings.append(f"input stamps are {median:.0f} s behind the node's clock (a "
                            'replay without use_sim_time?): forecast age not judged')
        elif median > AGE_ERROR_S:
            errors.append(f'forecasts are {median * 1000:.0f} ms old (median) when '
                          'published: the node lags')
        elif p99 > AGE_WARN_S:
            warnings.append(f'forecasts up to {p99 * 1000:.0f} ms old (p99) when published')
        return errors, warnings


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
    # Ctrl-C while the model loads raises KeyboardInterrupt (Python's handler), once the
    # node runs it only requests the stop (stop_request: rclpy's handlers stay off).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except (rclpy_implementation.RCLError, KeyboardInterrupt) as error:
        # RCLError: e.g. a --params-file that is missing
        reason = 'interrupted' if isinstance(error, KeyboardInterrupt) else \
            str(error).split(', at ')[0]
        print(f'[FATAL] [symlabel]: cannot start: {reason}', file=sys.stderr)
        return 1
    try:
        node = SymlabelNode()
        stop = stop_requests()
    except (StartupError, ModelFileError, ParameterException, KeyboardInterrupt,
            rclpy_implementation.RCLError) as error:
        reason = 'interrupted' if isinstance(error, KeyboardInterrupt) else error
        rclpy.logging.get_logger('symlabel').fatal(f'cannot start: {reason}')
        rclpy.try_shutdown()  # destroys a node built before the interrupt, too
        return 1
    run_until_stopped(node, stop)
    return 0


if __name__ == '__main__':
    sys.exit(main())
