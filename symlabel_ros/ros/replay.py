# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
``symlabel_replay``: publish a motion clip or a bag's skeleton topic as a live topic.

Sources are CMU expmap clips (default: the bundled demo clip) and rosbag2 bags (sqlite3
or MCAP). A clip becomes one or more persons (``--persons``, 1.5 m apart in y) in the
``k4a_markers`` or ``pose_array`` layout, at its own rate or resampled
(``--publish-rate``); a bag's skeleton topic is re-published message by message.

Timing: frame i of a source, at t_i seconds after its first frame, goes out at the
absolute deadline start + t_i / rate of the monotonic clock, so sleep overshoot never
adds up; it is stamped start stamp + t_i exactly (bag messages: every header shifted
by the same offset as its record time). ``--clock`` also publishes /clock with these
stamps for nodes with use_sim_time. The ROS-free core (``ticks``, ``Pacer``,
``ClipStream``) is what the tests time precisely.
"""

import argparse
from dataclasses import dataclass
from pathlib import Path
import signal
import sys
import time
from typing import Callable, Iterator, List, Sequence, Tuple

from geometry_msgs.msg import PoseArray
import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.time import Time
from rclpy.utilities import remove_ros_args
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from symlabel_ros import data, mocap
from symlabel_ros.dataset import PERSON_SPACING_M
from symlabel_ros.progress import Progress
from symlabel_ros.resample import resample
from symlabel_ros.ros import messages
from symlabel_ros.skeleton import SkeletonSource, TRACKER_LAYOUTS

FORMATS = {'k4a_markers': MarkerArray, 'pose_array': PoseArray}


def type_name(cls: type) -> str:
    """Name the ROS type of an rclpy message class, e.g. 'geometry_msgs/msg/PoseArray'."""
    return f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}'


MSG_TYPES = {cls: type_name(cls) for cls in FORMATS.values()}
FIRST_BODY_ID = 1
TOPIC = 'skeletons'


# --- ROS-free core: schedule and pacing -------------------------------------------------

@dataclass(frozen=True)
class Tick:
    """Frame ``index`` of the source, due ``time`` seconds after the first one."""

    index: int
    time: float


def ticks(times: Sequence[float], loop: bool = False) -> Iterator[Tick]:
    """Yield the frames of a source in order; laps follow one frame interval apart."""
    times = np.asarray(times, dtype=float) - times[0]
    if loop and len(times) < 2:
        raise ValueError('looping needs a source of at least two frames')
    period = times[-1] + np.median(np.diff(times)) if loop else 0.0
    lap = 0
    while lap == 0 or loop:
        for index, t in enumerate(times):
            yield Tick(index, lap * period + float(t))
        lap += 1


class Pacer:
    """Waits for absolute deadlines start + t / rate on a monotonic clock."""

    def __init__(self, rate: float = 1.0, clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep):
        if not rate > 0.0:
            raise ValueError(f'rate must be positive, got {rate}')
        self.rate, self.clock, self.sleep = rate, clock, sleep
        self.start = clock()

    def deadline(self, t: float) -> float:
        """Monotonic time at which source time t is due."""
        return self.start + t / self.rate

    def wait(self, t: float) -> float:
        """Sleep until source time t is due; return how late it is then (s)."""
        remaining = self.deadline(t) - self.clock()
        if remaining > 0.0:
            self.sleep(remaining)
        return self.clock() - self.deadline(t)


@dataclass
class ClipStream:
    """A clip as persons on a time grid: times [N] from 0, joints [N, P, 17, 3]."""

    times: np.ndarray
    joints: np.ndarray
    body_ids: Tuple[int, ...]
    fmt: str = 'k4a_markers'
    # The joints each message carries (``messages.input_layout``): k4abt markers, canonical
    # poses, or a tracker's (the node's joint_layout).
    layout: SkeletonSource = messages.K4A

    @classmethod
    def from_clip(cls, clip: mocap.Clip, fmt: str = 'k4a_markers', persons: int = 1,
                  rate: float = None, spacing: float = PERSON_SPACING_M,
                  joint_layout: str = '') -> 'ClipStream':
        """Copy the clip ``spacing`` m apart in y, at its own rate or at ``rate``."""
        if persons_refusal(fmt, persons):
            raise ValueError(persons_refusal(fmt, persons))
        times, joints = clip.times, clip.joints
        if rate:
            segment = resample(times, joints, rate, max_gap=np.inf)[0]
            times, joints = segment.times, segment.joints
        offsets = np.zeros((persons, 3))
        offsets[:, 1] = spacing * np.arange(persons)
        return cls(times - times[0], joints[:, None] + offsets[None, :, None],
                   tuple(range(FIRST_BODY_ID, FIRST_BODY_ID + persons)), fmt,
                   messages.input_layout(fmt, joint_layout))

    @property
    def msg_type(self) -> type:
        return FORMATS[self.fmt]

    def message(self, index: int, stamp_ns: int, frame_id: str):
        """Frame ``index`` as a skeleton message stamped at ``stamp_ns``."""
        header = header_at(frame_id, stamp_ns)
        frame = self.joints[index]
        if self.fmt == 'pose_array':
            return messages.pose_array(header, frame[0], layout=self.layout)
        return messages.k4a_markers(header, dict(zip(self.body_ids, frame)),
                                    layout=self.layout)


def persons_refusal(fmt: str, persons: int) -> str:
    """Why a clip cannot be played as that many persons in that format, or ''."""
    if persons < 1 or (fmt == 'pose_array' and persons > 1):
        return (f'persons must be at least 1, and 1 for pose_array (a PoseArray holds '
                f'one person), got {persons}')
    return ''


def header_at(frame_id: str, nanoseconds: int) -> Header:
    """Make a header stamped exactly at ``nanoseconds``."""
    return Header(frame_id=frame_id, stamp=Time(nanoseconds=nanoseconds).to_msg())


# --- bags -------------------------------------------------------------------------------

class BagError(Exception):
    """A bag that cannot be used; the message says why, for the user."""


def is_bag(path: Path) -> bool:
    """Whether path looks like a rosbag2 (a folder with metadata.yaml or a storage file)."""
    return (path / 'metadata.yaml').is_file() or path.suffix in ('.mcap', '.db3')


def open_bag(path) -> Reader:
    """Open a bag with rosbags; BagError for a missing, unreadable or corrupt one."""
    path = Path(path)
    if not path.exists():
        raise BagError(f'{path}: no such bag')
    if not is_bag(path):
        raise BagError(f'{path}: not a rosbag2 (no metadata.yaml, not .mcap or .db3)')
    try:
        reader = Reader(path)
        reader.open()
    except (ReaderError, OSError, ValueError, KeyError) as error:
        raise BagError(f'{path}: cannot read the bag: {error}') from None
    return reader


def skeleton_connection(reader: Reader, topic: str = None, fmt: str = None):
    """Find the skeleton topic's connection; BagError names what the bag has instead."""
    wanted = [MSG_TYPES[FORMATS[fmt]]] if fmt else list(MSG_TYPES.values())
    present = {c.topic: c.msgtype for c in reader.connections}
    listing = ', '.join(f'{t} ({m})' for t, m in sorted(present.items())) or 'no topics'
    if topic is None:
        found = [c for c in reader.connections if c.msgtype in wanted]
        if len(found) != 1:
            raise BagError(f'{reader.path}: {len(found)} topics of {" or ".join(wanted)}; '
                           f'name one with --topic; the bag has {listing}')
        return found[0]
    if topic not in present:
        raise BagError(f'{reader.path}: no topic {topic}; the bag has {listing}')
    if present[topic] not in wanted:
        raise BagError(f'{reader.path}: {topic} is {present[topic]}, expected '
                       f'{" or ".join(wanted)}')
    return next(c for c in reader.connections if c.topic == topic)


