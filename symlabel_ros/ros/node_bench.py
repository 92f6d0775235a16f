# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The node end to end, for ``symlabel_bench``: a row per (input rate, persons), and the soak.

The real node runs as its own process (``node_process.NodeProcess``) on a DDS domain of
this host, fed k4a MarkerArrays of a ``bench.motion.Crowd`` in real time, with every
output subscribed (points, trajectory, labels, markers, diagnostics), as an RViz session
would. The subscriptions other than /diagnostics are raw: the node builds and sends
every message, this process only reads the cloud's stamp and width from its bytes. The
inputs, too, are serialised once and patched per frame (``K4aBytes``), so that the
benchmark's own work stays small beside the node's on a 2-core machine.

Each input is stamped with its tick on a steady clock (start + i / rate), as a camera
driver stamps its frames, and published at or just after it. Latency counts from that
stamp: to the publication of the forecast cloud (its DDS source timestamp) and to its
arrival here. The node's own figures come from its /diagnostics: skipped forecasts,
forecast age (``forecast_age_median_ms``, ``forecast_age_p99_ms``), inference restarts
(``inference_restarts``), tracked persons; those a node does not report stay None.
CPU and memory are those of the node's process tree (with its inference process).
"""

from pathlib import Path
import struct
import time
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np
from rclpy.serialization import serialize_message
from visualization_msgs.msg import MarkerArray

from symlabel_ros.bench import proc
from symlabel_ros.bench.motion import Crowd
from symlabel_ros.bench.timing import percentiles
from symlabel_ros.pipeline import horizon_frames
from symlabel_ros.ros import messages
from symlabel_ros.ros.node_process import Listener, NodeProcess, OUTPUTS, START_TIMEOUT
from symlabel_ros.skeleton import NUM_JOINTS

TOPIC = '/symlabel_bench/skeletons'
# What the node runs with (beside the caller's parameters); HORIZON_S sets each person's
# points in a forecast cloud: the current pose and the forecast frames, 17 joints each.
BASE_PARAMETERS = {'input_format': 'k4a_markers', 'horizon': 1.0}
POINTS_PER_PERSON = NUM_JOINTS * (horizon_frames(BASE_PARAMETERS['horizon']) + 1)
FRAME_ID = 'depth_camera_link'
WARMUP_S = 3.0   # 1 s fills the history, the rest warms the forecasts up
SETTLE_S = 2.5   # after a row: late forecasts, the next diagnostics, persons expired
RAW_OUTPUTS = ('points', 'trajectory', 'labels', 'markers')
AGE_KEYS = ('forecast_age_median_ms', 'forecast_age_p99_ms')
RESTARTS = 'inference_restarts'
SKIPPED = 'skipped_forecasts'
TRACKED = 'tracked_persons'
# Values of the node's diagnostics that are states or counted apart, not input problems;
# rates and durations end in _hz, _per_s or _ms.
NOT_COUNTERS = {TRACKED, SKIPPED, RESTARTS}
# The soak's phantom check: a person the node tracks must have been in the input within
# its track_timeout and this much more (its diagnostics and expiry lag the input a bit).
PRESENT_SLACK_S = 1.0


# --------------------------------------------------------------------------- input

class K4aBytes:
    """
    Serialised k4a MarkerArrays of ``bodies`` persons, made by patching one template.

    The template is a real ``messages.k4a_markers`` message serialised once, with marked
    values in the fields that change (stamps, marker ids, positions); their offsets are
    found by those values, and each frame writes its own into a copy of the bytes.
    """

    _SEC, _NANOSEC, _ID, _POSITION = 1234567890, 987654321, 7_000_000, 9_000_000.0

    def __init__(self, bodies: int, frame_id: str = FRAME_ID):
        header = messages.make_header(frame_id, 0.0)
        header.stamp.sec, header.stamp.nanosec = self._SEC, self._NANOSEC
        msg = messages.k4a_markers(header, {1 + b: np.zeros((17, 3)) for b in range(bodies)})
        count = len(msg.markers)
        self.joints = count // bodies
        for k, marker in enumerate(msg.markers):
            marker.id = self._ID + k
            position = marker.pose.position
            position.x, position.y, position.z = (self._POSITION + 3 * k + c for c in range(3))
        self.template = serialize_message(msg)
        if self.template[:2] != b'\x00\x01':
            raise RuntimeError('expected little-endian CDR from rclpy')
        f64, i32 = self._views(self.template)
        self.positions = self._find(f64, self._POSITION + np.arange(3 * count), 'positions')
        self.ids = self._find(i32, self._ID + np.arange(count), 'marker ids')
        secs = np.flatnonzero((i32[:-1] == self._SEC) & (i32[1:] == self._NANOSEC))
        if len(secs) != count:
            raise RuntimeError(f'found {len(secs)} marker stamps, expected {count}')
        self.secs, self.nanosecs = secs, secs + 1
        self.bodies = bodies
        self._joint_ids = np.arange(self.joints)

    @staticmethod
    def _views(data):
        size = len(data) - 4  # CDR aligns from the end of the 4-byte encapsulation header
        return (np.frombuffer(data, '<f8', count=size // 8, offset=4),
                np.frombuffer(data, '<i4', count=size // 4, offset=4))

    @staticmethod
    def _find(view: np.ndarray, values: np.ndarray, what: str) -> np.ndarray:
        at = np.flatnonzero(np.isin(view, values))
        if len(at) != len(values) or len(np.unique(view[at])) != len(values):
            raise RuntimeError(f'cannot place the {what} in the serialised MarkerArray')
        return at[np.argsort(view[at])]

    def message(self, stamp_ns: int, bodies: Dict[int, np.ndarray]) -> bytes:
        """Serialise the MarkerArray of {body id: canonical [17, 3]} stamped ``stamp_ns``."""
        if len(bodies) != self.bodies:
            raise ValueError(f'made for {self.bodies} bodies, got {len(bodies)}')
        data = bytearray(self.template)
        f64, i32 = self._views(data)
        ids = np.fromiter(bodies, dtype=np.int64, count=len(bodies))
        joints = np.stack(list(bodies.values()))[:, messages.K4A_FROM_CANONICAL]
        f64[self.positions] = joints.reshape(-1)
        i32[self.ids] = (ids[:, None] * messages.K4A_ID_STRIDE + self._joint_ids).reshape(-1)
        sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
        i32[self.secs], i32[self.nanosecs] = sec, nanosec
        return bytes(data)


def cloud_stamp_and_width(data: bytes):
    """Stamp (ns) and width of a serialised PointCloud2 (little-endian CDR)."""
    sec, nanosec, length = struct.unpack_from('<iII', data, 4)
    at = 16 + length
    at += -(at - 4) % 4
    _, width = struct.unpack_from('<II', data, at)
    return sec * 1_000_000_000 + nanosec, width


# --------------------------------------------------------------------------- listening

class Recorder:
    """The benchmark's listener: every output subscribed; clouds and diagnostics kept."""

    def __init__(self, domain_id: int):
        self.clouds: List[tuple] = []       # (stamp ns, source ns, arrival ns, width)
        self.diagnostics: List[tuple] = []  # (stamp ns, level, message, values)
        self.listener = Listener(
            MarkerArray, tuple(OUTPUTS), domain_id=domain_id, input_topic=TOPIC,
            name='symlabel_bench', raw=RAW_OUTPUTS, keep=False,
            on={'points': self._cloud, 'diagnostics': self._diagnostics})

    def _cloud(self, data: bytes, info) -> None:
        stamp, width = cloud_stamp_and_width(data)
        self.clouds.append((stamp, info['source_timestamp'], time.time_ns(), width))

    def _diagnostics(self, msg, info) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        for status in msg.status:
            if status.name.endswith('forecaster'):
                level = ord(status.level) if isinstance(status.level, bytes) \
                    else int(status.level)
                self.diagnostics.append((stamp, level, status.message,
                                         {kv.key: kv.value for kv in status.values}))

    def start(self, parameters: Dict, domain_id: int, env: Optional[Dict] = None,
              log=print, checkout: Optional[Path] = None) -> NodeProcess:
        """Start the node (of ``checkout``, if given) on the benchmark's input; wait for it."""
        node = NodeProcess(domain_id, dict(BASE_PARAMETERS, **parameters),
                           input_topic=TOPIC, env=env, checkout=checkout)
        try:
            self.listener.wait_for_node(node, START_TIMEOUT, settle=1.0)
        except RuntimeError:
            node.stop()
            raise
        log(f'node up (pid {node.pid}), every output subscribed')
        return node

    def close(self) -> None:
        self.listener.close()


