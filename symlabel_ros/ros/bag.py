# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``symlabel_bag``: rosbag2 files from dataset clips, and forecast analysis of bags.

``make`` writes a dataset clip as a skeleton topic (k4a_markers or pose_array).
``analyze`` feeds a bag's skeleton topic through the node's per-person 50 Hz tracking
and the Predictor, writes what the live node would publish into DIR/forecast.bag, and
reports the error against the recording's own future and the labels over time.

Messages are rclpy messages, built by the node's builders and (de)serialised with
rclpy.serialization; rosbags only stores the CDR bytes (sqlite3 or MCAP). Bad bags
and bad arguments end with a message and exit code 2.
"""

import argparse
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
import shutil
import sys
import time
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np
from rclpy.serialization import serialize_message
from rclpy.time import Time
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

from symlabel_ros import data, report
from symlabel_ros.collision import GeometryError
from symlabel_ros.dataset import PERSON_SPACING_M
from symlabel_ros.evaluation.collision_eval import load_robot, StreamGuard
from symlabel_ros.mocap import DataFileError
from symlabel_ros.pipeline import ForecastPipeline, horizon_frames, horizon_refusal, UP_AXES
from symlabel_ros.predictor import ModelFileError, Predictor
from symlabel_ros.progress import Progress
from symlabel_ros.resample import DT
from symlabel_ros.ros import markers, messages, outputs
from symlabel_ros.ros.replay import (BagError, ClipStream, FORMATS, MSG_TYPES, open_bag,
                                     persons_refusal, read_messages,
                                     skeleton_connection, type_name)
from symlabel_ros.skeleton import NUM_JOINTS, TRACKER_LAYOUTS
from symlabel_ros.tracking import PersonTracks
from symlabel_ros.up_axis import forecast_upright, K4A_FRAME_ID, optical_view

TYPESTORE = getattr(Stores, 'ROS2_KILTED', Stores.ROS2_JAZZY)
STORAGES = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}
START_NS = 1_700_000_000 * 10 ** 9  # stamp of a made bag's first frame, on the 50 Hz grid
NODE = '/symlabel'
# --outputs: the short names of the node's topics that forecast.bag gets (all by default;
# the trajectory is the bulk of it, 50 poses of every joint per forecast).
OUTPUT_NAMES = {name: f'{NODE}/{topic}' for name, (_, topic) in outputs.TOPICS.items()}
OUTPUTS = {OUTPUT_NAMES[name]: kind for name, (kind, _) in outputs.TOPICS.items()}
FORECAST_BAG = 'forecast.bag'
SEPARATION_PLOT = 'separation.png'
REPORT_FILES = ('report.json', 'report.md', SEPARATION_PLOT) + report.PLOTS
BATCH_PERSONS = 256
EXIT_BAD_INPUT = 2


class BagWriter:
    """A rosbag2 of rclpy messages: rosbags writes the CDR bytes rclpy serialises."""

    def __init__(self, path, storage: str = 'mcap'):
        self.writer = Writer(Path(path), version=9, storage_plugin=STORAGES[storage])
        self.typestore = get_typestore(TYPESTORE)
        self.connections = {}

    def __enter__(self) -> 'BagWriter':
        self.writer.open()
        return self

    def __exit__(self, *exc) -> None:
        self.writer.close()

    def write(self, topic: str, stamp_ns: int, msg, msg_type=None) -> None:
        """Write an rclpy message, or serialised bytes of ``msg_type``."""
        if topic not in self.connections:
            self.connections[topic] = self.writer.add_connection(
                topic, type_name(msg_type or type(msg)), typestore=self.typestore)
        data = msg if isinstance(msg, bytes) else serialize_message(msg)
        self.writer.write(self.connections[topic], stamp_ns, data)


def stamp_ns(header) -> int:
    return Time.from_msg(header.stamp).nanoseconds


# --- make -----------------------------------------------------------------------------

def make(clip, output, fmt: str, persons: int = 1, storage: str = 'mcap',
         rate: float = None, topic: str = '/skeletons', frame_id: str = 'world',
         camera: bool = False, joint_layout: str = '') -> int:
    """
    Write a CMU clip as a skeleton topic; return the number of messages.

    ``camera``: as an Azure Kinect's driver publishes it, in the optical frame of a
    depth camera 1.5 m up looking 6 degrees down (``up_axis.optical_view``).
    ``joint_layout``: as that tracker's joints (the node's joint_layout).
    """
    stream = ClipStream.from_clip(data.load_cmu_clip(clip), fmt, persons, rate,
                                  joint_layout=joint_layout)
    if camera:
        stream.joints, frame_id = optical_view(stream.joints), K4A_FRAME_ID
    with BagWriter(output, storage) as bag:
        for index, t in enumerate(stream.times):
            ns = START_NS + int(round(t * 1e9))
            bag.write(topic, ns, stream.message(index, ns, frame_id))
    return len(stream.times)


# --- analyze: tracking ------------------------------------------------------------------

def decode(reader, connection, fmt: str,
           joint_layout: str = '') -> Iterator[messages.Observation]:
    """Observations of the skeleton topic, decoded as the node decodes them."""
    layout = messages.input_layout(fmt, joint_layout)
    if fmt == 'pose_array':
        for _, msg in read_messages(reader, connection):
            yield messages.from_pose_array(msg, layout)
        return
    for _, serialised in read_messages(reader, connection, raw=True):
        yield messages.k4a_cdr_observation(serialised, layout)


@dataclass
class Event:
    """One input message: its header, the persons due then and the persons gone."""

    header: object
    ids: Tuple[int, ...]
    keys: List[tuple]          # (grid origin, person) of each due person
    frames: np.ndarray         # [P] grid index of each due person's newest frame
    grid_times: np.ndarray     # [P] s
    observed: np.ndarray       # [P, 17, 3] the last raw sample
    vanished: List[int]
    rotation: Optional[np.ndarray] = None   # [3, 3] into the people's upright (up_axis auto)


class FrameStore:
    """Every 50 Hz frame the tracker made, by (grid origin, person) and grid index."""

    def __init__(self):
        self.frames: Dict[tuple, Dict[int, np.ndarray]] = {}

    def add(self, key: tuple, last: int, history: np.ndarray) -> None:
        track = self.frames.setdefault(key, {})
        for offset, frame in enumerate(history):
            track[last - len(history) + 1 + offset] = frame

    def window(self, key: tuple, first: int, count: int) -> np.ndarray:
        """Frames first..first+count-1 [count, 17, 3], NaN where there is none."""
        track = self.frames[key]
        nan = np.full((NUM_JOINTS, 3), np.nan)
        return np.stack([track.get(k, nan) for k in range(first, first + count)])


@dataclass
class Tracked:
    """The due states and 50 Hz frames of a whole recording."""

    events: List[Event]
    store: FrameStore
    inputs: int
    first_ns: int
    last_ns: int
    frame_id: str
    problems: Counter   # what the node would count: dropped, filled, reset inputs


def track(observations, pipeline: ForecastPipeline, progress: Progress = None) -> Tracked:
    """Feed every observation through the node's pipeline; keep each due state."""
    events, store, inputs, stamps = [], FrameStore(), 0, []
    for observation in observations:
        inputs += 1
        if progress:
            progress.update(inputs)
        ingested = pipeline.ingest(observation)
        header, due = pipeline.take_due()
        if header is not None and ingested.accepted:
            stamps.append(stamp_ns(header))
        frames = np.round((due.times - (pipeline.tracks.origin or 0.0)) / DT).astype(int)
        keys = [(pipeline.tracks.origin, pid) for pid in due.ids]
        for key, last, history in zip(keys, frames, due.history):
            store.add(key, last, history)
        if due.ids or ingested.vanished:
            events.append(Event(header or observation.header, due.ids, keys, frames,
                                due.times, due.observed, ingested.vanished,
                                pipeline.upright_rotation()))
    if progress:
        progress.close()
    problems = Counter({k: n for k, n in pipeline.counts.items() if n})
    return Tracked(events, store, inputs, min(stamps, default=0), max(stamps, default=0),
                   pipeline.tracks.frame_id, problems)