def message_class(msgtype: str):
    """Look up the rclpy class of a skeleton message type name."""
    return next(cls for cls, name in MSG_TYPES.items() if name == msgtype)


def read_messages(reader: Reader, connection,
                  raw: bool = False) -> Iterator[Tuple[int, object]]:
    """
    (record time ns, rclpy message) of one connection; BagError if the data is bad.

    With ``raw`` the messages stay serialised (bytes), as the node's k4a input reads them.
    """
    cls = message_class(connection.msgtype)
    count = 0
    try:
        for _, record_ns, serialised in reader.messages([connection]):
            yield record_ns, (bytes(serialised) if raw
                              else deserialize_message(serialised, cls))
            count += 1
    except (ReaderError, RuntimeError, OSError, ValueError) as error:
        raise BagError(f'{reader.path}: corrupt data after {count} messages of '
                       f'{connection.topic}: {error}') from None
    if count < connection.msgcount:
        raise BagError(f'{reader.path}: truncated: {count} of {connection.msgcount} '
                       f'messages of {connection.topic} could be read')
    if count == 0:
        raise BagError(f'{reader.path}: {connection.topic} has no messages')


def headers(msg) -> List[Header]:
    """Every header of a skeleton message (a MarkerArray has one per marker)."""
    return [m.header for m in msg.markers] if isinstance(msg, MarkerArray) else [msg.header]