def _number(values: Dict, key: str) -> Optional[float]:
    try:
        return float(values[key])
    except (KeyError, TypeError, ValueError):
        return None


def _delta(first: Dict, last: Dict, key: str) -> Optional[int]:
    """How much a diagnostics counter grew; None where the node does not report it."""
    if key not in last:
        return None
    before = _number(first, key) if key in first else 0.0
    after = _number(last, key)
    return None if before is None or after is None else int(after - before)


def _ages(diagnostics: Sequence[tuple]) -> Dict[str, Optional[float]]:
    """Forecast age over diagnostics windows: median of their medians, worst p99."""
    medians = [v for d in diagnostics if (v := _number(d[3], AGE_KEYS[0])) is not None]
    p99s = [v for d in diagnostics if (v := _number(d[3], AGE_KEYS[1])) is not None]
    return {'forecast_age_median_ms': round(float(np.median(medians)), 1) if medians else None,
            'forecast_age_p99_ms': round(float(np.max(p99s)), 1) if p99s else None}


def _latencies(clouds: Sequence[tuple]) -> Dict:
    out = {}
    published = [(source - stamp) / 1e6 for stamp, source, _, _ in clouds if source > 0]
    received = [(arrival - stamp) / 1e6 for stamp, _, arrival, _ in clouds]
    if published:
        out['latency_to_publication'] = percentiles(published)
    if received:
        out['latency_to_receipt'] = percentiles(received)
    return out