# --- analyze: forecasting ---------------------------------------------------------------

@dataclass
class Settings:
    """What analyze forecasts with."""

    predictor: Predictor
    pipeline: ForecastPipeline
    horizon: float   # s
    topics: frozenset = frozenset(OUTPUTS)  # written to forecast.bag
    guard: Optional[StreamGuard] = None     # --robot: the guard's view of the recording

    @property
    def horizon_frames(self) -> int:
        return horizon_frames(self.horizon)


def output_messages(event: Event, forecast, settings: Settings, rows: slice) -> Dict:
    """Build what the node publishes for one due state (its pipeline and builders)."""
    publication = settings.pipeline.publication(event.header, event.ids, event.grid_times,
                                                event.observed, forecast.rows(rows),
                                                settings.horizon)
    if publication is None:
        return {}
    wanted = {name for name, topic in OUTPUT_NAMES.items() if topic in settings.topics}
    return {OUTPUT_NAMES[name]: msg for name, msg in outputs.build(publication, wanted)}


def batches(events: Sequence[Event], size: int) -> Iterator[List[Event]]:
    """Consecutive events with about ``size`` persons together."""
    batch: List[Event] = []
    for event in events:
        batch.append(event)
        if sum(len(e.ids) for e in batch) >= size:
            yield batch
            batch = []
    if batch:
        yield batch


