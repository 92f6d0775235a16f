# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Test symlabel_bag.

Bags made from the bundled CMU clip (both layouts, both storages), their analysis
(the forecast bag's messages, the report against the Predictor run directly on the
same windows) and the errors for bad bags and arguments.
"""

import json

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.time import Time
from rosbags.rosbag2 import Reader
from std_msgs.msg import String

from symlabel_ros import data, dataset, metrics, report, skeleton, up_axis
from symlabel_ros.metrics import HORIZONS_MS
from symlabel_ros.predictor import Predictor
from symlabel_ros.ros import bag, messages, replay
from symlabel_ros.skeleton import JOINT_INDEX

FRAME_NS = 20_000_000  # 50 Hz
STRIDE = 2  # forecasts of the analysed bag: every 2nd 50 Hz frame


def read_back(path, classes):
    """({topic: [(record ns, message)]}, {topic: type}) of a bag, read with rclpy."""
    out = {}
    with Reader(path) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for connection, record_ns, raw in reader.messages():
            cls = classes[connection.topic]
            assert types[connection.topic] == replay.type_name(cls)
            out.setdefault(connection.topic, []).append(
                (record_ns, deserialize_message(raw, cls)))
    return out, types


def run(capsys, *argv):
    """(exit code, stderr) of symlabel_bag."""
    code = bag.main([str(a) for a in argv])
    return code, capsys.readouterr().err


@pytest.fixture(scope='module')
def predictor():
    return Predictor.load()


@pytest.fixture(scope='module')
def walking50():
    """Resample the demo clip to 50 Hz, as the bag made with --rate 50 carries it."""
    return dataset.clip_to_50hz(data.load_demo_clip())


@pytest.fixture(scope='module')
def walking_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('bags') / 'walking_pose_array'
    bag.make(data.DEMO_CLIP, path, 'pose_array', storage='sqlite3', rate=50.0)
    return path


@pytest.fixture(scope='module')
def analysed(walking_bag, tmp_path_factory):
    """Output of analyze into a folder that already holds a file of the user's."""
    out = tmp_path_factory.mktemp('analysis')
    (out / 'notes.txt').write_text('mine')
    assert bag.main(['analyze', str(walking_bag), '--topic', '/skeletons',
                     '--input-format', 'pose_array', '--output', str(out), '--force',
                     '--stride', str(STRIDE)]) == 0
    return out


def test_make_pose_array_sqlite3_carries_the_clip(walking_bag, walking50):
    topics, types = read_back(walking_bag, {'/skeletons': replay.FORMATS['pose_array']})
    assert types == {'/skeletons': 'geometry_msgs/msg/PoseArray'}
    records = topics['/skeletons']
    # 358 motion frames at 120 Hz (the rest pose dropped): 149 at 50 Hz.
    assert len(records) == len(walking50) == 149
    stamps = [Time.from_msg(m.header.stamp).nanoseconds for _, m in records]
    assert stamps == [bag.START_NS + i * FRAME_NS for i in range(149)]
    assert [ns for ns, _ in records] == stamps
    first = records[0][1]
    assert first.header.frame_id == 'world' and len(first.poses) == 17
    np.testing.assert_allclose([[p.position.x, p.position.y, p.position.z]
                                for p in records[-1][1].poses], walking50[-1])


def test_make_k4a_markers_mcap_with_two_persons(tmp_path):
    path = tmp_path / 'two'
    assert bag.make(data.DEMO_CLIP, path, 'k4a_markers', persons=2, storage='mcap',
                    rate=30.0) == 90
    assert next(path.glob('*.mcap'))
    topics, _ = read_back(path, {'/skeletons': replay.FORMATS['k4a_markers']})
    records = topics['/skeletons']
    assert len(records) == 90
    assert np.allclose(np.diff([ns for ns, _ in records]), 1e9 / 30.0, atol=1.0)
    markers = records[0][1].markers
    assert sorted(m.id for m in markers) == list(range(100, 132)) + list(range(200, 232))
    bodies = messages.from_k4a_markers(records[0][1]).bodies
    np.testing.assert_allclose(bodies[2] - bodies[1], np.broadcast_to([0, 1.5, 0], (17, 3)),
                               atol=1e-12)