# --------------------------------------------------------------------------- rows

def node_rows(clips, persons: Sequence[int], rates: Sequence[float], seconds: float,
              domain_id: int, parameters: Optional[Dict] = None, env: Optional[Dict] = None,
              log=print, on_row: Optional[Callable[[Dict], None]] = None,
              checkout: Optional[Path] = None) -> List[Dict]:
    """
    Measure the node for every (rate, persons) with every output subscribed.

    One node serves all rows in turn: each row's persons have ids of their own, walk
    WARMUP_S s before ``seconds`` s are measured, and have expired before the next row.
    ``checkout``: run the node of that source tree instead (``NodeProcess``).
    """
    recorder = Recorder(domain_id)
    node, rows = None, []
    try:
        node = recorder.start(parameters or {}, domain_id, env, log, checkout)
        first_id = 1
        for rate in rates:
            for count in persons:
                crowd = Crowd(clips, count, first_id=first_id)
                first_id += count
                row = _row(recorder, node, crowd, rate, seconds)
                rows.append(row)
                log(f'node {rate:g} Hz, {count} persons: ' + ', '.join(
                    f'{k} {v}' for k, v in row.items()
                    if k not in ('diagnostics_last', 'input_rejects', 'output_messages_per_s')))
                if on_row:
                    on_row(row)
                if not node.alive():
                    raise RuntimeError(f'the node exited:\n{node.output()[-4000:]}')
    finally:
        recorder.close()
        if node is not None:
            node.stop()
    return rows