def predict(batch: List[Event], store: FrameStore, settings: Settings):
    """Histories [P, t, 17, 3] of the due persons of a batch and their Forecast."""
    history = settings.predictor.history_frames
    windows = [store.window(key, last - history + 1, history)
               for event in batch for key, last in zip(event.keys, event.frames)]
    if not windows:
        return None, None
    histories = np.stack(windows)
    rotations = [event.rotation for event in batch for _ in event.ids]
    if all(r is None for r in rotations):
        return histories, settings.predictor.forecast(histories, settings.horizon_frames)
    rotations = np.stack([np.eye(3) if r is None else r for r in rotations])
    return histories, forecast_upright(settings.predictor, histories, settings.horizon_frames,
                                       rotation=rotations)


def forecast_all(tracked: Tracked, settings: Settings, bag: BagWriter):
    """
    Forecast every due state in batches; write the node's messages; collect the errors.

    Returns the errors (a report.Collector) and the forecast labels (report.LabelForecasts).
    """
    collector, label_forecasts = report.Collector(), report.LabelForecasts()
    progress = Progress(sum(len(e.ids) for e in tracked.events), 'forecasting',
                        'forecasts')
    done = 0
    for batch in batches(tracked.events, BATCH_PERSONS):
        histories, forecast = predict(batch, tracked.store, settings)
        row = 0
        for event in batch:
            ns = stamp_ns(event.header)
            if event.vanished and f'{NODE}/markers' in settings.topics:
                bag.write(f'{NODE}/markers', ns,
                          markers.deleted_markers(event.header, event.vanished))
            if not event.ids:
                continue
            rows = slice(row, row + len(event.ids))
            for topic, msg in output_messages(event, forecast, settings, rows).items():
                bag.write(topic, ns, msg, OUTPUTS[topic])
            truth = np.stack([tracked.store.window(key, last + 1, settings.horizon_frames)
                              for key, last in zip(event.keys, event.frames)])
            stamps = np.full(len(event.ids), (ns - tracked.first_ns) * 1e-9)
            collector.add(stamps, event.ids, forecast.observed_labels[rows, -1],
                          histories[rows, -1], forecast.poses[rows], truth)
            label_forecasts.add(event.keys, event.frames, forecast.observed_labels[rows, -1],
                                forecast.labels[rows])
            if settings.guard is not None:
                settings.guard.add(stamps, event.ids, event.observed, forecast.poses[rows])
            row = rows.stop
        done += row
        progress.update(done)
    return collector, label_forecasts


def prepare_output(out_dir: Path, force: bool) -> None:
    """Create out_dir; an existing one only with force, and then only our files go."""
    if out_dir.exists() and not force:
        raise BagError(f'{out_dir} exists; use --force to replace the analysis in it')
    if out_dir.exists() and not out_dir.is_dir():
        raise BagError(f'{out_dir} exists and is not a directory')
    out_dir.mkdir(parents=True, exist_ok=True)
    shutil.rmtree(out_dir / FORECAST_BAG, ignore_errors=True)
    for name in REPORT_FILES:
        (out_dir / name).unlink(missing_ok=True)


