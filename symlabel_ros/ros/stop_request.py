# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Ctrl-C and SIGTERM as a request to stop, answered between callbacks.

rclpy's own signal handlers raise KeyboardInterrupt wherever the main thread is, even
inside rclpy's taking of a message or a publish, which then fails (RuntimeError,
RCLError) and ends the process with a traceback and exit code 1. With those handlers off
(``rclpy.init(signal_handler_options=SignalHandlerOptions.NO)``) the signals here only
set a flag: the callback in progress finishes, then the spin loop ends.
"""

import signal
import threading

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

# How often the spin loop looks at the flag when no callback is ready.
SPIN_PERIOD_S = 0.1


def stop_requests() -> threading.Event:
    """Return an event that SIGINT and SIGTERM set from now on."""
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    return stop


def ignore_requests() -> None:
    """
    Ignore SIGINT and SIGTERM from now on, for the clean-up.

    Ctrl-C under ros2 launch arrives twice (the terminal signals the process group,
    launch forwards another), and Python resets its own handlers to the default one as
    it exits: a late second signal would kill the clean-up, leaving the inference
    process behind and exit code -2.
    """
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)


def run_until_stopped(node: Node, stop: threading.Event) -> None:
    """Run ``node``'s callbacks until ``stop`` is set, then destroy it and shut rclpy down."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while not stop.is_set():
            executor.spin_once(timeout_sec=SPIN_PERIOD_S)
    except ExternalShutdownException:
        pass
    finally:
        ignore_requests()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