@dataclass
class BagStream:
    """A bag's skeleton messages, their record times and their original header stamps."""

    times: np.ndarray           # [N] s from the first record time
    records_ns: np.ndarray      # [N]
    msgs: list
    stamps_ns: List[List[int]]  # original stamp of every header of each message
    msg_type: type

    @classmethod
    def read(cls, path, topic: str = None) -> 'BagStream':
        reader = open_bag(path)
        try:
            connection = skeleton_connection(reader, topic)
            records, msgs = zip(*read_messages(reader, connection))
        finally:
            reader.close()
        records = np.array(records, dtype=np.int64)
        stamps = [[Time.from_msg(h.stamp).nanoseconds for h in headers(m)] for m in msgs]
        return cls((records - records[0]) * 1e-9, records, list(msgs), stamps,
                   message_class(connection.msgtype))

    def message(self, index: int, stamp_ns: int, frame_id: str = None):
        """
        Message ``index`` moved in time as if recorded at ``stamp_ns``.

        Every header keeps its offset to the record time, and its frame_id.
        """
        msg = self.msgs[index]
        shift = stamp_ns - int(self.records_ns[index])
        for header, original in zip(headers(msg), self.stamps_ns[index]):
            header.stamp = Time(nanoseconds=original + shift).to_msg()
        return msg


# --- the node -----------------------------------------------------------------------------

class Replay(Node):
    """Publishes the frames of a source on ``skeletons`` (and /clock) as they fall due."""

    def __init__(self, msg_type: type, clock: bool):
        super().__init__('symlabel_replay')
        self.frame_id = self.declare_parameter('frame_id', 'world').value
        self.skeletons = self.create_publisher(msg_type, TOPIC, 10)
        self.clock = self.create_publisher(Clock, '/clock', 10) if clock else None

    def wait_for_subscriber(self, timeout: float) -> bool:
        """Wait up to timeout s for a subscriber to the skeleton topic."""
        deadline = time.monotonic() + timeout
        while self.skeletons.get_subscription_count() == 0:
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.05)
        return True

    def publish(self, stamp_ns: int, msg) -> None:
        if self.clock is not None:
            self.clock.publish(Clock(clock=Time(nanoseconds=stamp_ns).to_msg()))
        self.skeletons.publish(msg)


