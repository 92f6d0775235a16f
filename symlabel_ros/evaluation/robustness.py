# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The robustness protocol of ``symlabel_eval --protocol robust``.

Robots meet other people, other trackers and other frames than CMU's one body and one
floor. This protocol takes the windows of the strided test protocol and applies one
change at a time (``TRANSFORMS``): the floor moved, the frame moved and turned, a
tilted sensor, smaller and larger bodies, other bone lengths, the Human3.6M S1 body,
other trackers' joint placement and COCO-17 keypoints, tracker jitter, a 30 Hz tracker
with jittered stamps, dropped frames, people standing idle (through white and through
slowly varying tracker error) and people who have just started to move, a camera's own
frame; then another rig and person, the
body, placement, tilt, floor and tracker changes all at once. Every method forecasts
every changed window; each row is scored as the strided protocol is, beside the
unchanged split.
Errors of scaled bodies are scaled back, so that a body 0.7 times the size counts at
the reference size.
"""

from dataclasses import dataclass, replace
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from symlabel_ros import augment, body, mocap, skeleton, up_axis
from symlabel_ros.resample import RATE_HZ
from symlabel_ros.skeleton import bone_lengths, BONES

SEED = 0


@dataclass(frozen=True)
class Change:
    """
    One change of the test windows.

    ``apply(windows, observed, rng)`` returns changed world windows [N, F, 17, 3];
    ``input_only`` changes only what the method observes (the truth stays clean);
    ``scale`` is the factor the change scales bodies by (errors are divided by it);
    ``limit`` the largest ratio of the 1 s error to the unchanged split's that the
    generalisation issue allows (None: reported, no target). ``steps``: the changes
    ``apply`` makes one after the other (a whole rig), the person's first, then the
    tracker's input-only ones, which the truth does not get. ``up_from_people``: the
    method forecasts in the frame that the people's up (``up_axis.UpEstimate``) turns
    upright, as the node does with ``up_axis`` auto.
    """

    name: str
    apply: Callable
    input_only: bool = False
    scale: float = 1.0
    kind: str = 'body'       # frame, body, noise, idle, onset or rig
    limit: Optional[float] = None
    steps: Tuple['Change', ...] = ()
    up_from_people: bool = False

    @property
    def keeps_motion(self) -> bool:
        """Whether the person still does what the unchanged window shows (not idle, onset)."""
        return self.kind not in ('idle', 'onset')


FRAME_LIMIT, BODY_LIMIT = 1.01, 1.10


def _shift(dz: float = 0.0, dxy=(0.0, 0.0), yaw_deg: float = 0.0):
    def apply(windows, observed, rng):
        about = np.zeros((len(windows), 3))
        turned = augment.rotate(windows, np.tile([0.0, 0.0, 1.0], (len(windows), 1)),
                                np.full(len(windows), np.radians(yaw_deg)), about)
        return turned + np.array([dxy[0], dxy[1], dz])
    return apply


def _tilt(degrees: float):
    def apply(windows, observed, rng):
        return augment.tilt(windows, degrees, rng, augment.anchor(windows, observed - 1))
    return apply


def _scale(factor: float):
    def apply(windows, observed, rng):
        return augment.scale_body(windows, factor, augment.anchor(windows, observed - 1))
    return apply


def _bones(share: float):
    def apply(windows, observed, rng):
        signs = rng.choice([-1.0, 1.0], (len(windows), len(BONES)))
        return augment.scale_bones(windows, 1.0 + share * signs)
    return apply


def _h36m_body(skeleton_json):
    def apply(windows, observed, rng):
        return body.with_bones(windows, h36m_bones(skeleton_json))
    return apply


def h36m_bones(skeleton_json) -> np.ndarray:
    """Return the canonical bone lengths [16] (m) of the Human3.6M S1 body."""
    tree = mocap.h36m_tree(skeleton_json)
    rest = mocap.forward_kinematics(np.zeros((1, tree.columns)), tree)
    return bone_lengths(mocap.tree_to_canonical(rest, tree))[0]


def _camera(windows, observed, rng):
    return up_axis.optical_view(windows)


class _Upright:
    """A method that forecasts in the frame ``rotation`` turns upright (up_axis auto)."""

    def __init__(self, method, rotation: np.ndarray):
        self.method, self.rotation = method, rotation

    def __getattr__(self, name):
        return getattr(self.method, name)

    def forecast(self, history, horizon_frames: int, warmup=None):
        return up_axis.forecast_upright(self.method, history, horizon_frames, warmup,
                                        self.rotation)


def _up_rotation(observed: np.ndarray) -> np.ndarray:
    """Return the rotation upright by every observed window (the settled estimate)."""
    estimate = up_axis.UpEstimate(time_constant=np.inf)
    for k in range(observed.shape[1]):   # each window a person, its frames at 50 Hz
        estimate.add(k / RATE_HZ, dict(enumerate(observed[:, k])))
    return up_axis.rotation_to_z(estimate.up)


def _keypoints(layout: str):
    """Draw a tracker's keypoints on the body and read them back as the node does."""
    source = skeleton.source(layout)

    def apply(windows, observed, rng):
        return source.to_canonical(source.from_canonical(windows))
    return apply