def test_analyze_writes_what_the_node_publishes(analysed, predictor):
    classes = dict(bag.OUTPUTS)
    topics, types = read_back(analysed / bag.FORECAST_BAG, classes)
    assert set(types) == set(bag.OUTPUTS)
    ends = range(predictor.history_frames - 1, 149, STRIDE)
    expected = [bag.START_NS + end * FRAME_NS for end in ends]
    for topic, records in topics.items():
        assert [ns for ns, _ in records] == expected, topic
    cloud = topics[f'{bag.NODE}/forecast/points'][0][1]
    assert Time.from_msg(cloud.header.stamp).nanoseconds == expected[0]
    assert cloud.header.frame_id == 'world'
    points = messages.cloud_array(cloud)
    assert len(points) == 51 * 17 and set(points['person']) == {0}
    # The current pose (t = 0), then the forecast frames.
    np.testing.assert_allclose(np.unique(points['t']), np.arange(0, 51) * 0.02, atol=1e-6)
    trajectory = topics[f'{bag.NODE}/forecast/trajectory'][0][1]
    assert len(trajectory.points) == 50 and trajectory.joint_names[0] == '0/pelvis'
    line = topics[f'{bag.NODE}/labels'][0][1]
    assert isinstance(line, String) and line.data.startswith('0: ')
    assert {m.ns for m in topics[f'{bag.NODE}/markers'][0][1].markers} == {
        'observed', 'forecast', 'label'}
    assert (analysed / 'notes.txt').read_text() == 'mine'  # --force replaces only ours


def test_report_matches_the_predictor_run_directly(analysed, predictor, walking50):
    summary = json.loads((analysed / 'report.json').read_text())
    history = predictor.history_frames
    ends = np.arange(history - 1, len(walking50), STRIDE)
    windows = np.stack([walking50[e - history + 1:e + 1] for e in ends])
    direct = predictor.forecast(windows, 50)
    expected_rows = [ms for ms in HORIZONS_MS if ms <= 1000]
    assert [r['horizon_ms'] for r in summary['mpjpe_mm']] == expected_rows
    for row in summary['mpjpe_mm']:
        frame = row['frame']
        known = ends + frame < len(walking50)
        errors = metrics.mpjpe(direct.poses[known, frame - 1],
                               walking50[ends[known] + frame])
        assert row['windows'] == known.sum()
        assert row['mpjpe_mm'] == pytest.approx(errors.mean() * 1000.0, abs=0.05)
    current = direct.observed_labels[:, -1]
    labels = summary['labels']
    assert labels['changes'] == int(np.count_nonzero(np.diff(current)))
    for name, share in labels['share'].items():
        expected = np.mean(current == predictor.label_names.index(name))
        assert share == pytest.approx(expected, abs=1.5 / len(ends))
    assert labels['timeline'][0]['start'] == pytest.approx((history - 1) * 0.02)
    assert summary['forecasts'] == len(ends) and summary['persons'] == [0]
    # The forecast labels against the current labels of the later forecasts, wherever
    # a later forecast exists (the last second's are partly unknown).
    scored = summary['label_forecasts']
    later = ends[:, None] + np.arange(STRIDE, 51, STRIDE)
    known = later <= ends[-1]
    truth = current[np.searchsorted(ends, np.minimum(later, ends[-1]))]
    assert scored['forecasts_scored'] == known.all(1).sum()
    hits = direct.labels[:, STRIDE - 1::STRIDE] == truth
    assert scored['accuracy'] == pytest.approx(hits[known].mean(), abs=1e-4)
    report = (analysed / 'report.md').read_text()
    assert '| 1000 |' in report and 'walking' in report
    for name in summary['plots']:
        assert (analysed / name).read_bytes()[:4] == b'\x89PNG'


