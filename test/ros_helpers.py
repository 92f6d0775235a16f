# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Helpers of the node tests: the node as a process, a probe node, real CMU motion.

The node runs as a separate process (``python -m symlabel_ros.ros.node``) on a DDS
domain of the test module's own, so tests in parallel never hear each other. The probe
publishes skeleton messages in real time with scheduled stamps and collects every output
of the node; every wait has a timeout.
"""

from contextlib import contextmanager
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import qos_profile_sensor_data, QoSProfile
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from symlabel_ros import mocap
from symlabel_ros.resample import resample
from symlabel_ros.ros import messages

NODE = '/symlabel'
INPUT = '/probe/skeletons'
OUTPUTS = {
    'points': (PointCloud2, NODE + '/forecast/points'),
    'trajectory': (MultiDOFJointTrajectory, NODE + '/forecast/trajectory'),
    'labels': (String, NODE + '/labels'),
    'markers': (MarkerArray, NODE + '/markers'),
    'diagnostics': (DiagnosticArray, '/diagnostics'),
}
START_TIMEOUT = 120.0  # s; importing torch on a machine busy training takes long


def ros_env(domain_id: int) -> dict:
    """Environment of a node process: its own DDS domain, on this host only."""
    return dict(os.environ, ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1',
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                RMW_IMPLEMENTATION='rmw_fastrtps_cpp',
                # One inference thread: the test machine's cores are shared.
                OMP_NUM_THREADS='1')


def _yaml(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(_yaml(v) for v in value) + ']'
    return repr(value) if isinstance(value, float) else str(value)


def node_command(parameters: dict, remap_input: bool = True, params_file=None) -> list:
    """Command line of the node: a parameter file, then ``-p name:=value`` overrides."""
    command = [sys.executable, '-m', 'symlabel_ros.ros.node', '--ros-args']
    if params_file:
        command += ['--params-file', str(params_file)]
    for name, value in parameters.items():
        command += ['-p', f'{name}:={_yaml(value)}']
    if remap_input:
        command += ['-r', f'skeletons:={INPUT}']
    return command


class NodeProcess:
    """The node as a child process with its output in a temporary file."""

    def __init__(self, domain_id: int, parameters: dict, params_file=None):
        self._log = tempfile.NamedTemporaryFile('w+', suffix='.log', delete=False)
        self._text = None
        self.process = subprocess.Popen(node_command(parameters, params_file=params_file),
                                        env=ros_env(domain_id),
                                        stdout=self._log, stderr=subprocess.STDOUT,
                                        cwd=Path(__file__).resolve().parents[1])

    def alive(self) -> bool:
        return self.process.poll() is None

    def output(self) -> str:
        """Everything the node printed so far (kept after stop)."""
        if self._text is None:
            return Path(self._log.name).read_text()
        return self._text

    def stop(self, timeout: float = 15.0) -> int:
        """SIGINT twice, as Ctrl-C under ros2 launch sends it; the exit code."""
        if self.alive():
            self.process.send_signal(signal.SIGINT)
            time.sleep(0.2)  # into the clean-up, as launch's forwarded signal comes
            if self.alive():
                self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self._text is None:
            self._text = self.output()
            os.unlink(self._log.name)
        return self.process.returncode


@contextmanager
def ros_context(domain_id: int):
    """Rclpy of the test process on the given domain, shut down afterwards."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    try:
        yield context
    finally:
        context.try_shutdown()