def _pelvis_lower(metres: float):
    """Lower the pelvis, as a tracker that puts it nearer the hips than CMU does."""
    def apply(windows, observed, rng):
        out = np.array(windows, dtype=float)
        out[..., skeleton.JOINT_INDEX['pelvis'], 2] -= metres
        return out
    return apply


def _placement(sigma_m: float):
    def apply(windows, observed, rng):
        return augment.misplace(windows, sigma_m, rng)
    return apply


def _jitter(sigma_m: float):
    def apply(windows, observed, rng):
        return augment.jitter_observed(windows, observed, sigma_m, rng)
    return apply


def _tracker(rate_hz: float, stamp_jitter_s: float, drop_share: float = 0.0):
    def apply(windows, observed, rng):
        return augment.resampled_input(windows, observed, rate_hz, stamp_jitter_s, rng,
                                       drop_share)
    return apply


def _idle(sway_m: float):
    def apply(windows, observed, rng):
        return augment.hold_still(windows, observed - 1, sway_m, rng)
    return apply


def _noisy_idle(sway_m: float, jitter_m: float):
    """Idle people seen through a noisy tracker: (noisy history, clean truth) windows."""
    def apply(windows, observed, rng):
        still = augment.hold_still(windows, observed - 1, sway_m, rng)
        still[:, :observed] = augment.jitter(still[:, :observed], jitter_m, rng)
        return still
    return apply


def _drifting_idle(sway_m: float, sigma_m: float, tau_s: float):
    """Idle people through a tracker whose error varies slowly (history and truth alike)."""
    def apply(windows, observed, rng):
        return augment.drift(augment.hold_still(windows, observed - 1, sway_m, rng),
                             sigma_m, tau_s, rng)
    return apply


def _onset(moving_s: float):
    def apply(windows, observed, rng):
        return augment.start_moving(windows, observed, moving_s)
    return apply


def transforms(h36m_skeleton: Optional[str] = None) -> Sequence[Change]:
    """List the changes of the protocol in report order (H3.6M's body if given)."""
    out = [
        Change('floor +1.0 m', _shift(dz=1.0), kind='frame', limit=FRAME_LIMIT),
        Change('floor -1.0 m', _shift(dz=-1.0), kind='frame', limit=FRAME_LIMIT),
        Change('moved 5 m, turned 90 deg', _shift(dxy=(5.0, -2.0), yaw_deg=90.0),
               kind='frame', limit=FRAME_LIMIT),
        Change('tilted 5 deg', _tilt(5.0), limit=BODY_LIMIT),
        Change('body scale 0.7', _scale(0.7), scale=0.7, limit=BODY_LIMIT),
        Change('body scale 1.15', _scale(1.15), scale=1.15, limit=BODY_LIMIT),
        Change('each bone +-15 %', _bones(0.15), limit=BODY_LIMIT),
        Change('joint placement (3 cm)', _placement(0.03)),
        Change('pelvis 8 cm lower (a tracker that puts it nearer the hips)',
               _pelvis_lower(0.08)),
        Change('COCO-17 keypoints (pelvis, spine, neck built on the hip-shoulder line)',
               _keypoints('coco17')),
        Change('jitter 15 mm (history)', _jitter(0.015), input_only=True, kind='noise',
               limit=BODY_LIMIT),
        Change('30 Hz input, 5 ms stamp jitter', _tracker(30.0, 0.005), input_only=True,
               kind='noise'),
        Change('10 % of the frames dropped', _tracker(RATE_HZ, 0.0, 0.1), input_only=True,
               kind='noise'),
        Change('idle (held pose, 5 mm sway)', _idle(0.005), kind='idle'),
        Change('idle (held pose, 2 cm sway, 5 mm jitter)', _noisy_idle(0.02, 0.005),
               kind='idle'),
        Change('idle (held pose, 2 cm sway, 10 mm slow tracker drift)',
               _drifting_idle(0.02, 0.01, 0.2), kind='idle'),
        Change('starts moving 0.1 s before now', _onset(0.1), kind='onset'),
        Change("a camera's optical frame, 6 deg down (up_axis auto)", _camera, kind='frame',
               up_from_people=True),
    ]
    if h36m_skeleton:
        out.insert(7, Change('H3.6M S1 body', _h36m_body(h36m_skeleton)))
    return out + [_rig(out)]


