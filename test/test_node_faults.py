# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Faults around the node: a hung inference process, a node that lags, Ctrl-C while hung.

One walking person streams at 30 Hz, stamped on this host's clock (the node's). After
2 s the node's inference process is stopped (SIGSTOP: alive, never answering); the
watchdog must say so on /diagnostics (ERROR), restart it and forecast again. At 6 s the
node itself stops for 1.5 s while input goes on: once it runs again it reads a queue of
old input, and must say that it lags. Then the new inference process is stopped as well
and the node gets SIGINT: it must exit cleanly, without a traceback.
"""

import os
from pathlib import Path
import signal
import time
from types import SimpleNamespace

from domains import domain
import pytest
from ros_helpers import cmu_motion, continued, input_type, k4a_ticks, NodeProcess, Probe, \
    ros_context

from symlabel_ros.pipeline import stamp_seconds
from symlabel_ros.ros.node import AGE_WARN_S

RATE = 30.0
HANG_AT_S, LAG_AT_S, LAG_S, END_S = 2.0, 6.0, 1.5, 9.0
PARAMETERS = {'predict_every': 5}


def children(pid: int):
    """Child process ids of ``pid`` (Linux /proc)."""
    found = []
    for task in Path(f'/proc/{pid}/task').iterdir():
        found += [int(c) for c in (task / 'children').read_text().split()]
    return found


@pytest.fixture(scope='module')
def hung_run(cmu_root):
    walk = continued(cmu_motion(cmu_root, 'test/walking/walking_1.txt', RATE),
                     int(END_S * RATE))
    hang, lag, resume = (int(t * RATE) for t in (HANG_AT_S, LAG_AT_S, LAG_AT_S + LAG_S))
    run = SimpleNamespace()
    node = NodeProcess(domain(2), PARAMETERS)
    try:
        with ros_context(domain(2)) as context:
            probe = Probe(context, input_type('k4a_markers'), ('points', 'diagnostics'))
            probe.wait_for_node(node)
            run.stamp0 = time.time()  # stamps on the node's clock: its age is judged
            ticks = k4a_ticks({1: walk}, RATE, run.stamp0)
            probe.publish_paced(ticks[:hang], RATE)
            run.first_child = children(node.pid)
            os.kill(run.first_child[0], signal.SIGSTOP)
            run.hung_at = time.monotonic()
            probe.publish_paced(ticks[hang:lag], RATE)
            os.kill(node.pid, signal.SIGSTOP)  # the whole node: input queues up
            probe.publish_paced(ticks[lag:resume], RATE)
            os.kill(node.pid, signal.SIGCONT)
            run.resumed_at = time.monotonic()
            probe.publish_paced(ticks[resume:], RATE)
            probe.spin_for(1.2)  # the last diagnostics report
            run.received = probe.received
            run.second_child = children(node.pid)
            for pid in run.second_child:
                os.kill(pid, signal.SIGSTOP)
            probe.close()
        stop_at = time.monotonic()
        run.exit_code = node.stop()
        run.stop_s = time.monotonic() - stop_at
    finally:
        node.stop()
    run.log = node.output()
    return run


def status(msg):
    values = {kv.key: kv.value for kv in msg.status[0].values}
    return msg.status[0].level, msg.status[0].message, values


def test_a_hung_inference_process_is_an_error_on_diagnostics(hung_run):
    errors = [(arrival, status(m)[1]) for arrival, m in hung_run.received['diagnostics']
              if arrival > hung_run.hung_at and status(m)[0] == b'\x02']
    assert errors, 'no ERROR after the inference process hung'
    # A report due just after the hang may still speak of what came before it (a node
    # slow to start on a cold machine lags, and says so): the hang has a report of its own.
    hung = [(arrival, message) for arrival, message in errors if 'inference hung' in message]
    assert hung, f'no ERROR names the hang; the first after it: {errors[0][1]}'
    arrival, message = hung[0]
    print(f'ERROR {arrival - hung_run.hung_at:.2f} s after the hang: {message}')
    assert message.startswith('inference hung') and 'restarted' in message
    assert 'inference hung' in hung_run.log


def test_forecasts_resume_on_a_new_inference_process(hung_run):
    assert hung_run.second_child and hung_run.second_child != hung_run.first_child
    after = [arrival for arrival, cloud in hung_run.received['points']
             if arrival > hung_run.hung_at + 0.5 and cloud.width > 0]
    assert after, 'no forecast after the restart'
    print(f'first forecast {after[0] - hung_run.hung_at:.2f} s after the hang')
    last = [status(m)[2] for _, m in hung_run.received['diagnostics']][-1]
    assert int(last['inference_restarts']) == 1
    stamps = [stamp_seconds(c.header.stamp) for _, c in hung_run.received['points']]
    assert max(stamps) > hung_run.stamp0 + END_S - 1.0  # served to the end of the stream


def test_a_node_that_lags_says_so(hung_run):
    after = [status(m) for arrival, m in hung_run.received['diagnostics']
             if hung_run.resumed_at <= arrival <= hung_run.resumed_at + 2.5]
    # A stopped process receives nothing either: the input waited in the sockets, and
    # the node sees the lag in the age of what it publishes (stamp to publication).
    lagging = [message for level, message, _ in after if level != b'\x00' and 'old' in message]
    print('after the node ran again: ' + ' | '.join(lagging[:2]))
    assert lagging, [m for _, m, _ in after]
    # The backlog's newest input is forecast first: how old the rest gets varies.
    assert max(float(v['forecast_age_p99_ms']) for _, _, v in after) > 1000.0 * AGE_WARN_S


def test_sigint_ends_the_node_while_its_child_hangs(hung_run):
    print(f'exit {hung_run.stop_s:.2f} s after SIGINT, code {hung_run.exit_code}')
    assert hung_run.exit_code == 0, hung_run.log
    assert 'Traceback' not in hung_run.log
    for pid in hung_run.second_child:  # the hung child went with it
        assert not Path(f'/proc/{pid}').exists() or \
            'zombie' in Path(f'/proc/{pid}/status').read_text()