def test_report_tables_timeline_and_worst_moments(tmp_path):
    stamps = np.arange(100) * 0.02
    distance = np.arange(100) * 0.001  # forecast i is off by i mm everywhere
    truth = np.zeros((100, 10, 17, 3))
    truth[-3:, -1] = np.nan  # the recording ends before the last frames of three
    forecast = np.zeros_like(truth)
    forecast[..., 0] = distance[:, None, None]
    collector = report.Collector()
    collector.add(stamps, np.full(100, 7), (stamps >= 1.0).astype(int), truth[:, 0],
                  forecast, truth)
    collector.add(stamps, np.full(100, 9), np.full(100, 2), truth[:, 0], forecast * 0.5,
                  truth)
    analysis = collector.analysis(('standing', 'walking', 'sitting'), 0.02, {'bag': 'x'})
    summary = report.write_report(tmp_path, analysis)
    horizons = [(r['horizon_ms'], r['windows']) for r in summary['mpjpe_mm']]
    assert horizons == [(80, 200), (160, 200)]
    assert summary['mpjpe_mm'][0]['mpjpe_mm'] == pytest.approx(0.75 * distance.mean() * 1000)
    labels = summary['labels']
    assert labels['changes'] == 1
    assert labels['share'] == pytest.approx({'standing': 0.25, 'walking': 0.25,
                                             'sitting': 0.5})
    assert [(r['person'], r['label'], r['start'], r['end']) for r in labels['timeline']] == [
        (7, 'standing', 0.0, pytest.approx(1.0)), (7, 'walking', 1.0, pytest.approx(2.0)),
        (9, 'sitting', 0.0, pytest.approx(2.0))]
    worst = [(w['person'], round(w['stamp'], 2), w['label']) for w in summary['worst']]
    # complete futures, 1 s apart, with the label each person had then
    assert worst == [(7, 1.92, 'walking'), (9, 1.92, 'sitting'), (7, 0.48, 'standing')]
    by_person = {g['group']: g['mpjpe_mm'][0]['mpjpe_mm'] for g in summary['mpjpe_mm_by_person']}
    assert by_person == pytest.approx({7: distance.mean() * 1000, 9: distance.mean() * 500})
    by_label = {g['group']: g['forecasts'] for g in summary['mpjpe_mm_by_label']}
    assert by_label == {'standing': 50, 'walking': 50, 'sitting': 100}
    assert summary['error_frame'].startswith('world')
    text = (tmp_path / 'report.md').read_text()
    # person 7: two timeline runs, two worst forecasts, one row of the table by person
    assert text.count('| 7 |') == 5 and '### By person' in text
    assert '| sitting | 100 |' in text


@pytest.mark.parametrize('stride', [1, 2])
def test_forecast_labels_are_scored_against_what_the_person_then_did(stride):
    """A person stands (0) until frame 40, then walks (1); one forecast per due frame."""
    lived = np.where(np.arange(100) < 40, 0, 1)
    frames = np.arange(0, 80, stride)
    key = (0.0, 7)
    on_time = report.LabelForecasts()     # announces the change exactly when it comes
    never = report.LabelForecasts()       # repeats the current label
    for forecasts, timely in ((on_time, True), (never, False)):
        future = [lived[f + 1:f + 11] if timely else np.full(10, lived[f]) for f in frames]
        forecasts.add([key] * len(frames), frames, lived[frames], future)
    right, repeat = on_time.score(stride), never.score(stride)
    # forecasts up to frame 69 have their 10 future frames in the known timeline
    assert right['forecasts_scored'] == repeat['forecasts_scored'] == len(
        [f for f in frames if f + 10 < 80])
    assert right['accuracy'] == 1.0 and right['recall'] == 1.0 and right['precision'] == 1.0
    assert right['timing_error_s'] == 0.0
    assert repeat['recall'] == 0.0 and repeat['precision'] is None
    assert repeat['accuracy'] == repeat['repeat_last_accuracy'] == right['repeat_last_accuracy']
    assert right['repeat_last_accuracy'] < 1.0


