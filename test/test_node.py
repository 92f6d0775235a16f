# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The node as a process, fed real CMU motion, checked through its topics and parameters.

Two runs, each on a DDS domain of its own (domains.py): two persons (walking, washing a
window 2 m to the side) as Azure Kinect markers at 30 Hz, then one walking person as a
PoseArray at 50 Hz and at 30 Hz. Each run is recorded once by a module fixture; the tests
read the record.
"""

from pathlib import Path
import re
import signal
import subprocess
import sys
import time
from types import SimpleNamespace

from domains import domain
from geometry_msgs.msg import Point, Pose, PoseArray
import numpy as np
import pytest
from ros_helpers import (cmu_motion, continued, input_type, k4a_ticks, latest_diagnostics,
                         node_command, NodeProcess, pose_array_ticks, Probe, ros_context,
                         ros_env, START_TIMEOUT, STOP_TIMEOUT)
from visualization_msgs.msg import Marker

from symlabel_ros import skeleton as sk, up_axis
from symlabel_ros.pipeline import stamp_seconds
from symlabel_ros.resample import DT
from symlabel_ros.ros import messages

WALK = 'test/walking/walking_1.txt'
WASH = 'test/washwindow/washwindow_1.txt'
STAMP0 = 1000.0
CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'symlabel.yaml'
# A loaded test machine can stall a callback; 0.5 s keeps that from resetting histories.
PARAMETERS = {'max_gap': 0.5}


def distances_ahead(clouds, person: int, observed: np.ndarray, rate: float, start: float,
                    direction: np.ndarray):
    """Pelvis travel along direction from the last observation to the forecast's end."""
    out = []
    for cloud in clouds:
        points = messages.cloud_array(cloud)
        mine = points[(points['person'] == person) & (points['joint'] == 0)]
        if not len(mine):
            continue
        stamp = stamp_seconds(cloud.header.stamp)
        last = observed[int(round((stamp - start) * rate))][0]
        end = mine[np.argmax(mine['t'])]
        out.append(np.dot([end['x'] - last[0], end['y'] - last[1]], direction[:2]))
    return np.array(out)


def walking_direction(walk: np.ndarray) -> np.ndarray:
    step = walk[-1, 0] - walk[0, 0]
    step[2] = 0.0
    return step / np.linalg.norm(step)


def assert_forecast_every(stamps: np.ndarray, period: float, input_rate: float):
    """
    Forecasts come ``period`` s of input apart, by stamp, wherever the node kept up.

    A loaded machine can make the node skip forecasts (it forecasts the newest input
    first): then they are a whole number of periods apart. Each is stamped with an input's
    stamp, so within one input interval of that grid. Nothing here reads the wall clock.
    """
    intervals = np.diff(stamps)
    periods = np.round(intervals / period)
    off_grid = float(np.abs(intervals - periods * period).max())
    assert periods.min() >= 1, f'forecasts {intervals.min():.3f} s apart, period {period} s'
    assert off_grid <= 1.0 / input_rate + 1e-6, f'{off_grid:.3f} s off the {period} s grid'
    assert (periods == 1).any(), f'no two forecasts one period apart: {intervals.round(3)}'


def stamps_of(clouds, person: int) -> np.ndarray:
    return np.array([stamp_seconds(c.header.stamp) for c in clouds
                     if person in set(messages.cloud_array(c)['person'])])