def read_bag(path, topic: str, fmt: str, model: str, device: str, stride: int,
             up_axis: str = 'z', joint_layout: str = ''):
    """(predictor, pipeline, tracked, topic, format): the bag checked before the model loads."""
    reader = open_bag(path)
    try:
        connection = skeleton_connection(reader, topic, fmt)
        fmt = next(f for f, cls in FORMATS.items() if MSG_TYPES[cls] == connection.msgtype)
        predictor = Predictor.load(model, device)
        pipeline = ForecastPipeline(
            PersonTracks(predictor.history_frames, predict_every=stride),
            predictor.label_names, require_frame_id=False, up_axis=up_axis)
        tracked = track(decode(reader, connection, fmt, joint_layout), pipeline,
                        Progress(connection.msgcount, 'reading', 'messages'))
    finally:
        reader.close()
    if not any(e.ids for e in tracked.events):
        refused = ', '.join(f'{n} {k}' for k, n in tracked.problems.most_common())
        raise BagError(f'{path}: nothing to forecast: no person was tracked for '
                       f'{predictor.history_frames} frames '
                       f'({predictor.history_frames * DT:.2f} s) in a row'
                       + (f'; refused or repaired input: {refused}' if refused else ''))
    return predictor, pipeline, tracked, connection.topic, fmt


def analyze(bag, output, topic: str = None, fmt: str = None, stride: int = 1,
            horizon: float = 1.0, force: bool = False, model: str = None,
            device: str = 'cpu', outputs: Sequence[str] = tuple(OUTPUT_NAMES),
            robot: str = None, up_axis: str = 'z', joint_layout: str = '') -> Dict:
    """Analyse a bag into output/; return the report's summary."""
    start = time.monotonic()
    guard = StreamGuard(*load_robot(robot)) if robot else None
    predictor, pipeline, tracked, topic, fmt = read_bag(bag, topic, fmt, model, device,
                                                        stride, up_axis, joint_layout)
    output = Path(output)
    prepare_output(output, force)
    with BagWriter(output / FORECAST_BAG) as writer:
        settings = Settings(predictor, pipeline, horizon,
                            frozenset(OUTPUT_NAMES[name] for name in outputs), guard)
        collector, label_forecasts = forecast_all(tracked, settings, writer)
    wall = time.monotonic() - start
    forecasts = sum(len(e.ids) for e in tracked.events)
    info = {'bag': str(bag), 'topic': topic, 'input_format': fmt,
            'frame_id': tracked.frame_id, 'start_stamp': tracked.first_ns * 1e-9,
            'duration_s': round((tracked.last_ns - tracked.first_ns) * 1e-9, 3),
            'input_messages': tracked.inputs, 'input_problems': dict(tracked.problems),
            'stride': stride, 'up_axis': up_axis, 'joint_layout': joint_layout,
            'history_frames': predictor.history_frames,
            'model': str(model or 'bundled'), 'device': device, 'wall_s': round(wall, 2),
            'speed_frames_per_s': round(forecasts / wall, 1),
            'label_forecasts': label_forecasts.score(stride)}
    if guard is not None:
        info['collision'] = {'robot_file': str(robot), **guard.summary(stride * DT),
                             'plot': SEPARATION_PLOT}
        guard.plot(output / SEPARATION_PLOT)
    analysis = collector.analysis(predictor.label_names, stride * DT, info)
    return report.write_report(output, analysis)


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='symlabel_bag',
                                     description=__doc__.strip().split('\n\n')[0],
                                     epilog='symlabel_bag make --help, symlabel_bag analyze '
                                            '--help: the options of each. Neither needs a '
                                            'running node.')
    commands = parser.add_subparsers(dest='command', required=True)
    maker = commands.add_parser('make', help='write a rosbag2 from a dataset clip')
    maker.add_argument('clip', help='CMU expmap .txt (e.g. the bundled '
                                    'symlabel_ros/data/walking_1.txt)')
    maker.add_argument('--output', required=True, help='bag to write (must not exist)')
    maker.add_argument('--format', choices=sorted(FORMATS), default='k4a_markers',
                       help='message layout (default: k4a_markers)')
    maker.add_argument('--persons', type=int, default=1,
                       help=f'copies of the clip, {PERSON_SPACING_M} m apart in y (default: 1)')
    maker.add_argument('--storage', choices=sorted(STORAGES), default='mcap',
                       help='bag storage (default: mcap)')
    maker.add_argument('--rate', type=float, help='resample to this many Hz '
                                                  "(default: the clip's own rate)")
    maker.add_argument('--topic', default='/skeletons', help='(default: /skeletons)')
    maker.add_argument('--joint-layout', choices=TRACKER_LAYOUTS, default='',
                       help="as that tracker's joints (analyze it with the same "
                            '--joint-layout; default: k4abt markers, canonical poses)')
    maker.add_argument('--camera', action='store_true',
                       help=f'in the optical frame ({K4A_FRAME_ID}: z forward, y down) of a '
                            'depth camera 1.5 m up looking 6 degrees down, as the Azure '
                            'Kinect driver publishes (analyze it with --up-axis auto)')
    analyzer = commands.add_parser('analyze', help='forecast a bag and report')
    analyzer.add_argument('bag', help='rosbag2 folder, .mcap or .db3')
    analyzer.add_argument('--topic', help='skeleton topic (default: the only one)')
    analyzer.add_argument('--input-format', choices=sorted(FORMATS),
                          help="default: from the topic's message type")
    analyzer.add_argument('--output', required=True, metavar='DIR',
                          help='folder for forecast.bag, report.md, report.json, plots')
    analyzer.add_argument('--stride', type=int, default=1,
                          help='forecast every n-th 50 Hz frame (predict_every; default: 1)')
    analyzer.add_argument('--horizon', type=float, default=1.0,
                          help='s forecast ahead, 0.1-4.0 (default: 1.0)')
    analyzer.add_argument('--up-axis', choices=UP_AXES, default='z',
                          help="the input frame's up, as the node's up_axis (default: z)")
    analyzer.add_argument('--joint-layout', choices=TRACKER_LAYOUTS, default='',
                          help="the skeletons' joints, as the node's joint_layout (default: "
                               "the format's own: k4abt marker ids, canonical poses)")
    analyzer.add_argument('--model', help='model file (default: the bundled weights)')
    analyzer.add_argument('--device', choices=('cpu', 'cuda'), default='cpu',
                          help='(default: cpu)')
    analyzer.add_argument('--force', action='store_true',
                          help='replace an earlier analysis in DIR')
    analyzer.add_argument('--outputs', default=','.join(OUTPUT_NAMES),
                          help=f'node topics forecast.bag gets, of {",".join(OUTPUT_NAMES)} '
                               '(default: all; points,labels,markers, without the '
                               'trajectory, make it a third the size)')
    analyzer.add_argument('--robot', metavar='YAML',
                          help='robot spheres/capsules (and guard limits), e.g. '
                               'config/guard.yaml: report when the guard would have '
                               'warned, lead times, false alarms, separation.png')
    args = parser.parse_args(argv)
    if args.command == 'make' and persons_refusal(args.format, args.persons):
        parser.error(persons_refusal(args.format, args.persons))
    if args.command == 'analyze':
        args.outputs = [name.strip() for name in args.outputs.split(',') if name.strip()]
        unknown = set(args.outputs) - set(OUTPUT_NAMES)
        if unknown or not args.outputs:
            parser.error(f'--outputs: names of {",".join(OUTPUT_NAMES)}, not '
                         f'{",".join(sorted(unknown)) or "none"}')
    if args.command == 'analyze' and horizon_refusal(args.horizon, args.stride):
        parser.error('--horizon, --stride: ' + horizon_refusal(args.horizon, args.stride))
    return args


