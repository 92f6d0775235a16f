# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Entry point of ``symlabel_node``: Ctrl-C at any moment of start-up ends it quietly.

The node's imports (torch, rclpy) take seconds, long before the node's own signal
handling is in place; Python's default handler would print a traceback from whichever
import was running. This module imports nothing heavy until its handler is set. A
handler that fires inside an extension module's initialisation (rclpy's pybind11 module)
has its exit turned into that import's ImportError, so an import that fails after Ctrl-C
ends as quietly.
"""

import signal
import sys

EXIT_CANNOT_START = 1
_interrupt = {'received': False}


def _interrupted(signum, frame):
    _interrupt['received'] = True
    print('[FATAL] [symlabel]: cannot start: interrupted', file=sys.stderr, flush=True)
    sys.exit(EXIT_CANNOT_START)


def _load_node():
    from symlabel_ros.ros import node  # noqa: I100 (after the handler, on purpose)
    return node


def main(args=None) -> int:
    """Run the node (``symlabel_ros.ros.node.main``) with Ctrl-C handled during imports."""
    signal.signal(signal.SIGINT, _interrupted)
    try:
        node = _load_node()
    except Exception:
        if _interrupt['received']:
            raise SystemExit(EXIT_CANNOT_START) from None
        raise
    return node.main(args)  # sets its own handlers


if __name__ == '__main__':
    sys.exit(main())
