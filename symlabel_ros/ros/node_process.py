# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The node as a process on a DDS domain, and a listener of what it publishes.

One helper for everything that runs the real node from outside and watches its topics:
``symlabel_bench`` (its node rows and the soak, ``ros/node_bench.py``), ``symlabel_demo``
and the node tests (``test/ros_helpers.py`` adds their assertions and motion).

- ``NodeProcess`` starts ``python -m symlabel_ros.ros.node_main`` with parameters (after a
  parameter file, if given) on a DDS domain of this host only, its output in a log file,
  and stops it as Ctrl-C under ros2 launch does.
- ``Listener`` is a node in an rclpy context of its own on that domain: it publishes the
  node's input (best effort, as a tracker does), subscribes to any of its outputs
  (deserialised, or as raw bytes where the caller reads only what it needs), reads and
  sets the node's parameters, and spins in the caller's thread. Every wait has a timeout.
"""

import functools
import itertools
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time
from typing import Callable, Dict, Iterable, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import qos_profile_sensor_data, QoSProfile
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from symlabel_ros.bench import proc

NODE = '/symlabel'
INPUT = 'skeletons'  # the node's input topic, unremapped
OUTPUTS = {
    'points': (PointCloud2, NODE + '/forecast/points'),
    'trajectory': (MultiDOFJointTrajectory, NODE + '/forecast/trajectory'),
    'labels': (String, NODE + '/labels'),
    'markers': (MarkerArray, NODE + '/markers'),
    'diagnostics': (DiagnosticArray, '/diagnostics'),
}
START_TIMEOUT = 120.0  # s; importing torch on a machine busy training takes long
STOP_TIMEOUT = 15.0
REPLY_TIMEOUT = 10.0  # s for the parameter services to answer


def ros_env(domain_id: Optional[int] = None, **extra: str) -> Dict[str, str]:
    """
    Environment of a node process: DDS on this host only, on ``domain_id`` if given.

    Without a domain the process inherits ROS_DOMAIN_ID (a test run's, make's); ``extra``
    variables are set on top (e.g. OMP_NUM_THREADS).
    """
    env = dict(os.environ, PYTHONUNBUFFERED='1', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    env.update({name: str(value) for name, value in extra.items()})
    return env


def parameter_text(value) -> str:
    """Write a parameter value as ``-p name:=value`` reads it (YAML)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(parameter_text(v) for v in value) + ']'
    return repr(value) if isinstance(value, float) else str(value)


NODE_MODULE = 'symlabel_ros.ros.node_main'
# The node module every revision has (node_main came later): another checkout's node.
ANY_REVISION_NODE_MODULE = 'symlabel_ros.ros.node'


def node_command(parameters: Optional[Dict] = None, input_topic: Optional[str] = None,
                 params_file=None, module: str = NODE_MODULE) -> list:
    """
    Command line of the node: a parameter file, then ``-p name:=value`` overrides.

    ``input_topic`` remaps the skeleton input; None leaves it on ``skeletons``.
    """
    command = [sys.executable, '-m', module, '--ros-args']
    if params_file:
        command += ['--params-file', str(params_file)]
    for name, value in (parameters or {}).items():
        command += ['-p', f'{name}:={parameter_text(value)}']
    if input_topic:
        command += ['-r', f'skeletons:={input_topic}']
    return command


class NodeProcess:
    """
    The node as a child process with its output in a log file.

    ``log_path`` keeps the log there; without it the log is a temporary file, read into
    memory and removed when the node stops (``output()`` still returns it). ``checkout``
    runs the node of another source tree (a built checkout of any revision): its folder
    first on the path and the working directory (``-m`` puts that first), its bundled
    weights.
    """

    def __init__(self, domain_id: Optional[int] = None, parameters: Optional[Dict] = None,
                 input_topic: Optional[str] = None, params_file=None,
                 env: Optional[Dict[str, str]] = None, log_path=None, cwd=None,
                 checkout: Optional[Path] = None):
        if log_path is None:
            self._log = tempfile.NamedTemporaryFile('w+', suffix='.log', delete=False)
            self._temporary = True
        else:
            self._log = open(log_path, 'w')
            self._temporary = False
        self.log_path = Path(self._log.name)
        self._text = None
        module, env = NODE_MODULE, dict(env or {})
        if checkout is not None:
            module, cwd = ANY_REVISION_NODE_MODULE, str(checkout)
            env['PYTHONPATH'] = proc.path_with_first(checkout)
        self.process = subprocess.Popen(
            node_command(parameters, input_topic, params_file, module),
            env=ros_env(domain_id, **env), stdout=self._log, stderr=subprocess.STDOUT,
            cwd=cwd)

    @property
    def pid(self) -> int:
        return self.process.pid

    def alive(self) -> bool:
        return self.process.poll() is None

    def output(self) -> str:
        """Everything the node printed so far (kept after stop)."""
        if self._text is None:
            return self.log_path.read_text()
        return self._text

    def stop(self, timeout: float = STOP_TIMEOUT) -> int:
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
            self._log.close()
            self._text = self.output()
            if self._temporary:
                os.unlink(self.log_path)
        return self.process.returncode

    def __enter__(self) -> 'NodeProcess':
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def spin_until(executor, predicate: Callable[[], bool], timeout: float,
               step: float = 0.02) -> bool:
    """Spin an executor until predicate() holds; False after timeout seconds."""
    deadline = time.monotonic() + timeout
    while not predicate():
        left = deadline - time.monotonic()
        if left <= 0.0:
            return False
        executor.spin_once(timeout_sec=min(step, left))
    return True