@pytest.fixture(scope='module')
def k4a_run(cmu_root):
    """
    Run two persons at 30 Hz for 3 s, one more for 1.5 s, then 1.5 s at horizon 0.5 s.

    The node reads the shipped config/symlabel.yaml, then the overrides.
    """
    rate = 30.0
    walk = continued(cmu_motion(cmu_root, WALK, rate), int(6.0 * rate))
    wash = cmu_motion(cmu_root, WASH, rate)[:int(3.0 * rate)] + [0.0, 2.0, 0.0]
    ticks = k4a_ticks({1: walk, 2: wash}, rate, STAMP0)
    split = int(4.5 * rate)
    run = SimpleNamespace(rate=rate, walk=walk, wash=wash)
    with ros_context(domain(0)) as context:
        node = NodeProcess(domain(0), dict(PARAMETERS, predict_every=25),
                           params_file=CONFIG)
        probe = Probe(context, input_type('k4a_markers'))
        try:
            probe.wait_for_node(node)
            run.label_names, run.history = probe.get_parameters('label_names', 'history')
            run.started = time.monotonic()
            probe.publish_paced(ticks[:split], rate)
            run.horizon_set = probe.set_parameters(horizon=0.5)
            run.changed = time.monotonic()
            probe.publish_paced(ticks[split:], rate)
            run.refusals = {
                'range': probe.set_parameters(horizon=5.0)[0],
                'callback': probe.set_parameters(horizon=0.1)[0],
                'read_only': probe.set_parameters(history=10)[0],
            }
            run.horizon_now = probe.get_parameters('horizon')[0]
            run.markers_off = probe.set_parameters(publish_markers=False)[0]
            probe.spin_for(0.5)
        finally:
            run.exit_code = node.stop()
            run.log = node.output()
            run.received = probe.received
            run.probe = probe
            probe.close()
    return run


def clouds_between(run, first: float, last: float):
    return [c for a, c in run.received['points']
            if first <= stamp_seconds(c.header.stamp) - STAMP0 <= last]


def test_forecasts_come_for_every_person_at_the_expected_rate(k4a_run):
    # predict_every 25 at the internal 50 Hz: 2 forecasts a second per person.
    clouds = clouds_between(k4a_run, 1.0, 3.0)
    for person in (1, 2):
        stamps = stamps_of(clouds, person)
        assert len(stamps) >= 3, k4a_run.log
        print(f'k4a person {person}: {len(stamps)} forecasts, '
              f'{1.0 / np.median(np.diff(stamps)):.2f} Hz by stamp')
        assert_forecast_every(stamps, 25 * DT, k4a_run.rate)


def test_point_cloud_layout_persons_and_times(k4a_run):
    cloud = clouds_between(k4a_run, 1.5, 2.9)[-1]
    assert [f.name for f in cloud.fields] == ['x', 'y', 'z', 't', 'person', 'joint', 'label']
    assert cloud.header.frame_id == 'depth_camera_link'
    stamp = stamp_seconds(cloud.header.stamp) - STAMP0
    # Stamped with an observation's stamp: one of the 30 Hz input stamps.
    assert stamp * 30.0 == pytest.approx(round(stamp * 30.0), abs=1e-3)
    points = messages.cloud_array(cloud)
    assert set(points['person']) == {1, 2}
    # Each person's current pose (t <= 0), then 50 forecast frames.
    assert len(points) == 2 * 51 * 17
    for person in (1, 2):
        times = np.unique(points['t'][points['person'] == person])
        assert len(times) == 51 and times[0] <= 0.0 < times[1]
        np.testing.assert_allclose(np.diff(times), DT, atol=1e-5)
        assert 1.0 - DT - 1e-5 <= times[-1] <= 1.0 + 1e-5
    assert set(points['label']) <= set(range(len(k4a_run.label_names)))
    assert np.all(np.isfinite(points['x']))


def test_walking_persons_forecast_moves_forward(k4a_run):
    direction = walking_direction(k4a_run.walk[:90])
    ahead = distances_ahead(clouds_between(k4a_run, 1.0, 2.9), 1, k4a_run.walk,
                            k4a_run.rate, STAMP0, direction)
    print(f'walking forecast: pelvis {np.median(ahead):.2f} m ahead in 1 s '
          '(the clip walks 1.27 m/s)')
    assert np.median(ahead) > 0.4
    standing = distances_ahead(clouds_between(k4a_run, 1.0, 2.9), 2, k4a_run.wash,
                               k4a_run.rate, STAMP0, direction)
    assert np.median(np.abs(standing)) < np.median(ahead) - 0.2


def test_trajectory_has_a_point_per_future_frame(k4a_run):
    trajectories = [m for a, m in k4a_run.received['trajectory']
                    if a < k4a_run.changed and len(m.joint_names) == 34]
    assert trajectories
    msg = trajectories[-1]
    assert msg.joint_names[0] == '1/pelvis' and msg.joint_names[17] == '2/pelvis'
    assert len(msg.points) == 50 and len(msg.points[0].transforms) == 34
    ahead = [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points]
    np.testing.assert_allclose(np.diff(ahead), DT, atol=1e-6)
    assert msg.header.frame_id == 'depth_camera_link'


