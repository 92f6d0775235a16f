# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The demo (``symlabel_demo``, ``make demo``): the real node on a replayed real clip.

It starts ``symlabel_node`` with the bundled weights as a separate process, replays the
bundled CMU clip as two Azure Kinect bodies at 30 Hz over DDS, listens to what the node
publishes, and prints a summary: inputs, forecasts and their rate, end-to-end latency,
labels, and the error of each forecast against what the person then did (also as
summary.json). It also draws observed, forecast and true future skeletons to a PNG.
"""

import argparse
from dataclasses import dataclass, field
import json
from pathlib import Path
import time
from typing import Dict, List

import numpy as np
from visualization_msgs.msg import MarkerArray

from symlabel_ros.data import load_demo_clip
from symlabel_ros.figures import draw_side_view
from symlabel_ros.metrics import horizon_index, HORIZONS_MS
from symlabel_ros.ros import messages
from symlabel_ros.ros.node_process import Listener, NodeProcess
from symlabel_ros.ros.replay import ClipStream

PUBLISH_RATE_HZ = 30.0  # an Azure Kinect's body tracking rate
PERSONS = 2
START_TIMEOUT_S = 120.0


@dataclass
class Received:
    """What the demo heard from the node, with wall-clock receive times."""

    published: Dict[int, float] = field(default_factory=dict)  # stamp ns -> wall time
    forecasts: List[tuple] = field(default_factory=list)  # (stamp ns, points, latency s)
    labels: List[str] = field(default_factory=list)


class DemoClient:
    """Publishes the clip as live skeletons and records the node's outputs."""

    def __init__(self, stream: ClipStream):
        self.stream = stream
        self.received = Received()
        # The node's default input topic, on the domain of the environment.
        self.listener = Listener(MarkerArray, ('points', 'labels'), name='symlabel_demo',
                                 on={'points': self._on_points, 'labels': self._on_labels})

    def _on_points(self, msg, info) -> None:
        now = time.time()
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        sent = self.received.published.get(stamp)
        latency = now - sent if sent is not None else np.nan
        self.received.forecasts.append((stamp, messages.cloud_array(msg).copy(), latency))

    def _on_labels(self, msg, info) -> None:
        self.received.labels.extend(msg.data.splitlines())

    def label_names(self) -> List[str]:
        """Read the node's label_names parameter (the model's); empty if it does not answer."""
        try:
            return list(self.listener.get_parameters('label_names')[0])
        except TimeoutError:
            return []

    def play(self, start_wall: float) -> int:
        """Publish every frame at its time; stamps are wall time, as a live tracker's."""
        def frames():
            for index, t in enumerate(self.stream.times):
                stamp_ns = int(round((start_wall + t) * 1e9))
                self.received.published[stamp_ns] = time.time()
                yield [self.stream.message(index, stamp_ns, 'world')]
        return self.listener.publish_paced(frames(), PUBLISH_RATE_HZ)

    def close(self) -> None:
        self.listener.close()


def truth_at(stream: ClipStream, seconds: np.ndarray, person: int) -> np.ndarray:
    """Interpolate the true joints [len(seconds), 17, 3] of one person of the clip."""
    joints = stream.joints[:, person].reshape(len(stream.times), -1)
    columns = [np.interp(seconds, stream.times, joints[:, c], right=np.nan)
               for c in range(joints.shape[1])]
    return np.stack(columns, -1).reshape(len(seconds), 17, 3)


def forecast_frames(points: np.ndarray, person: int) -> np.ndarray:
    """Return a person's forecast points, without the current pose (t <= 0) before them."""
    return points[(points['person'] == person) & (points['t'] > 0)]