def local_context(domain_id: Optional[int] = None):
    """Initialise an rclpy context on ``domain_id`` (None: ROS_DOMAIN_ID), on this host only."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'  # as the node's (ros_env)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    return context


class Listener:
    """
    Feeds the node's input and hears its outputs, in the caller's thread.

    ``outputs`` names entries of OUTPUTS. Each message of an output goes to
    ``on[name](msg, info)`` where given (info: rclpy's MessageInfo, with the DDS source
    and reception timestamps), else into ``received[name]`` as (monotonic arrival, msg)
    unless ``keep`` is false; ``counts[name]`` counts them all. Outputs in ``raw`` arrive
    as their serialised bytes: what a subscriber in another process (RViz) makes the node
    do, without this process paying to build Python messages.

    ``context``: an initialised rclpy context to use (the caller shuts it down); None
    makes one on ``domain_id`` (None: ROS_DOMAIN_ID), shut down by ``close``.
    """

    def __init__(self, input_type=MarkerArray, outputs: Sequence[str] = tuple(OUTPUTS),
                 context=None, domain_id: Optional[int] = None, input_topic: str = INPUT,
                 name: str = 'symlabel_listener', raw: Sequence[str] = (),
                 on: Optional[Dict[str, Callable]] = None, keep: bool = True,
                 depth: int = 200):
        self._own_context = context is None
        self.context = context = local_context(domain_id) if context is None else context
        self.node = rclpy.create_node(name, context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.publisher = self.node.create_publisher(input_type, input_topic,
                                                    qos_profile_sensor_data)
        self._on, self._keep = dict(on or {}), keep
        self.received = {name: [] for name in outputs}
        self.counts = dict.fromkeys(outputs, 0)
        self.subscriptions = {
            name: self.node.create_subscription(
                OUTPUTS[name][0], OUTPUTS[name][1], functools.partial(self._heard, name),
                QoSProfile(depth=depth), raw=name in raw)
            for name in outputs}
        self.parameters = AsyncParameterClient(self.node, NODE)

    def _heard(self, name: str, msg, info) -> None:
        self.counts[name] += 1
        handler = self._on.get(name)
        if handler is not None:
            handler(msg, info)
        elif self._keep:
            self.received[name].append((time.monotonic(), msg))

    def spin_until(self, predicate: Callable[[], bool], timeout: float) -> bool:
        """Spin until predicate() holds; False after timeout seconds."""
        return spin_until(self.executor, predicate, timeout)

    def spin_for(self, seconds: float) -> None:
        self.wait_until(time.monotonic() + seconds)

    def wait_until(self, deadline: float, step: float = 0.02) -> None:
        """Spin until the monotonic clock reaches ``deadline``, not later than it."""
        while True:
            left = deadline - time.monotonic()
            if left <= 0.0:
                return
            self.executor.spin_once(timeout_sec=min(step, left))

    def node_ready(self) -> bool:
        """Whether the node hears the input and this listener hears every output."""
        return (self.publisher.get_subscription_count() > 0
                and all(s.get_publisher_count() > 0 for s in self.subscriptions.values())
                and self.parameters.services_are_ready())

    def wait_for_node(self, process: NodeProcess, timeout: float = START_TIMEOUT,
                      settle: float = 0.0) -> None:
        """
        Wait until the node is up (``node_ready``); RuntimeError with its log if not.

        ``settle``: seconds more for the node's side of discovery, or its first
        best-effort inputs can be lost.
        """
        def ready():
            if not process.alive():
                raise RuntimeError(f'the node exited early:\n{process.output()[-4000:]}')
            return self.node_ready()
        if not self.spin_until(ready, timeout):
            raise RuntimeError(f'the node did not come up within {timeout:g} s:\n'
                               f'{process.output()[-4000:]}')
        self.spin_for(settle)

    def publish_paced(self, batches: Iterable[Sequence], rate: float,
                      start: Optional[float] = None) -> int:
        """
        Publish one batch of messages per tick at ``rate`` Hz in real time, spinning between.

        Batch i goes out at monotonic ``start`` + i / rate (default: now), never earlier;
        the call returns one period after the last. Messages may be serialised bytes.
        Build them beforehand, or cheaply on the fly (``batches`` may be a generator,
        pulled at its tick, right before it goes out: what it records of the time is the
        publication's): building them late makes bursts that overflow the node's
        sensor-data queue (depth 5), as a real tracker would not. Returns the ticks.
        """
        start = time.monotonic() if start is None else start
        batches = iter(batches)
        for count in itertools.count():
            self.wait_until(start + count / rate)
            batch = next(batches, None)
            if batch is None:
                return count
            for msg in batch:
                self.publisher.publish(msg)

    def set_parameters(self, timeout: float = REPLY_TIMEOUT, **values):
        """Set node parameters; the SetParametersResult of each (TimeoutError: no answer)."""
        future = self.parameters.set_parameters(
            [Parameter(name, value=value) for name, value in values.items()])
        if not self.spin_until(future.done, timeout):
            raise TimeoutError('no answer from the parameter service')
        return future.result().results

    def get_parameters(self, *names: str, timeout: float = REPLY_TIMEOUT) -> list:
        """Values of node parameters, as Python values (TimeoutError: no answer)."""
        future = self.parameters.get_parameters(list(names))
        if not self.spin_until(future.done, timeout):
            raise TimeoutError('no answer from the parameter service')
        return [parameter_value_to_python(v) for v in future.result().values]

    def messages(self, name: str, since: float = 0.0) -> list:
        """Messages of an output received after monotonic time ``since``."""
        return [msg for arrival, msg in self.received[name] if arrival >= since]

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        if self._own_context:
            self.context.try_shutdown()