def test_labels_are_readable_lines_naming_label_names(k4a_run):
    names = '|'.join(re.escape(n) for n in k4a_run.label_names)
    line = re.compile(rf'^(\d+): ({names})( -> ({names}) in \d+\.\d\d s)*$')
    texts = [m.data for _, m in k4a_run.received['labels']]
    assert texts
    persons = set()
    for text in texts:
        for row in text.splitlines():
            match = line.match(row)
            assert match, row
            persons.add(int(match.group(1)))
    assert persons == {1, 2}


def marker_arrays(run):
    return [m for _, m in run.received['markers']]


def test_marker_namespaces_and_ids_are_stable(k4a_run):
    layouts = set()
    for array in marker_arrays(k4a_run):
        added = {(m.ns, m.id) for m in array.markers if m.action == Marker.ADD}
        for ns, mid in added:
            assert ns in ('observed', 'forecast', 'label')
            assert mid // 10 in (1, 2)
        if {mid // 10 for _, mid in added} == {1, 2}:
            layouts.add(frozenset(added))
    # Every two-person array at horizon 1 s: the same 2 x (observed, 3 forecasts, label).
    assert len(layouts) == 1
    assert len(next(iter(layouts))) == 2 * 5


def test_vanished_person_markers_are_deleted(k4a_run):
    arrays = marker_arrays(k4a_run)
    deletes = [i for i, a in enumerate(arrays)
               if any(m.action == Marker.DELETE and (m.ns, m.id) == ('observed', 20)
                      for m in a.markers)]
    assert deletes, 'the washing person left at 3 s but its markers stayed'
    later = arrays[deletes[0]:]
    assert not any(m.action == Marker.ADD and m.id // 10 == 2 for a in later for m in a.markers)
    assert any(m.action == Marker.ADD and m.id // 10 == 1 for a in later for m in a.markers)


def test_turning_markers_off_clears_them(k4a_run):
    assert k4a_run.markers_off.successful
    last = marker_arrays(k4a_run)[-1]
    assert [m.action for m in last.markers] == [Marker.DELETEALL]


def test_horizon_changes_at_run_time(k4a_run):
    assert k4a_run.horizon_set[0].successful
    assert k4a_run.horizon_now == 0.5
    after = [c for a, c in k4a_run.received['points'] if a > k4a_run.changed + 0.3]
    assert after
    for cloud in after:
        points = messages.cloud_array(cloud)
        assert len(np.unique(points['t'])) == 1 + 25
        assert points['t'].max() <= 0.5 + 1e-5


def test_invalid_parameter_values_are_refused_with_a_reason(k4a_run):
    refusals = k4a_run.refusals
    assert not refusals['range'].successful and 'horizon' in refusals['range'].reason
    assert not refusals['callback'].successful
    assert 'predict_every' in refusals['callback'].reason
    assert not refusals['read_only'].successful


def test_diagnostics_report_rates_latency_and_persons(k4a_run):
    # Reports while both persons were in view (the second leaves at 3 s). Each report
    # covers about a second, so one stall of a busy machine can empty one of them: the
    # checks read all of them.
    during = [m for a, m in k4a_run.received['diagnostics']
              if k4a_run.started + 1.0 < a < k4a_run.started + 3.5]
    assert during
    reports = [{kv.key: kv.value for kv in m.status[0].values} for m in during]
    print('k4a diagnostics: ' + ', '.join(f'{k} {v}' for k, v in reports[-1].items()))
    # Messages per second of arrival: 30 Hz, not ~1900 (markers counted one by one). A
    # loaded machine delivers in bursts, so the bounds only tell those two apart.
    assert 10.0 <= max(float(r['input_rate_hz']) for r in reports) <= 200.0
    assert max(int(r['tracked_persons']) for r in reports) == 2
    assert max(float(r['forecasts_per_s']) for r in reports) > 1.0
    last = reports[-1]
    assert float(last['inference_latency_p99_ms']) >= float(
        last['inference_latency_median_ms']) > 0.0
    assert during[-1].status[0].name == 'symlabel: forecaster'


def test_node_stops_cleanly_on_sigint(k4a_run):
    assert k4a_run.exit_code == 0, k4a_run.log


@pytest.fixture(scope='module')
def pose_array_run(cmu_root):
    """One walking person as a PoseArray: 2.5 s at 50 Hz, then 2 s at 30 Hz."""
    fast = continued(cmu_motion(cmu_root, WALK, 50.0), 125)
    slow = continued(cmu_motion(cmu_root, WALK, 30.0), 200)[76:136]
    run = SimpleNamespace()
    with ros_context(domain(1)) as context:
        node = NodeProcess(domain(1),
                           dict(PARAMETERS, input_format='pose_array', predict_every=10))
        # Only what these tests read: markers and trajectories (built only when someone
        # listens) would add load that this rate check is not about.
        probe = Probe(context, input_type('pose_array'), ('points', 'diagnostics'))
        try:
            probe.wait_for_node(node)
            run.started = time.monotonic()
            probe.publish_paced(pose_array_ticks(fast, 50.0, STAMP0), 50.0)
            run.slow_from = time.monotonic()
            # The same walk goes on at 30 Hz from where the 50 Hz part ended (2.5 s).
            probe.publish_paced(pose_array_ticks(slow, 30.0, STAMP0 + 2.5 + 1 / 30), 30.0)
            probe.spin_for(0.3)
            run.diagnostics = latest_diagnostics(probe)
        finally:
            run.exit_code = node.stop()
            run.log = node.output()
            run.received = probe.received
            probe.close()
    return run


@pytest.mark.parametrize('first, last, rate', [(1.0, 2.48, 50.0), (2.7, 4.5, 30.0)])
def test_pose_array_forecasts_at_50_and_30_hz_input(pose_array_run, first, last, rate):
    clouds = [c for _, c in pose_array_run.received['points']
              if first <= stamp_seconds(c.header.stamp) - STAMP0 <= last]
    stamps = stamps_of(clouds, 0)
    # predict_every 10: 5 forecasts a second whatever the input rate.
    assert len(stamps) >= 4, pose_array_run.log
    print(f'pose_array at {rate:.0f} Hz: {len(stamps)} forecasts, '
          f'{1.0 / np.median(np.diff(stamps)):.2f} Hz by stamp')
    assert_forecast_every(stamps, 10 * DT, rate)
    for cloud in clouds:
        points = messages.cloud_array(cloud)
        assert set(points['person']) == {0}
        times = np.unique(points['t'])
        assert len(times) == 1 + 50
        np.testing.assert_allclose(np.diff(times), DT, atol=1e-5)


def test_pose_array_run_is_clean(pose_array_run):
    assert pose_array_run.exit_code == 0, pose_array_run.log
    rejected = {k: v for k, v in pose_array_run.diagnostics.items()
                if k in ('stamp_backwards', 'stamp_duplicate', 'gap_reset', 'wrong_joint_count',
                         'nan_joints_dropped', 'malformed_message')}
    assert set(rejected.values()) == {'0'}, pose_array_run.diagnostics


@pytest.fixture(scope='module')
def camera_run(cmu_root):
    """
    One person walking, seen by an Azure Kinect in its optical frame, 2.5 s at 30 Hz.

    Twice: up_axis auto, then the default z (which must say the frame is not z up).
    """
    rate = 30.0
    world = continued(cmu_motion(cmu_root, WALK, rate), int(4.0 * rate))
    seen = up_axis.optical_view(world)
    ticks = k4a_ticks({1: seen[:int(2.5 * rate)]}, rate, STAMP0)
    run = SimpleNamespace(rate=rate, seen=seen)
    for axis in ('auto', 'z'):
        setattr(run, axis, paced_run(domain(0), dict(PARAMETERS, predict_every=10,
                                                     up_axis=axis), ticks, rate))
    return run


def paced_run(domain_id: int, parameters: dict, ticks, rate: float,
              outputs=None) -> SimpleNamespace:
    """Feed the node ``ticks`` at ``rate``; its exit code, log, outputs, last diagnostics."""
    kind = type(ticks[0][0])
    with ros_context(domain_id) as context:
        node = NodeProcess(domain_id, parameters)
        probe = Probe(context, kind) if outputs is None else Probe(context, kind, outputs)
        diagnostics = {}
        try:
            probe.wait_for_node(node)
            probe.publish_paced(ticks, rate)
            probe.spin_for(0.5)
            diagnostics = latest_diagnostics(probe)
        finally:
            run = SimpleNamespace(exit_code=node.stop(), log=node.output(),
                                  received=probe.received, diagnostics=diagnostics)
            probe.close()
    return run


def pelvis_errors_at_1s(run, clouds) -> np.ndarray:
    """
    Distance of the forecast's last pelvis (about 1 s ahead) from where the person then was.

    Times ahead count from the header stamp, and the 50 Hz grid need not meet it, so the
    last point lies up to a frame short of 1 s: the truth is read at its own time.
    """
    out = []
    for cloud in clouds:
        points = messages.cloud_array(cloud)
        pelvis = points[points['joint'] == 0]
        end = pelvis[np.argmax(pelvis['t'])]
        then = run.seen[int(round((stamp_seconds(cloud.header.stamp) - STAMP0 + end['t'])
                                  * run.rate))][0]
        out.append(np.linalg.norm([end['x'] - then[0], end['y'] - then[1],
                                   end['z'] - then[2]]))
    return np.array(out)


def test_up_axis_auto_forecasts_a_camera_frame_where_the_person_goes(camera_run):
    auto = camera_run.auto
    assert auto.exit_code == 0, auto.log
    clouds = [c for _, c in auto.received['points'] if len(c.data)]
    assert clouds and {c.header.frame_id for c in clouds} == {up_axis.K4A_FRAME_ID}
    errors = pelvis_errors_at_1s(camera_run, clouds)
    print(f'camera frame, up_axis auto: pelvis 1 s ahead {np.median(errors):.3f} m off')
    assert np.median(errors) < 0.25   # the walk covers 1.27 m in that second
    assert auto.diagnostics['input_not_z_up'] == '0'


def test_a_camera_frame_with_up_axis_z_is_said_and_counted(camera_run):
    plain = camera_run.z
    assert plain.exit_code == 0, plain.log
    assert int(plain.diagnostics['input_not_z_up']) > 0
    assert 'up_axis:=auto' in plain.log and 'Traceback' not in plain.log
    errors = pelvis_errors_at_1s(camera_run, [c for _, c in plain.received['points']
                                              if len(c.data)])
    assert np.median(errors) > 0.5   # forecast as if y were up: what the warning is for


def test_a_coco17_pose_array_is_forecast_where_the_person_goes(cmu_root):
    """A tracker without pelvis or spine (joint_layout coco17), 2.5 s at 30 Hz."""
    rate = 30.0
    layout = sk.source('coco17')   # the limbs as they are, the face at the head
    coco = layout.from_canonical(continued(cmu_motion(cmu_root, WALK, rate), int(4.0 * rate)))
    run = SimpleNamespace(rate=rate, seen=layout.to_canonical(coco))
    ticks = [[PoseArray(header=messages.make_header('map', STAMP0 + i / rate),
                        poses=[Pose(position=Point(x=x, y=y, z=z)) for x, y, z in frame])]
             for i, frame in enumerate(coco[:int(2.5 * rate)].tolist())]
    fed = paced_run(domain(1), dict(PARAMETERS, input_format='pose_array',
                                    joint_layout='coco17', predict_every=10),
                    ticks, rate, ('points', 'diagnostics'))
    assert fed.exit_code == 0, fed.log
    clouds = [c for _, c in fed.received['points'] if len(c.data)]
    assert clouds, fed.log
    errors = pelvis_errors_at_1s(run, clouds)
    print(f'coco17 PoseArray: pelvis 1 s ahead {np.median(errors):.3f} m off')
    assert np.median(errors) < 0.25   # the walk covers 1.27 m in that second
    assert fed.diagnostics['wrong_joint_count'] == '0'


def test_bad_start_up_settings_exit_with_a_clear_reason(tmp_path):
    broken = tmp_path / 'broken.pt'
    broken.write_text('not a model')
    cases = {
        'model file not found': {'model_path': str(tmp_path / 'missing.pt')},
        'cannot read model file': {'model_path': str(broken)},
        'engine must be one of': {'engine': 'onnx'},
        'is longer than horizon': {'horizon': 0.2, 'predict_every': 20},
        'up_axis must be one of': {'up_axis': 'x'},
        'joint_layout must be empty or one of': {'joint_layout': 'openpose25'},
    }
    processes = {reason: subprocess.Popen(node_command(parameters),
                                          env=ros_env(domain(2)), stdout=subprocess.PIPE,
                                          stderr=subprocess.STDOUT, text=True)
                 for reason, parameters in cases.items()}
    for reason, process in processes.items():
        output, _ = process.communicate(timeout=START_TIMEOUT)
        assert process.returncode == 1, output
        assert reason in output
        assert 'Traceback' not in output, output


def test_a_missing_params_file_is_a_clear_refusal(tmp_path):
    command = node_command({}, params_file=tmp_path / 'missing.yaml')
    result = subprocess.run(command, env=ros_env(domain(2)), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, timeout=START_TIMEOUT)
    assert result.returncode == 1, result.stdout
    assert 'cannot start' in result.stdout and 'params file' in result.stdout
    assert 'Traceback' not in result.stdout, result.stdout


@pytest.mark.parametrize('delay', [0.3, 1.0, 2.0, 4.0])
def test_ctrl_c_at_any_moment_of_start_up_ends_without_a_traceback(delay):
    # The console script's entry point (setup.py), as every test starts the node.
    assert 'symlabel_ros.ros.node_main' in node_command({})
    process = subprocess.Popen(node_command({}), env=ros_env(domain(2)), stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    time.sleep(delay)  # into the imports, the model load or the running node
    process.send_signal(signal.SIGINT)
    output, _ = process.communicate(timeout=START_TIMEOUT)
    print(f'SIGINT after {delay} s: exit {process.returncode}: {output.strip()[-80:]}')
    assert 'Traceback' not in output, output
    if process.returncode == 1:
        assert 'cannot start: interrupted' in output
    else:
        assert process.returncode == 0 and 'forecasting' in output


def test_ctrl_c_during_the_imports_ends_the_process_without_raising():
    """
    Nothing can catch or convert the start-up handler's exit.

    Raised inside an extension module's initialisation, an exit became rclpy's ImportError
    (a traceback) or, thrown through torch's C++ frames, an abort (SIGABRT).
    """
    code = ('import os, signal, time\n'
            'from symlabel_ros.ros import node_main\n'
            'signal.signal(signal.SIGINT, node_main._interrupted)\n'
            'try:\n'
            '    os.kill(os.getpid(), signal.SIGINT)\n'
            '    time.sleep(10)\n'
            'except BaseException as error:\n'
            '    print("caught", type(error).__name__)\n')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=START_TIMEOUT)
    assert done.returncode == 1 and 'caught' not in done.stdout, done.stdout
    assert done.stderr.strip() == '[FATAL] [symlabel]: cannot start: interrupted'


def _interrupting(ticks, process, at: int):
    """Yield the ticks, with one SIGINT (as Ctrl-C sends it) to ``process`` before tick ``at``."""
    for i, batch in enumerate(ticks):
        if i == at:
            process.send_signal(signal.SIGINT)
        yield batch


def test_ctrl_c_while_input_streams_exits_cleanly(cmu_root):
    """Ctrl-C lands while skeletons are taken and forecasts published: exit 0, no traceback."""
    walk = continued(cmu_motion(cmu_root, WALK, 50.0), 150)
    ticks = k4a_ticks({b: walk + [0.0, 1.5 * b, 0.0] for b in range(8)}, 50.0, STAMP0)
    for attempt in range(4):
        with ros_context(domain(2)) as context:
            node = NodeProcess(domain(2), PARAMETERS)
            probe = Probe(context, input_type('k4a_markers'))
            try:
                probe.wait_for_node(node)
                # 8 persons at 500 messages a second: the signal lands amid takes.
                probe.publish_paced(_interrupting(ticks, node.process, 100), 500.0)
                node.process.wait(STOP_TIMEOUT)
            finally:
                exit_code, output = node.stop(), node.output()
                probe.close()
        assert 'Traceback' not in output, f'attempt {attempt}: {output}'
        assert exit_code == 0, f'attempt {attempt}: {output}'
