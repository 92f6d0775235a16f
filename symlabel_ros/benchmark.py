# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``symlabel_bench``: latency, throughput and memory of the forecaster, beside its accuracy.

Three sections, each optional (``--sections``):

- ``predictor``: milliseconds per ``Predictor.forecast`` call (median, p99) for 1, 4
  and 8 persons at horizons 1 s and 4 s after warm-up, for the bundled model and a
  paper-sized network (random weights), on the shipped numpy engine with its compiled
  GRU loops ('after'), the same engine with the loops in numpy ('numpy'), the torch
  engine ('torch') and ``reference_forecast``, the eager path the optimisation started
  from ('before');
  model load time, parameters, peak memory.
- ``node``: the real node as a process fed real CMU walking motion as k4a markers at
  50 Hz: latency from an input's time (its stamp: its tick on a steady 50 Hz wall
  clock, at or just before its publication) to the publication of the forecast of that
  input (the forecast's DDS source timestamp), forecasts per second, skipped inputs
  from /diagnostics, CPU use and memory of the node process.
- ``accuracy``: the evaluation protocol of ``symlabel_eval`` (MPJPE at 80-1000 ms,
  world and local) through the optimised Predictor and through the reference path,
  so that a speed-up never hides a loss.

Results go to a JSON file and a markdown page (default ``bench_output/benchmark.*``;
``make bench`` writes the tracked ``results/benchmark.*``). Only
the node section talks ROS; it imports rclpy when it runs, so the rest of the module
stays ROS-free.
"""

import argparse
import dataclasses
import json
import os
from pathlib import Path
import platform
import resource
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Optional, Sequence, Set

import numpy as np
from threadpoolctl import threadpool_limits
import torch

from symlabel_ros import dataset, evaluation
from symlabel_ros.labels import LabelScheme
from symlabel_ros.network import NetConfig, SymLabelNet
from symlabel_ros.predictor import BUNDLED_MODEL, Predictor, save_model
from symlabel_ros.progress import Progress
from symlabel_ros.resample import RATE_HZ

DEFAULT_DATA = Path(__file__).resolve().parents[2] / 'shared' / 'data' / 'cmu_mocap'
# Not results/: that is the tracked report, which make bench rewrites on purpose.
OUTPUT = Path('bench_output')
SECTIONS = ('predictor', 'guard', 'node', 'accuracy')
PAPER_SIZES = {'tcn_channels': 256, 'forecaster_hidden': 512,
               'label_encoder_hidden': 256, 'pose_encoder_hidden': 512}
# A half-width network (random weights): what a smaller model would gain.
SMALL_SIZES = {'tcn_channels': 32, 'forecaster_hidden': 64,
               'label_encoder_hidden': 32, 'pose_encoder_hidden': 128}
TARGETS_MS = {1: 5.0, 4: 10.0}  # predictor p99 targets at horizon 1 s (the issue)
NODE_P99_TARGET_MS = 20.0
NODE_RSS_TARGET_MB = 600.0
NODE_START_TIMEOUT = 90.0
NODE_WARMUP_S = 3.0  # 1 s fills the history, the rest warms the forecasts up
PERSON_SPACING_M = 1.5


# --------------------------------------------------------------------------- 'before'

def reference_forecast(net: SymLabelNet, poses: torch.Tensor, future: int, warmup: int):
    """
    Forecast as the network did before the speed-up: eager, one ``nn.GRU`` call a step.

    The 'before' reference point of the benchmark and the reference of the tests that
    check the optimised ``SymLabelNet.forecast`` computes the same function. Returns
    what ``SymLabelNet.forecast`` returns.
    """
    with torch.inference_mode():
        num_labels = net.cfg.num_labels
        observed_logits = net.labeler(poses)
        past = torch.nn.functional.one_hot(observed_logits.argmax(-1), num_labels).float()
        fc = net.forecaster
        state = fc.encode(poses, past)
        prev, steps = past[:, -1:], []
        for _ in range(future):
            out, state = fc.decoder(prev, state)
            step = fc.head(out)
            steps.append(step)
            prev = torch.nn.functional.one_hot(step.argmax(-1), num_labels).to(step.dtype)
        future_logits = torch.cat(steps, 1)
        labels = torch.cat([past, net.onehot(future_logits.argmax(-1))], 1)
        gen = net.generator
        t = poses.shape[1]
        state = gen.initial_state(poses, labels)
        outputs = []
        if warmup > 0:
            prev = poses[:, t - warmup - 1:t - 1]
            before = poses[:, t - warmup - 2:t - warmup - 1] if t - warmup >= 2 else None
            out, state = gen.cell(gen._inputs(prev, before, labels[:, t - warmup:t]), state)
            outputs.append(prev + gen.head(out))
        before, prev = poses[:, t - 2:t - 1], poses[:, t - 1:t]
        for k in range(future):
            out, state = gen.cell(gen._inputs(prev, before, labels[:, t + k:t + k + 1]),
                                  state)
            before, prev = prev, prev + gen.head(out)
            outputs.append(prev)
        return torch.cat(outputs, 1)[:, warmup:], observed_logits, future_logits


class ReferenceNet:
    """A network whose ``forecast`` is ``reference_forecast`` (same weights)."""

    def __init__(self, net: SymLabelNet):
        self.net = net
        self.cfg = net.cfg

    def forecast(self, poses, future: int, warmup: int):
        return reference_forecast(self.net, poses, future, warmup)


def reference_predictor(predictor: Predictor) -> Predictor:
    """Return a Predictor of the same model that forecasts on the reference path."""
    reference = torch_predictor(predictor)
    reference.net = ReferenceNet(predictor.net)
    return reference


def numpy_loops_predictor(predictor: Predictor) -> Predictor:
    """Return a Predictor of the same model on the numpy engine, its loops in numpy."""
    return Predictor(predictor.net, predictor.meta, predictor.device, compiled_loops=False)


def torch_predictor(predictor: Predictor) -> Predictor:
    """Return a Predictor of the same model on the torch engine (SymLabelNet.forecast)."""
    return Predictor(predictor.net, predictor.meta, predictor.device, engine='torch')


# --------------------------------------------------------------------------- helpers

def _percentiles(values_ms: Sequence[float]) -> Dict[str, float]:
    values = np.asarray(values_ms, dtype=float)
    return {'median_ms': round(float(np.median(values)), 3),
            'p99_ms': round(float(np.percentile(values, 99)), 3),
            'mean_ms': round(float(values.mean()), 3),
            'max_ms': round(float(values.max()), 3),
            'n': int(len(values))}


def _rss_mb(pid='self') -> Dict[str, float]:
    """Resident and peak resident memory of a process (MB) from /proc."""
    out = {}
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            key, _, value = line.partition(':')
            if key in ('VmRSS', 'VmHWM'):
                out['rss_mb' if key == 'VmRSS' else 'peak_rss_mb'] = \
                    round(int(value.split()[0]) / 1024.0, 1)
    except OSError:
        pass
    return out


def _children(pid) -> List[int]:
    """Child processes of a process (the node's inference process)."""
    try:
        return [int(c) for task in Path(f'/proc/{pid}/task').iterdir()
                for c in (task / 'children').read_text().split()]
    except OSError:
        return []


def _tree_rss_mb(pid) -> Dict[str, float]:
    """Memory of a process and of its children, summed (MB)."""
    parts = [_rss_mb(p) for p in [pid] + _children(pid)]
    return {key: round(sum(part.get(key, 0.0) for part in parts), 1)
            for key in ('rss_mb', 'peak_rss_mb')}


def _cpu_seconds(pid) -> Optional[float]:
    """User + system CPU seconds so far of a process and its children (/proc/<pid>/stat)."""
    total = 0.0
    for process in [pid] + _children(pid):
        try:
            fields = Path(f'/proc/{process}/stat').read_text().rsplit(')', 1)[1].split()
        except OSError:
            if process == pid:
                return None
            continue
        total += (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
    return total


def machine() -> Dict:
    """Describe the machine the figures were measured on."""
    try:
        load = [float(x) for x in Path('/proc/loadavg').read_text().split()[:3]]
    except OSError:
        load = []
    model = platform.processor()
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                model = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    return {'cpus': os.cpu_count(), 'cpu': model, 'load_average_1_5_15': load,
            'torch': torch.__version__, 'python': platform.python_version(),
            'time_utc': time.strftime('%Y-%m-%d %H:%M:%S', time.gmtime())}


def walking_motion(data, frames: int, persons: int) -> np.ndarray:
    """
    Real CMU test walking, looped to ``frames`` 50 Hz frames, for ``persons`` persons.

    Person i starts at another clip (or frame) and walks PERSON_SPACING_M * i to the
    side; each loop continues where the last one ended. Returns [persons, frames, 17, 3].
    """
    clips = [s.joints for s in dataset.load_cmu(data, 'test') if s.action == 'walking']
    if not clips:
        raise ValueError(f'no walking clips in the test split of {data}')
    out = []
    for i in range(persons):
        clip = clips[i % len(clips)]
        clip = clip[(37 * (i // len(clips))) % max(len(clip) - 60, 1):]
        step = clip[-1, 0] - clip[0, 0]
        step[2] = 0.0
        parts, shift, total = [], np.zeros(3), 0
        while total < frames:
            parts.append(clip + shift)
            total += len(clip)
            shift = shift + step
        out.append(np.concatenate(parts)[:frames] + [0.0, PERSON_SPACING_M * i, 0.0])
    return np.stack(out)


# --------------------------------------------------------------------------- predictor

def _random_predictor(template: Optional[Predictor], sizes: Dict, seed: int = 0):
    """Make a Predictor of random weights (f_G's head too) and load it from a file."""
    scheme = template.label_scheme if template else LabelScheme.create('kinematic')
    torch.manual_seed(seed)
    net = SymLabelNet(NetConfig(num_labels=len(scheme.label_names), **sizes))
    torch.nn.init.normal_(net.generator.head.weight, std=0.01)
    history = template.history_frames if template else 50
    warmup = template.default_warmup if template else 24
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / 'random.pt'
        save_model(path, net, scheme, history, warmup, {'note': 'random weights'})
        return _timed_load(path)


def _timed_load(path):
    start = time.perf_counter()
    predictor = Predictor.load(str(path))
    return predictor, (time.perf_counter() - start) * 1000.0


def benchmark_models(names: Sequence[str], model_path=None) -> Dict[str, Dict]:
    """Load the models to benchmark: the bundled (or given) one and the paper-sized one."""
    models = {}
    path = Path(model_path) if model_path else BUNDLED_MODEL
    trained = None
    if path.is_file():
        trained, load_ms = _timed_load(path)
        _, load_again_ms = _timed_load(path)
        models_default = {'predictor': trained, 'weights': str(path),
                          'load_ms': round(load_ms, 1), 'load_again_ms': round(load_again_ms, 1)}
    else:
        predictor, load_ms = _random_predictor(None, {})
        models_default = {'predictor': predictor, 'load_ms': round(load_ms, 1),
                          'weights': f'random ({path} not found)'}
    for name in names:
        if name == 'default':
            models['default'] = models_default
        elif name in ('paper', 'small'):
            sizes = PAPER_SIZES if name == 'paper' else SMALL_SIZES
            predictor, load_ms = _random_predictor(trained, sizes)
            models[name] = {'predictor': predictor, 'weights': f'random ({name} sizes)',
                            'load_ms': round(load_ms, 1)}
        else:
            raise ValueError(f'unknown model {name!r}: default, paper or small')
    for entry in models.values():
        net = entry['predictor'].net
        entry['config'] = net.cfg.to_dict()
        entry['compiled_loops'] = entry['predictor'].compiled_loops
        entry['parameters'] = int(sum(p.numel() for p in net.parameters()))
        entry['parameter_mb'] = round(sum(p.numel() * p.element_size()
                                          for p in net.parameters()) / 2 ** 20, 2)
    return models


def time_forecasts(methods: Dict[str, object], history: np.ndarray, horizon_frames: int,
                   repeats: Dict[str, int], warmup_runs: int = 5,
                   max_seconds: float = 20.0) -> Dict[str, List[float]]:
    """
    Wall milliseconds of forecast calls of each method, interleaved call by call.

    Interleaving puts the methods under the same conditions on a shared machine. Each
    method runs ``warmup_runs`` untimed calls first and ``repeats[name]`` timed ones,
    fewer (at least 10) once ``max_seconds`` have passed.
    """
    for method in methods.values():
        for _ in range(warmup_runs):
            method.forecast(history, horizon_frames)
    times = {name: [] for name in methods}
    deadline = time.perf_counter() + max_seconds
    for i in range(max(repeats.values())):
        for name, method in methods.items():
            if i >= repeats[name] or (time.perf_counter() > deadline and i >= 10):
                continue
            start = time.perf_counter()
            method.forecast(history, horizon_frames)
            times[name].append((time.perf_counter() - start) * 1000.0)
        if time.perf_counter() > deadline and i >= 10:
            break
    return times


def predictor_section(models: Dict[str, Dict], motion: np.ndarray, persons: Sequence[int],
                      horizons_s: Sequence[float], threads: Sequence[int], repeats: int,
                      reference_repeats: int, max_seconds: float, log) -> Dict:
    """
    Time every (model, path, threads, persons, horizon); the 'before' path too.

    Every thread count is timed for the default model, the first one for the others.
    """
    rows = []
    initial_threads = torch.get_num_threads()
    cases = len(persons) * len(horizons_s) * sum(
        len(threads) if name == 'default' else 1 for name in models)
    progress, done = Progress(cases, 'predictor section', 'cases'), 0
    for model_name, entry in models.items():
        predictor = entry['predictor']
        t = predictor.history_frames
        paths = {'after': predictor, 'numpy': numpy_loops_predictor(predictor),
                 'torch': torch_predictor(predictor), 'before': reference_predictor(predictor)}
        for n_threads in (threads if model_name == 'default' else threads[:1]):
            set_threads(n_threads)
            for count in persons:
                history = motion[:count, :t]
                for horizon in horizons_s:
                    frames = int(round(horizon * RATE_HZ))
                    times = time_forecasts(paths, history, frames,
                                           {'after': repeats, 'numpy': repeats,
                                            'torch': reference_repeats,
                                            'before': reference_repeats},
                                           max_seconds=max_seconds)
                    for path_name, values in times.items():
                        row = {'model': model_name, 'path': path_name, 'threads': n_threads,
                               'persons': count, 'horizon_s': horizon, **_percentiles(values)}
                        rows.append(row)
                        log(f'predictor {model_name} {path_name} threads={n_threads} '
                            f'persons={count} horizon={horizon:g}s: median '
                            f'{row["median_ms"]:.2f} ms, p99 {row["p99_ms"]:.2f} ms')
                    done += 1
                    log(progress.line(done))
    set_threads(initial_threads)
    # Same function: the largest pose difference between the paths on these histories.
    differences = {}
    for model_name, entry in models.items():
        predictor = entry['predictor']
        history = motion[:max(persons), :predictor.history_frames]
        frames = int(round(max(horizons_s) * RATE_HZ))
        after = predictor.forecast(history, frames)
        before = reference_predictor(predictor).forecast(history, frames)
        differences[model_name] = {
            'max_abs_pose_difference_m': float(np.abs(after.poses - before.poses).max()),
            'labels_equal': bool(np.array_equal(after.labels, before.labels))}
    memory = _rss_mb()
    memory['max_rss_mb'] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    return {'rows': rows, 'same_function': differences, 'memory': memory,
            'models': {name: {k: v for k, v in entry.items() if k != 'predictor'}
                       for name, entry in models.items()}}


def set_threads(count: int):
    """CPU threads of torch and of numpy's BLAS."""
    torch.set_num_threads(count)
    threadpool_limits(count, user_api='blas')


def _find(rows, **keys):
    for row in rows:
        if all(row.get(k) == v for k, v in keys.items()):
            return row
    return None


# --------------------------------------------------------------------------- node

def _node_command(parameters: Dict, topic: str) -> List[str]:
    command = [sys.executable, '-m', 'symlabel_ros.ros.node', '--ros-args']
    for name, value in parameters.items():
        command += ['-p', f'{name}:={value}']
    return command + ['-r', f'skeletons:={topic}']


def node_run(motion: np.ndarray, persons: int, seconds: float, domain_id: int,
             parameters: Optional[Dict] = None, env: Optional[Dict] = None, log=print) -> Dict:
    """
    Feed the node ``persons`` walking persons at 50 Hz for ``seconds`` s and measure it.

    The node runs as its own process on DDS domain ``domain_id`` (this host only).
    """
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data, QoSProfile
    from sensor_msgs.msg import PointCloud2
    from visualization_msgs.msg import MarkerArray

    from symlabel_ros.ros import messages

    topic = '/symlabel_bench/skeletons'
    process_env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1',
                       ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', **(env or {}))
    parameters = dict({'input_format': 'k4a_markers'}, **(parameters or {}))
    log_file = tempfile.NamedTemporaryFile('w+', suffix='.log', delete=False)
    process = subprocess.Popen(_node_command(parameters, topic), env=process_env,
                               stdout=log_file, stderr=subprocess.STDOUT)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node('symlabel_bench', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    sent: Set[int] = set()  # the stamps published: latency counts from them
    clouds, diagnostics = [], []

    def on_cloud(msg, info):
        stamp_ns = msg.header.stamp.sec * 1000000000 + msg.header.stamp.nanosec
        clouds.append((stamp_ns, info['source_timestamp'], info['received_timestamp'],
                       time.time_ns(), msg.width))

    def on_diagnostics(msg):
        for status in msg.status:
            if status.name.endswith('forecaster'):
                level = ord(status.level) if isinstance(status.level, bytes) \
                    else int(status.level)
                diagnostics.append((time.monotonic(), level, status.message,
                                    {kv.key: kv.value for kv in status.values}))

    node.create_subscription(PointCloud2, '/symlabel/forecast/points', on_cloud,
                             QoSProfile(depth=100))
    node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics,
                             QoSProfile(depth=100))
    publisher = node.create_publisher(MarkerArray, topic, qos_profile_sensor_data)
    result = {'persons': persons, 'seconds': seconds, 'rate_hz': RATE_HZ,
              'parameters': parameters}
    try:
        deadline = time.monotonic() + NODE_START_TIMEOUT
        while not (publisher.get_subscription_count() > 0
                   and node.count_publishers('/symlabel/forecast/points') > 0):
            if process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError('the node did not come up:\n'
                                   + Path(log_file.name).read_text()[-3000:])
            executor.spin_once(timeout_sec=0.05)
        warm = int(NODE_WARMUP_S * RATE_HZ)
        total = warm + int(round(seconds * RATE_HZ))
        if motion.shape[1] < total or motion.shape[0] < persons:
            raise ValueError('not enough motion for the node run')
        header = messages.make_header('depth_camera_link', 0.0)
        msg = messages.k4a_markers(header, {b + 1: motion[b, 0] for b in range(persons)})
        points = [m.pose.position for m in msg.markers]
        k4a = motion[:persons, :total][:, :, messages.K4A_FROM_CANONICAL]  # [P, F, 32, 3]
        # Inputs are stamped with their tick on a steady 50 Hz clock, as a camera driver
        # stamps its frames; each is published at or just after its tick, and latency
        # counts from the tick (so it includes any lateness of this publisher).
        start, start_ns = time.perf_counter(), time.time_ns()
        cpu_start = wall_start = measure_from_ns = None
        for i in range(total):
            if i == warm:
                cpu_start, wall_start = _cpu_seconds(process.pid), time.perf_counter()
                diag_start = len(diagnostics)
            tick = start + i / RATE_HZ
            while True:
                left = tick - time.perf_counter()
                if left <= 0:
                    break
                executor.spin_once(timeout_sec=left)
            for point, (x, y, z) in zip(points, k4a[:, i].reshape(-1, 3).tolist()):
                point.x, point.y, point.z = x, y, z
            stamp_ns = start_ns + i * 1000000000 // int(RATE_HZ)
            header.stamp.sec, header.stamp.nanosec = divmod(stamp_ns, 1000000000)
            publisher.publish(msg)
            sent.add(stamp_ns)
            if i == warm:
                measure_from_ns = stamp_ns
        wall = time.perf_counter() - wall_start
        cpu_end = _cpu_seconds(process.pid)
        memory = _tree_rss_mb(process.pid)
        diag_end = len(diagnostics)
        settle = time.monotonic() + 2.5  # late forecasts and the next diagnostics
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        result.update(_node_figures(sent, clouds, diagnostics[:diag_end + 1], diag_start,
                                    measure_from_ns, wall))
        if cpu_start is not None and cpu_end is not None:
            result['node_cpu_percent'] = round(100.0 * (cpu_end - cpu_start) / wall, 1)
        result.update({f'node_{k}': v for k, v in memory.items()})
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            try:
                process.wait(15.0)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        log_file.close()
        os.unlink(log_file.name)
    log(f'node persons={persons}: ' + ', '.join(
        f'{k} {v}' for k, v in result.items() if k not in ('parameters', 'diagnostics')))
    return result


def _node_figures(sent, clouds, diagnostics, diag_start, measure_from_ns, wall):
    """
    Latency, rates and drops of the measured part of a node run.

    ``diagnostics`` ends with the first report after the input stopped, whose
    counters include every input; ``diag_start`` is the first one of the measurement.
    """
    measured = [c for c in clouds if c[0] >= measure_from_ns and c[0] in sent]
    published = [(source - stamp) / 1e6 for stamp, source, _, _, _ in measured if source > 0]
    received = [(arrival - stamp) / 1e6 for stamp, _, _, arrival, _ in measured]
    inputs = sum(1 for stamp in sent if stamp >= measure_from_ns)
    out = {'inputs_published': inputs,
           'forecast_messages': len(measured),
           'forecasts_per_s': round(len(measured) / wall, 2),
           'person_forecasts_per_s': round(
               # 17 joints of the current pose and of 50 forecast frames (1 s) a person
               sum(width for *_, width in measured) / (17 * 51) / wall, 2),
           'inputs_forecast_share': round(len(measured) / max(inputs, 1), 4)}
    if published:
        out['latency_to_publication'] = _percentiles(published)
    if received:
        out['latency_to_receipt'] = _percentiles(received)
    during = diagnostics[diag_start:]
    if diagnostics and during:
        first = diagnostics[diag_start - 1][3] if diag_start > 0 else {}
        last = during[-1][3]

        def delta(key):
            try:
                return int(last.get(key, 0)) - int(first.get(key, 0))
            except ValueError:
                return None
        skipped = delta('skipped_forecasts')
        out['skipped_forecasts'] = skipped
        inside = during[:-1] or during
        rates = [float(d[3].get('input_rate_hz', 'nan')) for d in inside]
        out['node_input_rate_hz'] = round(float(np.nanmedian(rates)), 1)
        out['diagnostics_last'] = {'level': inside[-1][1], 'message': inside[-1][2],
                                   'values': inside[-1][3]}
        out['diagnostics_warned'] = any(level > 0 for _, level, _, _ in inside)
        counters = [k for k in last if k not in (
            'input_rate_hz', 'forecasts_per_s', 'inference_latency_median_ms',
            'inference_latency_p99_ms', 'tracked_persons', 'skipped_forecasts')]
        out['input_rejects'] = {k: delta(k) for k in counters if delta(k)}
    return out


# --------------------------------------------------------------------------- accuracy

def guard_section(motion: np.ndarray, persons: Sequence[int], repeats: int) -> Dict:
    """
    Milliseconds the guard's assessment adds per forecast cloud (``collision.assess``).

    Real walking as the forecaster publishes it (the current pose and 1 s of frames per
    person), against 10 robot parts (5 spheres and 5 capsules) 1-2 m from the people.
    """
    from symlabel_ros.collision import assess, GuardLimits, RobotGeometry
    rng = np.random.default_rng(0)
    spheres = np.concatenate([rng.uniform(-1, 1, (5, 3)) + [1.5, 0, 1], np.full((5, 1), 0.1)],
                             1)
    ends = rng.uniform(-1, 1, (5, 6)) + [1.5, 0, 1, 1.5, 0, 1]
    robot = RobotGeometry.from_flat(spheres.ravel(), np.concatenate(
        [ends, np.full((5, 1), 0.05)], 1).ravel())
    limits, times = GuardLimits(), np.arange(51) / RATE_HZ
    rows = []
    for count in persons:
        poses = motion[:count, :51]                          # [P, 51, 17, 3]
        points = poses.reshape(-1, 3)
        persons_of = np.repeat(np.arange(count), 51 * 17)
        args = (points, np.tile(np.repeat(times, 17), count), persons_of,
                np.tile(np.arange(17), count * 51), robot, limits)
        for _ in range(5):
            assess(*args)
        elapsed = []
        for _ in range(repeats):
            start = time.perf_counter()
            assess(*args)
            elapsed.append((time.perf_counter() - start) * 1000.0)
        rows.append({'persons': count, 'robot_parts': robot.parts, **_percentiles(elapsed)})
    return {'rows': rows}


def accuracy_section(data, model_path=None, stride: Optional[int] = None,
                     eval_json=None, log=print) -> Dict:
    """Run the default evaluation protocol through the optimised and reference paths."""
    if eval_json:
        report = json.loads(Path(eval_json).read_text())
        return {'source': str(eval_json), 'report': _accuracy_summary(report)}
    protocol = evaluation.PROTOCOLS['strided']
    if stride:
        protocol = dataclasses.replace(protocol, stride=stride)
    methods, skipped = evaluation.build_methods(evaluation.ALL_METHODS, model_path)
    model = methods.get(evaluation.MODEL_METHOD)
    if model is not None:
        methods['symlabel (before: eager reference)'] = reference_predictor(model)
    sequences = dataset.load_cmu(data, 'test')
    result = evaluation.evaluate(sequences, protocol, methods, skipped=skipped)
    summary = _accuracy_summary(result.report)
    if model is not None:
        after = result.predictions[evaluation.MODEL_METHOD]
        before = result.predictions['symlabel (before: eager reference)']
        summary['max_abs_pose_difference_m'] = float(np.abs(after - before).max())
    log(f'accuracy: {len(result.test_set.windows)} windows, protocol {protocol.name}')
    return {'source': 'evaluated now (symlabel_ros.evaluation, protocol '
                      f'{protocol.name}, stride {protocol.stride})', 'report': summary}


def _accuracy_summary(report: Dict) -> Dict:
    return {'protocol': report.get('protocol'), 'windows': report.get('windows'),
            'horizons_ms': report.get('horizons_ms'),
            'methods': {name: {'world': entry['world'], 'local': entry['local']}
                        for name, entry in report.get('methods', {}).items()},
            'skipped': report.get('skipped', {})}


# --------------------------------------------------------------------------- report

def _cell(row, key='p99_ms'):
    return '-' if row is None else f'{row["median_ms"]:.2f} / {row[key]:.2f}'


def markdown(results: Dict) -> str:
    """Render the results as markdown tables."""
    m = results['machine']
    out = ['# symlabel_bench', '',
           f'Measured {m["time_utc"]} UTC on {m["cpus"]} CPUs ({m["cpu"]}), torch '
           f'{m["torch"]}, load average {m["load_average_1_5_15"]} at the end.', '']
    if results.get('note'):
        out += [results['note'], '']
    section = results.get('predictor')
    if section:
        rows = section['rows']
        out += ['## Predictor: milliseconds per forecast, median / p99', '',
                "'after': the shipped path, the numpy engine (`inference.NumpyNet`) with "
                "its GRU loops compiled (`gru_loops.c`); 'numpy': the same engine with "
                'the loops in numpy (the shipped path before the compiled loops); '
                "'torch': `SymLabelNet.forecast` (torch.gru_cell loops, the engine of "
                "GPUs and of training's validation); 'before': "
                '`benchmark.reference_forecast`, the eager path it all started from (same '
                'weights, one `nn.GRU` call per step). Wall time of `Predictor.forecast` '
                '(model frame in and out included) after warm-up; the paths are timed '
                'call by call in turn, so that all see the same machine. Threads: of '
                "torch and of numpy's BLAS.", '']
        keys = sorted({(r['model'], r['threads']) for r in rows},
                      key=lambda k: (k[0] != 'default', k[1]))
        persons = sorted({r['persons'] for r in rows})
        horizons = sorted({r['horizon_s'] for r in rows})
        heads = [f'{p} person{"s" if p > 1 else ""}, {h:g} s' for h in horizons
                 for p in persons]
        out += ['| model | threads | path | ' + ' | '.join(heads) + ' |',
                '|---|---:|---|' + '---:|' * len(heads)]
        for model, n_threads in keys:
            for path in ('before', 'torch', 'numpy', 'after'):
                cells = [_cell(_find(rows, model=model, threads=n_threads, path=path,
                                     persons=p, horizon_s=h)) for h in horizons for p in persons]
                out.append(f'| {model} | {n_threads} | {path} | ' + ' | '.join(cells) + ' |')
            ratios = []
            for h in horizons:
                for p in persons:
                    a = _find(rows, model=model, threads=n_threads, path='after', persons=p,
                              horizon_s=h)
                    b = _find(rows, model=model, threads=n_threads, path='before', persons=p,
                              horizon_s=h)
                    ratios.append('-' if not (a and b) else
                                  f'{b["median_ms"] / a["median_ms"]:.1f}x / '
                                  f'{b["p99_ms"] / a["p99_ms"]:.1f}x')
            out.append(f'| {model} | {n_threads} | speed-up | ' + ' | '.join(ratios) + ' |')
        out.append('')
        targets = []
        for count, target in TARGETS_MS.items():
            best = [r for r in rows if r['model'] == 'default' and r['path'] == 'after'
                    and r['persons'] == count and r['horizon_s'] == 1.0]
            if best:
                row = min(best, key=lambda r: r['p99_ms'])
                verdict = 'met' if row['p99_ms'] <= target else 'NOT met'
                targets.append(f'- {count} person{"s" if count > 1 else ""}, 1 s: p99 '
                               f'{row["p99_ms"]:.2f} ms at {row["threads"]} thread(s), '
                               f'target {target:g} ms: {verdict}')
        if targets:
            out += ['Targets (default model):', ''] + targets + ['']
        out += ['| model | weights | parameters | MB | load ms | config | compiled loops |',
                '|---|---|---:|---:|---:|---|---|']
        for name, entry in section['models'].items():
            cfg = entry['config']
            sizes = (f'TCN {cfg["tcn_channels"]}, f_F {cfg["forecaster_hidden"]}, e_L '
                     f'{cfg["label_encoder_hidden"]}, e_P {cfg["pose_encoder_hidden"]}')
            out.append(f'| {name} | {Path(entry["weights"]).name} | {entry["parameters"]:,} '
                       f'| {entry["parameter_mb"]} | {entry["load_ms"]} | {sizes} | '
                       f'{"yes" if entry.get("compiled_loops") else "no"} |')
        out.append('')
        same = ', '.join(f'{k}: max |after - before| {v["max_abs_pose_difference_m"]:.2e} m, '
                         f'labels {"equal" if v["labels_equal"] else "DIFFER"}'
                         for k, v in section['same_function'].items())
        mem = section['memory']
        out += [f'Same function: {same}.', '',
                f'Memory of the benchmark process after the predictor runs: RSS '
                f'{mem.get("rss_mb")} MB, peak {mem.get("max_rss_mb")} MB (torch, all '
                'models, CMU data).', '']
    node = results.get('node')
    if node:
        out += ['## Node end to end (k4a markers at 50 Hz, real CMU walking)', '',
                "Latency: from the input's stamp (its tick on a steady 50 Hz wall clock; it "
                'is published at or just after it) to the '
                'publication of its forecast on ~/forecast/points (DDS source timestamp); '
                'receipt: to its arrival here. Skipped: inputs the node left unforecast '
                'because newer input overtook them (its skipped_forecasts counter). Node CPU '
                'and memory include its inference process (engine process).', '',
                '| OMP threads | persons | s | inputs | forecasts/s | forecast share | skipped | '
                'latency median / p99 ms | receipt median / p99 ms | node CPU % | '
                'node RSS / peak MB | diagnostics |',
                '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|']
        for run in node['runs']:
            lat, rec = run.get('latency_to_publication'), run.get('latency_to_receipt')
            diag = run.get('diagnostics_last', {})
            out.append(
                f'| {run.get("omp_num_threads", "-")} | {run["persons"]} | {run["seconds"]:g} | '
                f'{run.get("inputs_published")} | '
                f'{run.get("forecasts_per_s")} | {run.get("inputs_forecast_share")} | '
                f'{run.get("skipped_forecasts")} | {_cell(lat)} | {_cell(rec)} | '
                f'{run.get("node_cpu_percent")} | {run.get("node_rss_mb")} / '
                f'{run.get("node_peak_rss_mb")} | {diag.get("message", "-")} |')
        out += ['', f'Targets: 4 persons with no input skipped and p99 under '
                f'{NODE_P99_TARGET_MS:g} ms; 8 persons degrade gracefully; node RSS under '
                f'{NODE_RSS_TARGET_MB:g} MB.', '']
    guard = results.get('guard')
    if guard:
        out += ['## Guard: milliseconds per forecast cloud (`collision.assess`)', '',
                'The current pose and 1 s of forecast frames per person against 10 robot '
                'parts (5 spheres, 5 capsules). Target: p99 at most 1 ms for 8 persons.', '',
                '| persons | robot parts | median | p99 |', '|---:|---:|---:|---:|']
        out += [f'| {r["persons"]} | {r["robot_parts"]} | {r["median_ms"]:.3f} | '
                f'{r["p99_ms"]:.3f} |' for r in guard['rows']]
        out.append('')
    accuracy = results.get('accuracy')
    if accuracy:
        report = accuracy['report']
        horizons = report['horizons_ms'] or []
        out += ['## Accuracy beside the speed (MPJPE mm, world / local)', '',
                f'Source: {accuracy["source"]}; {report["windows"]} windows.', '',
                '| method | ' + ' | '.join(f'{h} ms' for h in horizons) + ' |',
                '|---|' + '---:|' * len(horizons)]
        for name, entry in report['methods'].items():
            cells = [f'{w:.1f} / {loc:.1f}' for w, loc in zip(entry['world'], entry['local'])]
            out.append(f'| {name} | ' + ' | '.join(cells) + ' |')
        if 'max_abs_pose_difference_m' in report:
            out += ['', 'Largest pose difference between the optimised and the reference '
                    f'path over these windows: {report["max_abs_pose_difference_m"]:.2e} m.']
        if report.get('skipped'):
            out += ['', 'Skipped: ' + '; '.join(f'{k} ({v})'
                                                for k, v in report['skipped'].items())]
        out.append('')
    return '\n'.join(out)


# --------------------------------------------------------------------------- CLI

def _numbers(text: str, kind=int) -> List:
    return [kind(x) for x in text.split(',') if x.strip()]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='symlabel_bench', formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        description='Latency, throughput and memory of the forecaster and the node, '
                    'beside its accuracy.')
    parser.add_argument('--sections', default=','.join(SECTIONS),
                        help=f'comma-separated subset of {",".join(SECTIONS)}')
    parser.add_argument('--data', default=str(DEFAULT_DATA), help='CMU-Mocap folder')
    parser.add_argument('--model', default=None, help='model file; None: the bundled weights')
    parser.add_argument('--models', default='default,paper,small',
                        help='predictor section: default (the model file), paper '
                             '(paper-sized network) and small (half widths), the last two '
                             'with random weights')
    parser.add_argument('--persons', default='1,4,8', help='person counts')
    parser.add_argument('--horizons', default='1,4', help='predictor horizons in s')
    parser.add_argument('--threads', default='1,2', help='torch thread counts to time')
    parser.add_argument('--repeats', type=int, default=300,
                        help='timed forecasts per case, optimised path')
    parser.add_argument('--reference-repeats', type=int, default=100,
                        help='timed forecasts per case, reference path')
    parser.add_argument('--max-case-seconds', type=float, default=30.0,
                        help='stop timing a case after this long (at least 10 forecasts)')
    parser.add_argument('--seconds', type=float, default=30.0,
                        help='node section: seconds of 50 Hz input per person count')
    parser.add_argument('--domain-id', type=int,
                        default=int(os.environ.get('ROS_DOMAIN_ID', '87') or 87),
                        help='DDS domain of the node run (ROS_DOMAIN_ID, else 87)')
    parser.add_argument('--node-threads', default='default',
                        help='OMP_NUM_THREADS of the node process, one run each: a number '
                             'or default (unset); the inference process sets its own BLAS '
                             'threads from the node parameter threads')
    parser.add_argument('--eval-stride', type=int, default=None,
                        help='accuracy section: window stride; None: 10')
    parser.add_argument('--eval-json', default=None,
                        help='accuracy section: read this symlabel_eval JSON instead')
    parser.add_argument('--json', default=str(OUTPUT / 'benchmark.json'),
                        help='results file (make bench: results/benchmark.json)')
    parser.add_argument('--markdown', default=str(OUTPUT / 'benchmark.md'),
                        help='report (make bench: results/benchmark.md)')
    parser.add_argument('--note', default='', help='a line to put on top of the report')
    return parser


def main(argv=None) -> int:
    """Console entry point ``symlabel_bench``."""
    parser = _parser()
    args = parser.parse_args(argv)
    sections = [s.strip() for s in args.sections.split(',') if s.strip()]
    unknown = [s for s in sections if s not in SECTIONS]
    if unknown:
        parser.error(f'unknown section(s) {", ".join(unknown)}; known: {", ".join(SECTIONS)}')

    def log(text):
        print(f'symlabel_bench: {text}', file=sys.stderr, flush=True)
    persons = _numbers(args.persons)
    results: Dict = {'note': args.note, 'sections': sections}
    frames = int((NODE_WARMUP_S + args.seconds) * RATE_HZ) + 100
    motion = walking_motion(args.data, max(frames, 400), max(persons))
    if 'predictor' in sections:
        models = benchmark_models(_numbers(args.models, str), args.model)
        results['predictor'] = predictor_section(
            models, motion, persons, _numbers(args.horizons, float), _numbers(args.threads),
            args.repeats, args.reference_repeats, args.max_case_seconds, log)
        del models
    if 'guard' in sections:
        results['guard'] = guard_section(motion, persons, args.repeats)
    if 'node' in sections:
        parameters = {'model_path': args.model} if args.model else {}
        results['node'] = {'runs': []}
        node_threads = [t.strip() for t in args.node_threads.split(',') if t.strip()]
        progress = Progress(len(node_threads) * len(persons), 'node section', 'runs')
        for threads in node_threads:
            env = {} if threads == 'default' else {'OMP_NUM_THREADS': threads}
            for count in persons:
                run = node_run(motion, count, args.seconds, args.domain_id, parameters, env,
                               log)
                run['omp_num_threads'] = threads
                results['node']['runs'].append(run)
                log(progress.line(len(results['node']['runs'])))
    if 'accuracy' in sections:
        results['accuracy'] = accuracy_section(args.data, args.model, args.eval_stride,
                                               args.eval_json, log)
    results['machine'] = machine()
    text = markdown(results)
    for path, content in ((args.json, json.dumps(results, indent=2) + '\n'),
                          (args.markdown, text + '\n')):
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(content)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