def _row(recorder: Recorder, node: NodeProcess, crowd: Crowd, rate: float,
         seconds: float) -> Dict:
    listener = recorder.listener
    template = K4aBytes(crowd.persons)
    warm = int(round(WARMUP_S * rate))
    total = warm + int(round(seconds * rate))
    sent = set()
    mark = {}

    def batches():
        start_ns = time.time_ns()
        for i in range(total):
            stamp = start_ns + int(round(i * 1e9 / rate))
            if i == warm:
                mark.update(cpu=proc.CpuMeter(node.pid), wall=time.monotonic(), from_ns=stamp,
                            diagnostics=len(recorder.diagnostics),
                            counts=dict(listener.counts))
            sent.add(stamp)
            yield [template.message(stamp, crowd.frame(i / rate))]
    listener.publish_paced(batches(), rate)
    wall = time.monotonic() - mark['wall']
    cpu = mark['cpu'].read()
    memory = proc.tree_rss_mb(node.pid)
    counts = dict(listener.counts)
    diagnostics_end = len(recorder.diagnostics)
    listener.spin_for(SETTLE_S)
    measured = [c for c in recorder.clouds if c[0] >= mark['from_ns'] and c[0] in sent]
    inputs = sum(1 for stamp in sent if stamp >= mark['from_ns'])
    span = inputs / rate  # s of input measured: rates per second of input
    row = {'rate_hz': rate, 'persons': crowd.persons, 'seconds': seconds,
           'inputs_published': inputs, 'forecast_messages': len(measured),
           'forecasts_per_s': round(len(measured) / span, 2),
           'inputs_forecast_share': round(len(measured) / max(inputs, 1), 4),
           'person_forecasts_per_s': round(sum(c[3] for c in measured) / POINTS_PER_PERSON
                                           / span, 2),
           'output_messages_per_s': {
               name: round((counts[name] - mark['counts'][name]) / span, 2)
               for name in counts},
           'publish_seconds': round(wall, 3),
           **_latencies(measured),
           'node_cpu_percent': cpu,
           **{f'node_{k}': v for k, v in memory.items()}}
    row.update(_diagnostics_figures(recorder.diagnostics, mark['diagnostics'],
                                    diagnostics_end))
    return row


def _diagnostics_figures(diagnostics: Sequence[tuple], start: int, end: int) -> Dict:
    """
    Read the node's own figures over a row from its diagnostics ``start`` to ``end``.

    Counters count from the last report before the row to the first after its input
    stopped (it includes every input); rates, ages and states from those during it.
    """
    during = diagnostics[start:end]
    after = diagnostics[end] if end < len(diagnostics) else (during[-1] if during else None)
    if after is None:
        return {SKIPPED: None, RESTARTS: None,
                'forecast_age_median_ms': None, 'forecast_age_p99_ms': None}
    first = diagnostics[start - 1][3] if start > 0 else {}
    last = after[3]
    inside = during or [after]
    counters = [k for k in last if k not in NOT_COUNTERS
                and not k.endswith(('_hz', '_per_s', '_ms'))]
    tracked = [v for d in inside if (v := _number(d[3], TRACKED)) is not None]
    return {SKIPPED: _delta(first, last, SKIPPED), RESTARTS: _delta(first, last, RESTARTS),
            **_ages(inside),
            'tracked_persons_max': int(max(tracked)) if tracked else None,
            'node_input_rate_hz': round(float(np.nanmedian(
                [_number(d[3], 'input_rate_hz') or np.nan for d in inside])), 1),
            'diagnostics_warned': any(d[1] > 0 for d in inside),
            'diagnostics_last': {'level': inside[-1][1], 'message': inside[-1][2],
                                 'values': inside[-1][3]},
            'input_rejects': {k: n for k in counters if (n := _delta(first, last, k))}}


# --------------------------------------------------------------------------- soak