def forecast_errors(received: Received, stream: ClipStream, start_wall: float):
    """Per horizon (ms) the MPJPE (mm) of every forecast whose truth lies in the clip."""
    errors = {h: [] for h in HORIZONS_MS}
    for stamp, points, _ in received.forecasts:
        for person_index, body in enumerate(stream.body_ids):
            mine = forecast_frames(points, body)
            if not len(mine):
                continue
            times = np.unique(mine['t'])
            poses = np.stack([mine[c] for c in 'xyz'], -1).reshape(len(times), 17, 3)
            truth = truth_at(stream, stamp * 1e-9 - start_wall + times, person_index)
            for horizon in HORIZONS_MS:
                k = horizon_index(horizon)
                if k < len(times) and np.isfinite(truth[k]).all():
                    errors[horizon].append(1000 * np.linalg.norm(poses[k] - truth[k], axis=-1)
                                           .mean())
    return errors


def draw(path: Path, received: Received, stream: ClipStream, start_wall: float,
         label_names) -> None:
    """
    Side view of one forecast: observed pose, forecasts at a few horizons and the truth.

    Each forecast is named with its label and its error against what the person then did
    (MPJPE); the legend sits beside the skeletons, never over them.
    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    stamp, points, _ = received.forecasts[len(received.forecasts) // 3]
    body = stream.body_ids[0]
    mine = forecast_frames(points, body)
    times = np.unique(mine['t'])
    poses = np.stack([mine[c] for c in 'xyz'], -1).reshape(len(times), 17, 3)
    labels = mine['label'].reshape(len(times), 17)[:, 0]
    now = stamp * 1e-9 - start_wall
    drawn = [(truth_at(stream, np.array([now]), 0)[0], 'tab:blue', '-', 'observed (now)')]
    for seconds, colour in ((0.4, 'gold'), (0.7, 'yellowgreen'), (1.0, 'green')):
        k = int(round(seconds / 0.02)) - 1
        if k < len(times):
            truth = truth_at(stream, np.array([now + seconds]), 0)[0]
            error = 1000 * np.linalg.norm(poses[k] - truth, axis=-1).mean()
            label = label_names[labels[k]] if labels[k] < len(label_names) else labels[k]
            drawn.append((poses[k], colour, '-',
                          f'forecast +{seconds:.1f} s: {label}, {error:.0f} mm off'))
            drawn.append((truth, 'grey', '--', None))
    extent = np.concatenate([pose for pose, *_ in drawn])
    low = [extent[:, 0].min() - 0.15, min(0.0, extent[:, 2].min()) - 0.05]
    high = [extent[:, 0].max() + 0.15, extent[:, 2].max() + 0.1]
    # The canvas takes the skeletons' aspect, with room for the legend beside them.
    height = 4.2
    width = height * (high[0] - low[0]) / (high[1] - low[1]) + 3.0
    figure, axis = pyplot.subplots(figsize=(width, height))
    for pose, colour, style, name in drawn:
        draw_side_view(axis, pose, colour, style, 2.0, label=name)
    axis.plot([], [], '--', color='grey', label='what the person then did')
    axis.set_xlim(low[0], high[0])
    axis.set_ylim(low[1], high[1])
    axis.set_aspect('equal')
    axis.set_xlabel('x (m, forward)')
    axis.set_ylabel('z (m, up)')
    axis.set_title(f'symlabel_ros demo: person {body}, a real CMU walker (test split),\n'
                   f'forecast made {now:.1f} s into the clip', fontsize=10)
    axis.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize=8)
    figure.savefig(path, dpi=100, bbox_inches='tight')  # the legend beside included
    pyplot.close(figure)


def figures(received: Received, published: int, seconds: float, errors) -> Dict:
    """Collect what the demo measured, for summary.json and the printed summary."""
    latencies = np.array([lat for _, _, lat in received.forecasts]) * 1000
    latencies = latencies[np.isfinite(latencies)]
    persons = {int(p) for _, points, _ in received.forecasts for p in np.unique(points['person'])}
    seen = sorted({line.split(':', 1)[1].split(' -> ')[0].strip()
                   for line in received.labels if ':' in line})
    out = {'inputs_published': published, 'bodies': PERSONS, 'rate_hz': PUBLISH_RATE_HZ,
           'seconds': round(seconds, 2), 'forecasts_received': len(received.forecasts),
           'persons_forecast': sorted(persons), 'labels_seen': seen,
           'mpjpe_mm': {str(h): {'mean': round(float(np.mean(v)), 1), 'forecasts': len(v)}
                        for h, v in errors.items() if v}}
    if len(latencies):
        out['latency_ms'] = {'median': round(float(np.median(latencies)), 1),
                             'p99': round(float(np.percentile(latencies, 99)), 1)}
    return out


def summary(measured: Dict) -> str:
    """Compose the printed summary of the demo."""
    seconds = measured['seconds']
    lines = [
        f'inputs published:     {measured["inputs_published"]} MarkerArray messages '
        f'({measured["bodies"]} bodies, {measured["rate_hz"]:.0f} Hz, {seconds:.1f} s)',
        f'forecasts received:   {measured["forecasts_received"]} point clouds for persons '
        f'{measured["persons_forecast"]}, '
        f'{measured["forecasts_received"] / seconds:.1f} per second',
    ]
    if 'latency_ms' in measured:
        lines.append(f'end-to-end latency:   median {measured["latency_ms"]["median"]:.1f} ms, '
                     f'p99 {measured["latency_ms"]["p99"]:.1f} ms (input publish to '
                     'forecast receipt)')
    lines.append(f'labels seen:          {"; ".join(measured["labels_seen"]) or "none"}')
    lines.append('forecast error (MPJPE against what the person then did, world frame):')
    for horizon, error in measured['mpjpe_mm'].items():
        lines.append(f'  {int(horizon):5d} ms: {error["mean"]:6.1f} mm over '
                     f'{error["forecasts"]} forecasts')
    return '\n'.join(lines)


def run(output: Path) -> int:
    """Run the demo; return the process exit code."""
    output.mkdir(parents=True, exist_ok=True)
    stream = ClipStream.from_clip(load_demo_clip(), 'k4a_markers', PERSONS,
                                  rate=PUBLISH_RATE_HZ)
    node = NodeProcess(parameters={'input_format': 'k4a_markers', 'horizon': 1.0},
                       log_path=output / 'node.log')
    client = DemoClient(stream)
    try:
        print('starting symlabel_node (bundled weights) ...', flush=True)
        try:
            # A moment more for the node's side of discovery, or the first best-effort
            # frames are lost and look like a gap.
            client.listener.wait_for_node(node, START_TIMEOUT_S, settle=1.0)
        except RuntimeError as error:
            print(error)
            return 1
        print(f'replaying the bundled CMU clip ({stream.times[-1]:.1f} s) as {PERSONS} '
              f'bodies at {PUBLISH_RATE_HZ:.0f} Hz ...', flush=True)
        start_wall = time.time()
        published = client.play(start_wall)
        client.listener.spin_for(1.0)  # the last forecasts are still on their way
        if not client.received.forecasts:
            print(f'no forecast arrived; node log:\n{node.output()}')
            return 1
        errors = forecast_errors(client.received, stream, start_wall)
        measured = figures(client.received, published, float(stream.times[-1]), errors)
        (output / 'summary.json').write_text(json.dumps(measured, indent=2) + '\n')
        print(summary(measured))
        picture = output / 'demo.png'
        draw(picture, client.received, stream, start_wall, client.label_names())
        print(f'picture of observed, forecast and true future skeletons: {picture.resolve()}')
        print(f'node log: {(output / "node.log").resolve()}; figures: '
              f'{(output / "summary.json").resolve()}')
        return 0
    finally:
        client.close()
        node.stop()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog='symlabel_demo', formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        description='Run the node on the bundled clip (it starts the node itself): '
                    'summary, picture, node log.')
    parser.add_argument('--output', default='demo_output',
                        help='folder for demo.png, summary.json and node.log')
    return run(Path(parser.parse_args(argv).output))


if __name__ == '__main__':
    raise SystemExit(main())