def test_analyze_two_k4a_persons_from_mcap_with_stride(tmp_path):
    source = tmp_path / 'two'
    bag.make(data.DEMO_CLIP, source, 'k4a_markers', persons=2, storage='mcap', rate=30.0)
    summary = bag.analyze(source, tmp_path / 'out', stride=10, horizon=0.5)
    assert summary['input_format'] == 'k4a_markers' and summary['persons'] == [1, 2]
    assert [r['horizon_ms'] for r in summary['mpjpe_mm']] == [80, 160, 320, 400]
    topics, _ = read_back(tmp_path / 'out' / bag.FORECAST_BAG, dict(bag.OUTPUTS))
    clouds = [m for _, m in topics[f'{bag.NODE}/forecast/points']]
    assert len(clouds) == summary['forecasts'] // 2
    assert all(set(messages.cloud_array(c)['person']) == {1, 2} for c in clouds)
    pelvis = messages.cloud_array(clouds[0])
    pelvis = pelvis[pelvis['joint'] == JOINT_INDEX['pelvis']]
    assert len(pelvis) == 2 * (1 + 25)


def test_a_camera_frame_recording_is_forecast_upright_with_up_axis_auto(tmp_path):
    """An Azure Kinect's optical frame: doubted with up_axis z, forecast as well with auto."""
    plain, camera = tmp_path / 'plain', tmp_path / 'camera'
    bag.make(data.DEMO_CLIP, plain, 'k4a_markers', rate=30.0)
    bag.make(data.DEMO_CLIP, camera, 'k4a_markers', rate=30.0, camera=True)
    topics, _ = read_back(camera, {'/skeletons': replay.FORMATS['k4a_markers']})
    assert {m.markers[0].header.frame_id for _, m in topics['/skeletons']} == {
        up_axis.K4A_FRAME_ID}
    runs = {name: bag.analyze(source, tmp_path / f'{name}_out', stride=10, up_axis=axis)
            for name, source, axis in (('plain', plain, 'z'), ('z', camera, 'z'),
                                       ('auto', camera, 'auto'))}
    assert 'input_not_z_up' not in runs['plain']['input_problems']
    assert runs['z']['input_problems']['input_not_z_up'] > 0
    assert 'input_not_z_up' not in runs['auto']['input_problems']
    assert runs['auto']['up_axis'] == 'auto'
    errors = {name: np.array([r['mpjpe_mm'] for r in run['mpjpe_mm']])
              for name, run in runs.items()}
    print({name: e.round(1).tolist() for name, e in errors.items()})
    assert np.all(errors['auto'] <= 1.1 * errors['plain'] + 2.0)
    assert errors['z'][-1] > 3.0 * errors['plain'][-1]   # what auto is there for


def test_outputs_choose_the_forecast_bags_topics(walking_bag, tmp_path, capsys):
    assert bag.main(['analyze', str(walking_bag), '--output', str(tmp_path / 'out'),
                     '--stride', '10', '--outputs', 'points,labels']) == 0
    topics, _ = read_back(tmp_path / 'out' / bag.FORECAST_BAG, dict(bag.OUTPUTS))
    assert set(topics) == {f'{bag.NODE}/forecast/points', f'{bag.NODE}/labels'}
    with pytest.raises(SystemExit) as refused:
        bag.main(['analyze', str(walking_bag), '--output', str(tmp_path / 'x'),
                  '--outputs', 'points,poses'])
    err = capsys.readouterr().err
    assert refused.value.code == 2 and '--outputs' in err and 'poses' in err