def _rig(changes: Sequence[Change]) -> Change:
    """Another rig and person at once: a body, joint placement, tilt, floor, 30 Hz, jitter."""
    named = {change.name: change for change in changes}
    person = named.get('H3.6M S1 body', named['each bone +-15 %'])
    steps = tuple(named[name] for name in (
        'joint placement (3 cm)', 'tilted 5 deg', 'floor +1.0 m', 'jitter 15 mm (history)',
        '30 Hz input, 5 ms stamp jitter'))
    steps = (person,) + steps
    return Change(f'all at once ({person.name}, 3 cm placement, 5 deg tilt, floor +1 m, '
                  '15 mm jitter, 30 Hz)', _in_turn(steps), kind='rig', steps=steps)


def _in_turn(steps: Sequence[Change]) -> Callable:
    """Apply the changes one after the other: the windows as the method sees them."""
    def apply(windows, observed, rng):
        for step in steps:
            windows = step.apply(windows, observed, rng)
        return windows
    return apply


def changed_windows(change: Change, observed: np.ndarray, future: np.ndarray,
                    seed: int = SEED):
    """Apply a change to test windows: (observed, future) as the method and score see them."""
    t, rng = observed.shape[1], np.random.default_rng(seed)
    steps = change.steps or (change,)
    # What the person does and where changes the truth too; what the tracker makes of it
    # only what the method sees.
    person = _in_turn([step for step in steps if not step.input_only])
    tracker = _in_turn([step for step in steps if step.input_only])
    truth = person(np.concatenate([observed, future], axis=1), t, rng)
    return tracker(truth, t, rng)[:, :t], truth[:, t:]


def scaled_back(joints: np.ndarray, observed: np.ndarray, change: Change) -> np.ndarray:
    """Undo a change's body scale about the last observed pelvis on the floor."""
    if change.scale == 1.0:
        return joints
    about = augment.anchor(observed, observed.shape[1] - 1)
    return augment.scale_body(joints, 1.0 / change.scale, about)


def run(test_set, methods: Dict[str, object], forecast, score,
        h36m_skeleton: Optional[str] = None, log=None, seed: int = SEED,
        score_labels=None) -> Dict:
    """
    Score every method on every change; ``forecast`` and ``score`` are the evaluation's.

    ``forecast(method, observed, horizon)`` returns the outputs of ``forecast_batched``;
    ``score_labels(name, outputs, change, windows)``, where given, scores a method's labels
    under a change (``windows``: the changed windows as scored, scaled back) or returns None.
    ``seed`` draws the random changes (jitter, bone signs, sway...). Returns {change
    name: {'kind', 'methods': {method: score entry}}}, the unchanged split first (as
    'none').
    """
    rows = {}
    for change in [Change('none', lambda w, o, r: w, kind='none')] + list(
            transforms(h36m_skeleton)):
        observed, truth = changed_windows(change, test_set.observed, test_set.future, seed)
        rotation = _up_rotation(observed) if change.up_from_people else None
        # Scored upright (the feet's floor is along up), as scaled bodies are scaled back.
        back = _scoring_view(observed, change, rotation)
        changed = replace(test_set, observed=back(observed), future=back(truth))
        entries = {}
        for name, method in methods.items():
            if rotation is not None:
                method = _Upright(method, rotation)
            outputs = forecast(method, observed, test_set.protocol.future_frames)
            entries[name], _ = score(back(outputs['poses']), changed)
            labels = None if score_labels is None else score_labels(
                name, outputs, change, np.concatenate([changed.observed, changed.future], 1))
            if labels is not None:
                entries[name]['labels'] = labels
        rows[change.name] = {'kind': change.kind, 'limit': change.limit, 'methods': entries}
        if log is not None:
            log(f'robust: {change.name} done')
    return rows


def _scoring_view(observed: np.ndarray, change: Change, rotation: Optional[np.ndarray]):
    """Return what scores a change's windows: scaled back, turned upright where it was."""
    def view(joints):
        joints = scaled_back(joints, observed, change)
        return joints if rotation is None else up_axis.upright(joints, rotation)
    return view


def ratios(rows: Dict, method: str, frame: str, index: int = -1) -> Dict[str, float]:
    """Each change's error at horizon ``index`` divided by the unchanged split's."""
    base = rows['none']['methods'][method][frame][index]
    return {name: row['methods'][method][frame][index] / base
            for name, row in rows.items() if name != 'none'}