def play(node: Replay, source, rate: float, loop: bool) -> int:
    """Publish every frame of a source at its deadline; return how many went out."""
    start_ns = time.time_ns()
    pacer = Pacer(rate)
    # On a terminal: frames out, their rate and the time left (none when looping).
    progress = Progress(None if loop else len(source.times), 'replaying', 'frames')
    count = 0
    try:
        for tick in ticks(source.times, loop):
            pacer.wait(tick.time)
            stamp_ns = start_ns + int(round(tick.time * 1e9))
            node.publish(stamp_ns, source.message(tick.index, stamp_ns, node.frame_id))
            count += 1
            progress.update(count)
    finally:
        progress.close()
    return count


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='symlabel_replay', description=__doc__.strip().split('\n\n')[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='It publishes on skeletons for a running node (symlabel_node, or ros2 launch\n'
               'symlabel_ros symlabel.launch.py): start that first, or give --wait.\n'
               'ROS arguments go after --ros-args: -r skeletons:=/body_tracking_data '
               "(topic),\n-p frame_id:=map (a clip's frame, default: world).\n"
               'Unlike ros2 bag play --clock, every stamp and /clock start at now (the\n'
               'recording shifted as a whole), so the node needs no use_sim_time.')
    parser.add_argument('source', nargs='?', default=str(data.DEMO_CLIP),
                        help='CMU expmap .txt clip or rosbag2 (default: the bundled clip)')
    parser.add_argument('--format', choices=sorted(FORMATS), default='k4a_markers',
                        help='message layout of a clip (default: k4a_markers)')
    parser.add_argument('--topic', help='skeleton topic of a bag source (default: the '
                                        'only MarkerArray or PoseArray topic)')
    parser.add_argument('--rate', type=float, default=1.0,
                        help='speed factor against real time (default: 1)')
    parser.add_argument('--publish-rate', type=float,
                        help='resample a clip to this many Hz (default: its own rate)')
    parser.add_argument('--persons', type=int, default=1,
                        help=f'copies of a clip, {PERSON_SPACING_M} m apart in y (default: 1)')
    parser.add_argument('--joint-layout', choices=TRACKER_LAYOUTS, default='',
                        help="a clip as that tracker's joints (the node's joint_layout; "
                             'default: k4abt markers, canonical poses)')
    parser.add_argument('--loop', action='store_true', help='start over at the end')
    parser.add_argument('--clock', action='store_true',
                        help='also publish /clock with the (shifted) stamps')
    parser.add_argument('--wait', type=float, default=0.0, metavar='S',
                        help='wait up to S seconds for a subscriber before starting '
                             '(default: 0, start at once)')
    args = parser.parse_args(argv)
    if persons_refusal(args.format, args.persons):
        parser.error(persons_refusal(args.format, args.persons))
    if not args.rate > 0.0 or (args.publish_rate is not None and not args.publish_rate > 0):
        parser.error('--rate and --publish-rate must be positive')
    return args


def load_source(args: argparse.Namespace):
    """Load a ClipStream or BagStream: times, msg_type, message(index, stamp_ns, frame_id)."""
    path = Path(args.source)
    if is_bag(path):
        return BagStream.read(path, args.topic)
    return ClipStream.from_clip(data.load_cmu_clip(path), args.format, args.persons,
                                args.publish_rate, joint_layout=args.joint_layout)


def main(argv: Sequence[str] = None) -> int:
    argv = ['symlabel_replay'] + list(sys.argv[1:] if argv is None else argv)
    args = parse_args(remove_ros_args(argv)[1:])
    try:
        source = load_source(args)
    except (BagError, mocap.DataFileError, OSError) as error:
        print(f'symlabel_replay: {error}', file=sys.stderr)
        return 2
    # SIGINT (Ctrl-C, ros2 launch) raises KeyboardInterrupt wherever the loop is, even
    # where it was inherited as ignored, rather than invalidating the context mid-publish.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    node = Replay(source.msg_type, args.clock)
    try:
        if args.wait > 0.0 and not node.wait_for_subscriber(args.wait):
            node.get_logger().warning(f'no subscriber after {args.wait} s, starting anyway')
        count = play(node, source, args.rate, args.loop)
        node.get_logger().info(f'published {count} frames')
        time.sleep(0.2)  # let the last messages leave before the publisher goes
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
