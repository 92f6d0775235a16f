# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Entry point of ``symlabel_node``: Ctrl-C at any moment of start-up ends it quietly.

The node's imports (torch, rclpy) take seconds, long before the node's own signal
handling is in place; Python's default handler would print a traceback from whichever
import was running. This module imports nothing heavy until its handler is set. The
handler ends the process at once instead of raising: an exception raised in the middle of
an extension module's initialisation becomes that import's ImportError (rclpy's pybind11
module), or, thrown through its C++ frames, aborts the process (torch's). Nothing is
running yet that would need to be shut down.
"""

import os
import signal
import sys

EXIT_CANNOT_START = 1


def _interrupted(signum, frame):
    print('[FATAL] [symlabel]: cannot start: interrupted', file=sys.stderr, flush=True)
    sys.stdout.flush()
    os._exit(EXIT_CANNOT_START)


def main(args=None) -> int:
    """Run the node (``symlabel_ros.ros.node.main``) with Ctrl-C handled during imports."""
    signal.signal(signal.SIGINT, _interrupted)
    from symlabel_ros.ros import node  # noqa: I100 (after the handler, on purpose)
    return node.main(args)  # sets its own handlers


if __name__ == '__main__':
    sys.exit(main())