def _truncated(tmp_path, storage):
    path = tmp_path / f'cut_{storage}'
    bag.make(data.DEMO_CLIP, path, 'pose_array', storage=storage, rate=50.0)
    storage_file = next(p for p in path.iterdir() if p.suffix in ('.db3', '.mcap'))
    content = storage_file.read_bytes()
    storage_file.write_bytes(content[:len(content) // 2])
    return path


def _corrupt_chunk(tmp_path):
    path = tmp_path / 'corrupt'
    bag.make(data.DEMO_CLIP, path, 'pose_array', storage='mcap', rate=50.0)
    storage_file = next(path.glob('*.mcap'))
    content = bytearray(storage_file.read_bytes())
    middle = len(content) // 3
    content[middle:middle + 2000] = b'\x55' * 2000
    storage_file.write_bytes(bytes(content))
    return path


def _empty(tmp_path):
    path = tmp_path / 'empty'
    with bag.BagWriter(path) as writer:
        writer.writer.add_connection('/skeletons', 'geometry_msgs/msg/PoseArray',
                                     typestore=writer.typestore)
    return path


def _write(path):
    path.write_text('1 2 3\n')
    return path


def _mkdir(path):
    path.mkdir()
    return path


BAD_BAGS = {
    'missing': (lambda tmp: tmp / 'nothing_here', 'no such bag'),
    'text file': (lambda tmp: _write(tmp / 'clip.txt'), 'not a rosbag2'),
    'empty folder': (lambda tmp: _mkdir(tmp / 'folder'), 'not a rosbag2'),
    'truncated sqlite3': (lambda tmp: _truncated(tmp, 'sqlite3'), 'cannot read'),
    'truncated mcap': (lambda tmp: _truncated(tmp, 'mcap'), 'cannot read'),
    'corrupt mcap chunk': (_corrupt_chunk, 'truncated'),
    'no messages': (_empty, 'no messages'),
}


@pytest.mark.parametrize('case', sorted(BAD_BAGS))
def test_bad_bags_exit_2_with_a_clear_message(case, tmp_path, capsys):
    make_bag, message = BAD_BAGS[case]
    code, err = run(capsys, 'analyze', make_bag(tmp_path), '--output', tmp_path / 'out')
    assert code == 2, err
    assert err.startswith('symlabel_bag: ') and message in err and 'Traceback' not in err
    assert not (tmp_path / 'out').exists()


def test_a_recording_without_frame_ids_is_analysed_and_says_so(tmp_path, capsys):
    recording = tmp_path / 'no_frame_id'
    bag.make(data.DEMO_CLIP, recording, 'pose_array', frame_id='')
    code, err = run(capsys, 'analyze', recording, '--output', tmp_path / 'out')
    assert code == 0, err
    summary = json.loads((tmp_path / 'out' / 'report.json').read_text())
    assert summary['forecasts'] > 0
    assert summary['input_problems'] == {'frame_id_empty': 358}


def test_nothing_tracked_names_what_was_refused(walking50, tmp_path, capsys):
    recording = tmp_path / 'far_away'
    with bag.BagWriter(recording) as writer:   # a person 100 m from the sensor
        for k, joints in enumerate(walking50):
            ns = bag.START_NS + k * FRAME_NS
            writer.write('/skeletons', ns, messages.pose_array(
                messages.make_header('world', ns * 1e-9), joints + [100.0, 0.0, 0.0]))
    code, err = run(capsys, 'analyze', recording, '--output', tmp_path / 'out')
    assert code == 2 and 'nothing to forecast' in err
    assert f'refused or repaired input: {len(walking50)} implausible_distance' in err


def test_the_joint_layout_reaches_the_decoder(walking_bag, tmp_path, capsys):
    """Poses of the canonical 17 read as ZED BODY_18's 18: every message is refused."""
    code, err = run(capsys, 'analyze', walking_bag, '--output', tmp_path / 'out',
                    '--joint-layout', 'zed18')
    assert code == 2 and 'nothing to forecast' in err
    assert 'wrong_joint_count' in err


@pytest.mark.parametrize('fmt, layout', [('pose_array', 'coco17'), ('k4a_markers', 'zed38')])
def test_a_recording_in_a_tracker_layout_is_forecast_in_it(fmt, layout, tmp_path, capsys):
    """Made as that tracker's joints, analysed with its joint_layout: as good as canonical."""
    plain, tracker = tmp_path / 'plain', tmp_path / layout
    bag.make(data.DEMO_CLIP, plain, fmt, rate=30.0)
    assert run(capsys, 'make', data.DEMO_CLIP, '--output', tracker, '--format', fmt,
               '--rate', 30, '--joint-layout', layout)[0] == 0
    topics, _ = read_back(tracker, {'/skeletons': replay.FORMATS[fmt]})
    first = topics['/skeletons'][0][1]
    count = len(first.poses) if fmt == 'pose_array' else len(first.markers)
    assert count == skeleton.source(layout).num_joints
    runs = {name: bag.analyze(source, tmp_path / f'{name}_out', fmt=fmt, stride=10,
                              joint_layout=given)
            for name, source, given in (('plain', plain, ''), ('tracker', tracker, layout))}
    assert runs['tracker']['joint_layout'] == layout
    errors = {name: np.array([r['mpjpe_mm'] for r in summary['mpjpe_mm']])
              for name, summary in runs.items()}
    print(layout, {name: e.round(1).tolist() for name, e in errors.items()})
    assert np.all(errors['tracker'] <= 1.2 * errors['plain'] + 5.0)


def test_wrong_topic_or_type_names_what_the_bag_has(walking_bag, tmp_path, capsys):
    code, err = run(capsys, 'analyze', walking_bag, '--topic', '/body_tracking_data',
                    '--output', tmp_path / 'a')
    assert code == 2 and 'no topic /body_tracking_data' in err and '/skeletons' in err
    code, err = run(capsys, 'analyze', walking_bag, '--input-format', 'k4a_markers',
                    '--output', tmp_path / 'b')
    assert code == 2 and '0 topics of visualization_msgs/msg/MarkerArray' in err
    code, err = run(capsys, 'analyze', walking_bag, '--topic', '/skeletons',
                    '--input-format', 'k4a_markers', '--output', tmp_path / 'c')
    assert code == 2 and 'is geometry_msgs/msg/PoseArray, expected ' in err


def test_existing_output_is_kept_without_force(walking_bag, tmp_path, capsys):
    out = tmp_path / 'out'
    out.mkdir()
    (out / 'report.md').write_text('earlier')
    code, err = run(capsys, 'analyze', walking_bag, '--output', out)
    assert code == 2 and '--force' in err
    assert (out / 'report.md').read_text() == 'earlier'
    code, err = run(capsys, 'make', data.DEMO_CLIP, '--output', out, '--format', 'pose_array')
    assert code == 2 and 'exists' in err
    assert sorted(p.name for p in out.iterdir()) == ['report.md']


def test_a_malformed_message_in_a_bag_is_counted_not_fatal(tmp_path):
    stream = replay.ClipStream.from_clip(data.load_cmu_clip(data.DEMO_CLIP), 'k4a_markers',
                                         1, 30.0)
    path = tmp_path / 'with_a_bad_message'
    with bag.BagWriter(path) as writer:
        for index, t in enumerate(stream.times):
            ns = bag.START_NS + int(round(t * 1e9))
            msg = stream.message(index, ns, 'world')
            writer.write('/skeletons', ns, msg)
            if index == 40:  # the same message again, cut short
                writer.writer.write(writer.connections['/skeletons'], ns + 1,
                                    serialize_message(msg)[:300])
    summary = bag.analyze(path, tmp_path / 'out', stride=10)
    assert summary['input_problems'] == {messages.MALFORMED_MESSAGE: 1}
    assert summary['input_messages'] == len(stream.times) + 1
    assert summary['forecasts'] > 0


def test_analyze_with_a_robot_reports_the_guards_warnings(walking_bag, tmp_path):
    """A robot sphere where the walker ends up: the guard warns before they arrive."""
    clip = data.load_demo_clip().joints
    end = clip[-20, JOINT_INDEX['pelvis']]
    robot = tmp_path / 'robot.yaml'
    robot.write_text('/**:\n  ros__parameters:\n'
                     f'    spheres: [{end[0]:.3f}, {end[1]:.3f}, 1.0, 0.15]\n'
                     '    stop_distance: 0.3\n    slow_distance: 1.0\n')
    out = tmp_path / 'out'
    assert bag.main(['analyze', str(walking_bag), '--output', str(out), '--stride', '2',
                     '--robot', str(robot)]) == 0
    summary = json.loads((out / 'report.json').read_text())
    collision = summary['collision']
    assert collision['robot_parts'] == 1 and collision['limits']['slow_distance'] == 1.0
    overall = collision['all']
    assert overall['events'] == 1 and overall['median_lead_s'] >= 0.4
    assert (out / bag.SEPARATION_PLOT).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert '## Collision anticipation' in (out / 'report.md').read_text()


def test_a_robot_file_without_geometry_shape_is_refused(walking_bag, tmp_path, capsys):
    robot = tmp_path / 'robot.yaml'
    robot.write_text('spheres: [1.0, 2.0]\n')
    assert bag.main(['analyze', str(walking_bag), '--output', str(tmp_path / 'out'),
                     '--robot', str(robot)]) == bag.EXIT_BAD_INPUT
    assert 'spheres need 4 numbers' in capsys.readouterr().err
