# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Helpers of the node tests: the node as a process, a probe node, real CMU motion.

The node process and the listener are symlabel_ros.ros.node_process's, which the
benchmark and the demo use too; here they get the tests' settings: the node on a DDS
domain of the test module's own (so tests in parallel never hear each other), one
inference thread, its input on ``/probe/skeletons``. The probe publishes skeleton
messages in real time with scheduled stamps and collects every output of the node;
every wait has a timeout.
"""

from contextlib import contextmanager
from pathlib import Path

from geometry_msgs.msg import PoseArray
import numpy as np
from visualization_msgs.msg import MarkerArray

from symlabel_ros import mocap
from symlabel_ros.bench.motion import continued  # noqa: F401 (the tests' import)
from symlabel_ros.resample import resample
from symlabel_ros.ros import messages, node_process
from symlabel_ros.ros.node_process import (  # noqa: F401 (the tests' imports)
    NODE, OUTPUTS, spin_until, START_TIMEOUT, STOP_TIMEOUT)

INPUT = '/probe/skeletons'
REPOSITORY = Path(__file__).resolve().parents[1]
# One inference thread: the test machine's cores are shared.
TEST_ENV = {'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp', 'OMP_NUM_THREADS': '1'}


def ros_env(domain_id: int) -> dict:
    """Environment of a node process: its own DDS domain, on this host only."""
    return node_process.ros_env(domain_id, **TEST_ENV)


def node_command(parameters: dict, remap_input: bool = True, params_file=None) -> list:
    """Command line of the node: a parameter file, then ``-p name:=value`` overrides."""
    return node_process.node_command(parameters, INPUT if remap_input else None,
                                     params_file)


class NodeProcess(node_process.NodeProcess):
    """The node as a child process on a test domain, its input on INPUT."""

    def __init__(self, domain_id: int, parameters: dict, params_file=None):
        super().__init__(domain_id, parameters, INPUT, params_file, env=TEST_ENV,
                         cwd=REPOSITORY)


@contextmanager
def ros_context(domain_id: int):
    """Rclpy of the test process on the given domain, shut down afterwards."""
    context = node_process.local_context(domain_id)
    try:
        yield context
    finally:
        context.try_shutdown()


class Probe(node_process.Listener):
    """A test node that feeds the skeleton topic and records every output."""

    def __init__(self, context, input_type, outputs=tuple(OUTPUTS)):
        super().__init__(input_type, outputs, context=context, input_topic=INPUT,
                         name='symlabel_probe')


def latest_diagnostics(probe: Probe) -> dict:
    """Key/values of the node's newest diagnostic status."""
    array = probe.messages('diagnostics')[-1]
    return {kv.key: kv.value for kv in array.status[0].values}


# --- motion -----------------------------------------------------------------------------

def cmu_motion(cmu_root: Path, relative: str, rate: float) -> np.ndarray:
    """Load a CMU clip as canonical joints [F, 17, 3] resampled to ``rate`` Hz."""
    clip = mocap.load_expmap(Path(cmu_root) / relative, mocap.cmu_tree(cmu_root))
    return resample(clip.times, clip.joints, rate=rate, max_gap=np.inf)[0].joints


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