def main(argv: Sequence[str] = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        if args.command == 'make':
            if Path(args.output).exists():
                raise BagError(f'{args.output} exists')
            count = make(args.clip, args.output, args.format, args.persons, args.storage,
                         args.rate, args.topic, camera=args.camera,
                         joint_layout=args.joint_layout)
            print(f'wrote {count} messages on {args.topic} to {args.output}')
        else:
            summary = analyze(args.bag, args.output, args.topic, args.input_format,
                              args.stride, args.horizon, args.force, args.model,
                              args.device, args.outputs, args.robot, args.up_axis,
                              args.joint_layout)
            print_summary(summary, args.output)
    except (BagError, ModelFileError, DataFileError, OSError, GeometryError) as error:
        print(f'symlabel_bag: {error}', file=sys.stderr)
        return EXIT_BAD_INPUT
    return 0


def print_summary(summary: Dict, output) -> None:
    errors = ', '.join(f'{r["horizon_ms"]} ms {r["mpjpe_mm"]:.0f}' for r in summary['mpjpe_mm']
                       if r['mpjpe_mm'] is not None)
    print(f'{summary["forecasts"]} forecasts at {summary["speed_frames_per_s"]:.0f} '
          f'frames/s; MPJPE (mm): {errors}; report in {output}/report.md')


if __name__ == '__main__':
    sys.exit(main())