def spin_until(executor, predicate, timeout: float, step: float = 0.02) -> bool:
    """Spin an executor until predicate() holds; False after timeout seconds."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=step)
    return True


class Probe:
    """A test node that feeds the skeleton topic and records every output."""

    def __init__(self, context, input_type, outputs=tuple(OUTPUTS)):
        self.node = rclpy.create_node('symlabel_probe', context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        # Best effort, as a tracker publishes: with a reliable writer, Fast DDS here lost
        # bursts of samples to the node's best-effort (sensor data) subscription.
        self.publisher = self.node.create_publisher(input_type, INPUT, qos_profile_sensor_data)
        self.received = {name: [] for name in outputs}
        for name in outputs:
            message_type, topic = OUTPUTS[name]
            self.node.create_subscription(
                message_type, topic,
                lambda msg, name=name: self.received[name].append((time.monotonic(), msg)),
                QoSProfile(depth=200))
        self.parameters = AsyncParameterClient(self.node, NODE)

    def spin_until(self, predicate, timeout: float) -> bool:
        """Spin until predicate() holds; False after timeout seconds."""
        return spin_until(self.executor, predicate, timeout)

    def spin_for(self, seconds: float):
        self.spin_until(lambda: False, seconds)

    def wait_for_node(self, process: NodeProcess, timeout: float = START_TIMEOUT):
        """Wait until the node subscribes to the input and publishes the outputs."""
        def ready():
            assert process.alive(), f'node exited early:\n{process.output()}'
            return (self.publisher.get_subscription_count() > 0
                    and self.node.count_publishers(OUTPUTS['points'][1]) > 0
                    and self.parameters.services_are_ready())
        assert self.spin_until(ready, timeout), f'node not up:\n{process.output()}'

    def publish_paced(self, messages_by_tick, rate: float):
        """
        Publish one message list per tick at ``rate`` Hz in real time, spinning between.

        Build the messages beforehand: building them late makes bursts that overflow
        the node's sensor-data queue (depth 5), as a real tracker would not.
        """
        start = time.monotonic()
        for i, batch in enumerate(messages_by_tick):
            for msg in batch:
                self.publisher.publish(msg)
            self.spin_until(lambda: time.monotonic() >= start + (i + 1) / rate, 1.0 + 1 / rate)

    def set_parameters(self, **values):
        """Set node parameters; the SetParametersResult of each."""
        future = self.parameters.set_parameters(
            [Parameter(name, value=value) for name, value in values.items()])
        assert self.spin_until(future.done, 10.0), 'no answer from the parameter service'
        return future.result().results

    def get_parameters(self, *names):
        future = self.parameters.get_parameters(list(names))
        assert self.spin_until(future.done, 10.0), 'no answer from the parameter service'
        return [parameter_value_to_python(v) for v in future.result().values]

    def messages(self, name: str, since: float = 0.0):
        """Messages of an output received after monotonic time ``since``."""
        return [msg for arrival, msg in self.received[name] if arrival >= since]

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


def latest_diagnostics(probe: Probe) -> dict:
    """Key/values of the node's newest diagnostic status."""
    array = probe.messages('diagnostics')[-1]
    return {kv.key: kv.value for kv in array.status[0].values}


# --- motion -----------------------------------------------------------------------------

def cmu_motion(cmu_root: Path, relative: str, rate: float) -> np.ndarray:
    """Load a CMU clip as canonical joints [F, 17, 3] resampled to ``rate`` Hz."""
    clip = mocap.load_expmap(Path(cmu_root) / relative, mocap.cmu_tree(cmu_root))
    return resample(clip.times, clip.joints, rate=rate, max_gap=np.inf)[0].joints


def continued(joints: np.ndarray, frames: int) -> np.ndarray:
    """Repeat a clip to ``frames``, each repeat moved on to where the last one ended."""
    step = joints[-1, 0] - joints[0, 0]
    step[2] = 0.0
    out, shift = [], np.zeros(3)
    while sum(len(x) for x in out) < frames:
        out.append(joints + shift)
        shift = shift + step
    return np.concatenate(out)[:frames]


def k4a_ticks(bodies: dict, rate: float, start: float, frame_id: str = 'depth_camera_link'):
    """One k4a MarkerArray per frame of {body id: [F, 17, 3]} (bodies may end early)."""
    frames = max(len(joints) for joints in bodies.values())
    return [[messages.k4a_markers(messages.make_header(frame_id, start + i / rate),
                                  {b: joints[i] for b, joints in bodies.items()
                                   if i < len(joints)})]
            for i in range(frames)]


def pose_array_ticks(joints: np.ndarray, rate: float, start: float,
                     frame_id: str = 'depth_camera_link'):
    """One PoseArray per frame of [F, 17, 3] joints (canonical joint order)."""
    return [[messages.pose_array(messages.make_header(frame_id, start + i / rate), frame)]
            for i, frame in enumerate(joints)]


def input_type(input_format: str):
    return MarkerArray if input_format == 'k4a_markers' else PoseArray