def soak(crowd: Crowd, seconds: float, rate: float, domain_id: int,
         sample_every: float = 10.0, parameters: Optional[Dict] = None,
         env: Optional[Dict] = None, log=print) -> Dict:
    """
    Run the node on ``crowd`` (churning ids) for ``seconds`` s; a sample every ``sample_every``.

    Each sample covers the time since the previous one: node RSS (with its inference
    process), CPU, forecasts per second and their latency, and from the node's
    diagnostics the forecast age, skipped forecasts, inference restarts, and the most
    persons tracked against the most present. Present at a diagnostics report: the ids
    published within the node's track_timeout (+ PRESENT_SLACK_S) before its stamp; a
    tracked person beyond them is a phantom.
    """
    recorder = Recorder(domain_id)
    listener = recorder.listener
    node = None
    try:
        node = recorder.start(dict(parameters or {}), domain_id, env, log)
        track_timeout = float(listener.get_parameters('track_timeout')[0])
        template = K4aBytes(crowd.persons)
        first_seen: Dict[int, int] = {}
        last_seen: Dict[int, int] = {}
        samples: List[Dict] = []
        window_ns = int((track_timeout + PRESENT_SLACK_S) * 1e9)
        state = {'clouds': 0, 'diagnostics': 0, 'cpu': proc.CpuMeter(node.pid),
                 'since': time.monotonic(), 'start': time.monotonic()}

        def present(stamp_ns: int) -> int:
            return sum(1 for person, first in first_seen.items()
                       if first <= stamp_ns and last_seen[person] >= stamp_ns - window_ns)

        def sample(t: float) -> None:
            now = time.monotonic()
            clouds = recorder.clouds[state['clouds']:]
            diagnostics = recorder.diagnostics[state['diagnostics']:]
            state['clouds'] += len(clouds)
            state['diagnostics'] += len(diagnostics)
            entry = {'t_s': round(t, 1), **proc.tree_rss_mb(node.pid),
                     'cpu_percent': state['cpu'].read(),
                     'forecasts_per_s': round(len(clouds) / max(now - state['since'], 1e-9), 2)}
            state['since'] = now
            latency = _latencies(clouds).get('latency_to_receipt')
            entry['latency_median_ms'] = latency['median_ms'] if latency else None
            entry['latency_p99_ms'] = latency['p99_ms'] if latency else None
            entry.update(_ages(diagnostics))
            tracked = [(int(v), present(d[0])) for d in diagnostics
                       if (v := _number(d[3], TRACKED)) is not None]
            entry['tracked_persons_max'] = max((a for a, _ in tracked), default=None)
            entry['present_persons_max'] = max((b for _, b in tracked), default=None)
            entry['phantom_persons_max'] = max((a - b for a, b in tracked), default=None)
            last = recorder.diagnostics[-1][3] if recorder.diagnostics else {}
            entry[RESTARTS] = int(_number(last, RESTARTS)) if RESTARTS in last else None
            entry[SKIPPED] = int(_number(last, SKIPPED)) if SKIPPED in last else None
            entry['diagnostics_level_max'] = max((d[1] for d in diagnostics), default=None)
            entry['ids_so_far'] = len(first_seen)
            samples.append(entry)
            log(f'soak {entry["t_s"]:g} s: ' + ', '.join(
                f'{k} {v}' for k, v in entry.items() if k != 't_s'))

        total = int(round(seconds * rate))

        def batches():
            start_ns = time.time_ns()
            next_sample = sample_every
            for i in range(total):
                t = i / rate
                if t >= next_sample:
                    sample(t)
                    next_sample += sample_every
                stamp = start_ns + int(round(i * 1e9 / rate))
                frame = crowd.frame(t)
                for person in frame:
                    first_seen.setdefault(person, stamp)
                    last_seen[person] = stamp
                yield [template.message(stamp, frame)]
            sample(total / rate)
        listener.publish_paced(batches(), rate)
        listener.spin_for(SETTLE_S)
        return {'config': {'persons': crowd.persons, 'seconds': seconds, 'rate_hz': rate,
                           'churn_every_s': crowd.churn_every, 'sample_every_s': sample_every,
                           'track_timeout_s': track_timeout,
                           'present_slack_s': PRESENT_SLACK_S,
                           'parameters': dict(BASE_PARAMETERS, **(parameters or {}))},
                'ids_published': len(first_seen), 'inputs_published': total,
                'clouds_received': len(recorder.clouds),
                'latency_to_receipt': _latencies(recorder.clouds).get('latency_to_receipt'),
                'samples': samples, 'node_alive_at_end': node.alive()}
    finally:
        recorder.close()
        if node is not None:
            node.stop()
