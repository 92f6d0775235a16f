# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The guard node ``symlabel_guard``: a robot speed scale from the forecast, failing safe.

It reads the forecaster's ``~/forecast/points`` cloud (remap ``forecast``), measures
every forecast joint against the robot's spheres and capsules (``symlabel_ros.collision``)
and publishes a speed scale in [0, 1], the minimum predicted separation, the time to
contact and a state (clear, slow, stop, stale), on every forecast and on a timer.

Fail safe: no usable forecast for ``stale_timeout`` (forecaster dead, sensor gone), a
malformed cloud or one in another frame than the geometry: the state is 'stale' and the
scale ``stale_speed_scale``. There is no tf here: the geometry is given in the frame of
the forecast (``frame_id``; a user with tf transforms the robot's geometry, or remaps a
forecaster fed with skeletons in the robot's frame).
"""

import math
import sys
from typing import Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseArray
import numpy as np
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Float64, String
from visualization_msgs.msg import Marker, MarkerArray

from symlabel_ros.collision import assess, Assessment, GeometryError, GuardLimits, \
    RobotGeometry
from symlabel_ros.pipeline import stamp_seconds
from symlabel_ros.ros import messages
from symlabel_ros.ros.parameters import descriptor
from symlabel_ros.ros.stop_request import run_until_stopped, stop_requests

# name, default, description, range; every one changes at run time.
PARAMETERS = (
    ('stop_distance', 0.3, 'm: a joint closer to the robot than this stops it', (0.0, 5.0)),
    ('slow_distance', 1.0, 'm: the robot slows once a joint is predicted closer', (0.05, 10.0)),
    ('lookahead', 1.0, 's of the forecast that count', (0.1, 4.0)),
    ('reaction_time', 0.25, 's: contact predicted this soon stops the robot', (0.0, 4.0)),
    ('stale_timeout', 0.3, 's without a usable forecast before the state is stale',
     (0.02, 10.0)),
    ('stale_speed_scale', 0.0, 'speed scale while stale (0: stop)', (0.0, 1.0)),
    ('link_radius', 0.05, 'm: radius of the capsules between robot_links points', (0.0, 1.0)),
    ('publish_rate', 20.0, 'Hz of the timer that republishes (staleness shows)', (1.0, 200.0)),
)
GEOMETRY = (
    ('spheres', [0.0], 'robot spheres: x y z r each (m), in frame_id; [0.0]: none'),
    ('capsules', [0.0], 'robot capsules: x1 y1 z1 x2 y2 z2 r each (m); [0.0]: none'),
    ('frame_id', '', "frame of the geometry; empty: the first forecast cloud's frame"),
)
CLOUD_FIELDS = ('x', 'y', 'z', 't', 'person', 'joint')
COLORS = {'clear': (0.1, 0.8, 0.2), 'slow': (1.0, 0.8, 0.0), 'stop': (0.9, 0.1, 0.1),
          'stale': (0.5, 0.5, 0.5)}


def _flat(values) -> list:
    """Read a geometry parameter ([0.0] means none: ROS has no empty parameter arrays)."""
    values = list(values)
    return [] if values == [0.0] else values


class GuardNode(Node):
    """Turns forecasts into a speed scale for the robot."""

    def __init__(self):
        super().__init__('symlabel_guard')
        for name, default, description, span in PARAMETERS:
            self.declare_parameter(name, default, descriptor(description, span=span))
        for name, default, description in GEOMETRY:
            self.declare_parameter(name, default, descriptor(description))
        self._limits = self._read_limits({})
        self._static = self._read_geometry({})
        self._links: Optional[RobotGeometry] = None
        self._frame = self.get_parameter('frame_id').value
        self._last: Optional[Assessment] = None
        self._fresh_until = None          # node time until which the last forecast counts
        self._counts = {'forecasts': 0, 'rejected': 0, 'stale_periods': 0}
        self._reason, self._was_stale = 'no forecast yet', True
        reliable = QoSProfile(depth=5)
        self.create_subscription(PointCloud2, 'forecast', self._on_forecast, reliable)
        self.create_subscription(PoseArray, 'robot_links', self._on_links, reliable)
        self._outputs = {
            'speed_scale': self.create_publisher(Float64, '~/speed_scale', reliable),
            'min_distance': self.create_publisher(Float64, '~/min_distance', reliable),
            'time_to_contact': self.create_publisher(Float64, '~/time_to_contact', reliable),
            'state': self.create_publisher(String, '~/state', reliable),
            'markers': self.create_publisher(MarkerArray, '~/markers', reliable),
            'diagnostics': self.create_publisher(DiagnosticArray, '/diagnostics', reliable),
        }
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._timer = self.create_timer(1.0 / self.get_parameter('publish_rate').value,
                                        self._on_timer)
        frame = self._frame or 'of the first forecast'
        self.get_logger().info(
            f'guarding {self._static.parts} robot parts in the frame {frame}; stop '
            f'{self._limits.stop_distance} m, slow {self._limits.slow_distance} m, '
            f'look-ahead {self._limits.lookahead} s')

    # --- parameters -----------------------------------------------------------------------

    def _read_limits(self, changes: dict) -> GuardLimits:
        def value(name):
            return changes.get(name, self.get_parameter(name).value)
        return GuardLimits(value('stop_distance'), value('slow_distance'), value('lookahead'),
                           min(value('reaction_time'), value('lookahead')))

    def _read_geometry(self, changes: dict) -> RobotGeometry:
        def value(name):
            return _flat(changes.get(name, self.get_parameter(name).value))
        return RobotGeometry.from_flat(value('spheres'), value('capsules'))

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        changes = {p.name: p.value for p in parameters}
        try:
            limits, geometry = self._read_limits(changes), self._read_geometry(changes)
        except (ValueError, GeometryError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._limits, self._static = limits, geometry
        self._frame = changes.get('frame_id', self._frame)
        if 'publish_rate' in changes:
            self._timer.timer_period_ns = int(1e9 / changes['publish_rate'])
        return SetParametersResult(successful=True)

    # --- input ----------------------------------------------------------------------------

    def _robot(self) -> RobotGeometry:
        return self._static.merged(self._links) if self._links else self._static

    def _on_links(self, msg: PoseArray):
        if self._frame and msg.header.frame_id != self._frame:
            return self._reject(f'robot_links in {msg.header.frame_id!r}, not {self._frame!r}')
        points = np.array([[p.position.x, p.position.y, p.position.z] for p in msg.poses])
        if not len(points) or not np.isfinite(points).all():
            return self._reject('robot_links empty or not finite')
        radius = self.get_parameter('link_radius').value
        self._links = RobotGeometry.from_link_points(points, radius)

    def _reject(self, reason: str):
        self._counts['rejected'] += 1
        self._reason = reason
        self.get_logger().warn(reason, throttle_duration_sec=2.0)

    def _on_forecast(self, msg: PointCloud2):
        frame = msg.header.frame_id
        if not self._frame:
            self._frame = frame
        if frame != self._frame:
            return self._reject(f'forecast in frame {frame!r}, the geometry is in '
                                f'{self._frame!r}: not compared')
        missing = set(CLOUD_FIELDS) - {f.name for f in msg.fields}
        if missing:
            return self._reject(f'forecast cloud without fields {sorted(missing)}')
        try:
            points = messages.cloud_array(msg)
        except (KeyError, ValueError, TypeError) as error:
            return self._reject(f'malformed forecast cloud: {error!r}')
        now = self.get_clock().now().nanoseconds * 1e-9
        age = now - stamp_seconds(msg.header.stamp)
        timeout = self._stale_timeout()
        if age > timeout:
            return self._reject(f'forecast {age:.2f} s old (stale_timeout {timeout:.2f} s)')
        xyz = np.stack([points['x'], points['y'], points['z']], -1).astype(float)
        if not np.isfinite(xyz).all():
            return self._reject('forecast cloud holds non-finite points')
        # Times ahead of now: the forecast started at its stamp, ``age`` ago.
        ahead = np.maximum(points['t'].astype(float) - max(age, 0.0), 0.0)
        self._last = assess(xyz, ahead, points['person'], points['joint'], self._robot(),
                            self._limits)
        self._fresh_until = now + timeout - max(age, 0.0)
        self._counts['forecasts'] += 1
        self._publish(self._last, 'forecast')

    def _stale_timeout(self) -> float:
        return self.get_parameter('stale_timeout').value

    # --- output ---------------------------------------------------------------------------

    def _on_timer(self):
        now = self.get_clock().now().nanoseconds * 1e-9
        if self._fresh_until is None or now > self._fresh_until:
            if not self._was_stale:
                self._counts['stale_periods'] += 1
                self._reason = (f'no usable forecast for {self._stale_timeout():.2f} s')
                self.get_logger().warn(self._reason, throttle_duration_sec=2.0)
            self._publish(None, self._reason)
        else:
            self._publish(self._last, 'timer')

    def _publish(self, risk: Optional[Assessment], why: str):
        """Publish the figures of ``risk``; None publishes the stale state."""
        stale = risk is None
        self._was_stale = stale
        scale = self.get_parameter('stale_speed_scale').value if stale else risk.speed_scale
        state = 'stale' if stale else risk.state
        pubs = self._outputs
        pubs['speed_scale'].publish(Float64(data=float(scale)))
        pubs['min_distance'].publish(Float64(data=math.inf if stale else risk.min_distance))
        pubs['time_to_contact'].publish(
            Float64(data=math.inf if stale else risk.time_to_contact))
        pubs['state'].publish(String(data=state))
        if pubs['markers'].get_subscription_count():
            pubs['markers'].publish(self._markers(risk, state))
        if why != 'forecast':
            pubs['diagnostics'].publish(self._diagnostics(state, scale, why))

    def _header(self):
        return messages.make_header(self._frame, self.get_clock().now().nanoseconds * 1e-9)

    def _markers(self, risk: Optional[Assessment], state: str) -> MarkerArray:
        header, color = self._header(), COLORS[state]
        out = MarkerArray(markers=[Marker(header=header, action=Marker.DELETEALL)])
        robot = self._robot()
        for i, (x, y, z, r) in enumerate(robot.spheres):
            out.markers.append(_shape(header, 'robot', i, Marker.SPHERE, (x, y, z),
                                      (2 * r,) * 3, color))
        for i, capsule in enumerate(robot.capsules):
            out.markers.append(_segment(header, len(robot.spheres) + i, capsule, color))
        for person in (risk.persons.values() if risk else ()):
            x, y, z = person.closest_point
            out.markers.append(_shape(header, 'closest', person.person, Marker.SPHERE,
                                      (x, y, z), (0.08,) * 3, color))
            text = (f'{person.person}: {person.joint} {person.min_distance:.2f} m'
                    + ('' if math.isinf(person.time_to_contact)
                       else f', contact in {person.time_to_contact:.2f} s'))
            label = _shape(header, 'contact', person.person, Marker.TEXT_VIEW_FACING,
                           (x, y, z + 0.25), (0.0, 0.0, 0.12), (1.0, 1.0, 1.0))
            label.text = text
            out.markers.append(label)
        return out

    def _diagnostics(self, state: str, scale: float, why: str) -> DiagnosticArray:
        level = DiagnosticStatus.ERROR if state == 'stale' else DiagnosticStatus.OK
        message = f'{state}, speed scale {scale:.2f}' + (f': {why}' if state == 'stale'
                                                         else '')
        values = {**self._counts, 'state': state, 'speed_scale': f'{scale:.3f}',
                  'robot_parts': self._robot().parts, 'frame_id': self._frame,
                  'last_rejection': self._reason}
        return messages.diagnostics(self._header(), 'symlabel_guard', level, message, values)


def _shape(header, ns, ident, kind, position, scale, color) -> Marker:
    marker = Marker(header=header, ns=ns, id=int(ident), type=kind, action=Marker.ADD)
    position = [float(v) for v in position]
    marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = position
    marker.pose.orientation.w = 1.0
    marker.scale.x, marker.scale.y, marker.scale.z = map(float, scale)
    marker.color.r, marker.color.g, marker.color.b = map(float, color)
    marker.color.a = 0.6
    return marker


def _segment(header, ident, capsule, color) -> Marker:
    """Draw a capsule as a thick line between its ends (RViz has no capsule shape)."""
    marker = _shape(header, 'robot', ident, Marker.LINE_LIST, (0, 0, 0),
                    (2 * capsule[6], 0, 0), color)
    for end in (capsule[:3], capsule[3:6]):
        point = type(marker.pose.position)()
        point.x, point.y, point.z = map(float, end)
        marker.points.append(point)
    return marker


def main(args=None) -> int:
    """Console entry point ``symlabel_guard``."""
    if any(a in ('-h', '--help') for a in (args or sys.argv[1:])):
        print(usage())
        return 0
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_requests()  # rclpy's handlers off: see stop_request
    try:
        run_until_stopped(GuardNode(), stop)
    except (GeometryError, ValueError) as error:
        print(f'[FATAL] symlabel_guard: {error}', file=sys.stderr)
        rclpy.try_shutdown()  # destroys a node refused while it was built, too
        return 1
    return 0


def usage() -> str:
    """Return the --help text: topics and parameters with their defaults and ranges."""
    lines = ['usage: symlabel_guard [--ros-args -r forecast:=/symlabel/forecast/points '
             '-p name:=value ...]', '',
             'Speed scale for a robot from the forecast of symlabel_node.', '',
             'topics: forecast (in, PointCloud2), robot_links (in, PoseArray); ~/speed_scale, '
             '~/min_distance, ~/time_to_contact (Float64), ~/state (String), ~/markers, '
             '/diagnostics', '', 'parameters:']
    for name, default, description, span in PARAMETERS:
        lines.append(f'  {name} (default {default}, {span[0]} .. {span[1]}): {description}')
    for name, default, description in GEOMETRY:
        lines.append(f'  {name} (default {default!r}): {description}')
    return '\n'.join(lines)


if __name__ == '__main__':
    sys.exit(main())
