# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A NumpyNet forecasting in a child process of its own.

A forecast is hundreds of small numpy calls, each taking and releasing the GIL. Beside
a ROS executor that decodes 50 Hz input in Python, both threads of one process wait on
each other for the GIL: in the node, inference of 4 persons took 11 ms instead of 8 and
input decoding slowed too. In a child process the forecast runs on the other core at
full speed. Requests and replies are pickles over the child's stdin and stdout; the
child imports numpy and ``symlabel_ros.engines.numpy_net`` only (no torch, no rclpy).
"""

import os
import pickle
import signal
import subprocess
import sys
import threading

import numpy as np

from symlabel_ros.engines.numpy_net import NumpyNet


class InferenceProcessError(RuntimeError):
    """The child process failed or died; the next forecast starts a new one."""


class InferenceProcess:
    """``forecast`` as NumpyNet.forecast, computed in a child process."""

    def __init__(self, net: NumpyNet, threads: int = 1):
        self._net, self._threads = net, int(threads)
        self._lock = threading.Lock()
        self._child = None
        self.starts = 0

    @property
    def restarts(self) -> int:
        """Children started after the first (after a death or a kill)."""
        return max(self.starts - 1, 0)

    def forecast(self, poses: np.ndarray, future: int, warmup: int):
        with self._lock:
            try:
                child = self._child or self._start()
                pickle.dump(('forecast', poses, future, warmup), child.stdin, protocol=5)
                child.stdin.flush()
                status, value = pickle.load(child.stdout)
            except (OSError, EOFError, pickle.UnpicklingError) as error:
                self._stop()
                raise InferenceProcessError(f'inference process died: {error!r}') from None
        if status != 'ok':
            raise InferenceProcessError(f'inference process failed: {value}')
        return value

    def close(self):
        with self._lock:
            self._stop()

    def kill(self) -> bool:
        """
        Kill the child now, from any thread (a watchdog's, a shutdown's); True if one ran.

        A forecast waiting for it fails at once (InferenceProcessError); the next one
        starts a new child. Unlike close, this never waits for the forecast's lock.
        """
        child = self._child
        if child is None or child.poll() is not None:
            return False
        child.kill()
        return True

    def _start(self) -> subprocess.Popen:
        env = dict(os.environ, OPENBLAS_NUM_THREADS=str(self._threads))  # numpy's BLAS
        # A session of its own: a terminal's Ctrl-C reaches the parent only, which stops
        # the child; a parent that dies closes the pipe, and the child ends on its own.
        child = subprocess.Popen([sys.executable, '-m', __name__], stdin=subprocess.PIPE,
                                 stdout=subprocess.PIPE, env=env, start_new_session=True)
        self._child = child  # before writing to it: a failed write stops it
        self.starts += 1
        pickle.dump(self._net, child.stdin, protocol=5)
        child.stdin.flush()
        return child

    def _stop(self):
        child, self._child = self._child, None
        if child is None:
            return
        try:
            pickle.dump(('stop',), child.stdin, protocol=5)
            child.stdin.close()
            child.wait(5.0)
        except (OSError, subprocess.TimeoutExpired):
            child.kill()
            child.wait()
        child.stdout.close()


def serve(requests, replies):
    """Child side: read the NumpyNet, then answer forecast requests until 'stop'."""
    try:
        net = pickle.load(requests)
    except (EOFError, pickle.UnpicklingError):  # the parent went away while sending it
        return
    while True:
        try:
            request = pickle.load(requests)
        except (EOFError, pickle.UnpicklingError):  # the parent went away
            return
        if request[0] == 'stop':
            return
        try:
            reply = ('ok', net.forecast(*request[1:]))
        except Exception as error:  # report it to the parent, keep serving
            reply = ('error', repr(error))
        try:
            pickle.dump(reply, replies, protocol=5)
            replies.flush()
        except OSError:  # the parent went away while it waited
            return


if __name__ == '__main__':
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops it
    serve(sys.stdin.buffer, sys.stdout.buffer)
