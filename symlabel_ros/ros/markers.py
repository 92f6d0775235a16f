# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
RViz markers of observed and forecast skeletons and their labels.

Every person owns the ids ``person_id * 10 + k`` in the namespaces ``observed``,
``forecast`` (k = horizon slot) and ``label``, so a person's markers are replaced in
place each cycle and can be deleted by id when the person vanishes.
"""

from typing import List, Sequence

import numpy as np
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from symlabel_ros.resample import DT
from symlabel_ros.ros.marker_cdr import MarkerSpec, write_marker_array
from symlabel_ros.skeleton import BONES, JOINT_INDEX, LEFT_JOINTS, RIGHT_JOINTS

NS_OBSERVED, NS_FORECAST, NS_LABEL = 'observed', 'forecast', 'label'
IDS_PER_PERSON = 10
# Forecast skeletons drawn at these times ahead (s), cut at the horizon, plus the horizon.
HORIZONS = (0.25, 0.5, 1.0, 2.0, 3.0)
FORECAST_SLOTS = len(HORIZONS) + 1
LINE_WIDTH = 0.02
TEXT_HEIGHT = 0.12
TEXT_ABOVE_HEAD = 0.3

_LEFT = (0.1, 0.3, 1.0, 1.0)
_RIGHT = (1.0, 0.15, 0.1, 1.0)
_CENTRE = (0.7, 0.3, 0.8, 1.0)
_TEXT = (1.0, 1.0, 1.0, 1.0)


def _side_colour(child: int):
    if child in LEFT_JOINTS:
        return _LEFT
    return _RIGHT if child in RIGHT_JOINTS else _CENTRE


# Each bone's colour at both of its ends ([32, 4]: a LINE_LIST colours every point).
_BONE_COLOURS = np.repeat([_side_colour(child) for _, child in BONES], 2, axis=0)
_BONE_ENDS = np.array(BONES).ravel()


def marker_id(person_id: int, slot: int = 0) -> int:
    return person_id * IDS_PER_PERSON + slot


def forecast_horizons(horizon: float) -> List[float]:
    """Return the times ahead (s) at which forecast skeletons are drawn."""
    return [h for h in HORIZONS if h < horizon - DT / 2] + [horizon]


def _lines(ns: str, mid: int, joints: np.ndarray, colours: np.ndarray) -> MarkerSpec:
    return MarkerSpec(ns, mid, Marker.LINE_LIST, Marker.ADD, scale=(LINE_WIDTH, 0.0, 0.0),
                      points=joints[_BONE_ENDS], colors=colours)


def _forecast_colour(k: int, count: int) -> np.ndarray:
    """Yellow for the nearest forecast skeleton to green for the farthest ([32, 4])."""
    share = k / max(count - 1, 1)
    return np.tile([1.0 - share, 1.0, 0.0, 0.8], (len(_BONE_ENDS), 1))


def person_markers(person_id: int, observed: np.ndarray, forecast: np.ndarray,
                   horizon: float, text: str) -> List[MarkerSpec]:
    """Observed [17, 3] and forecast [H, 17, 3] skeletons of one person and its label."""
    markers = [_lines(NS_OBSERVED, marker_id(person_id), observed, _BONE_COLOURS)]
    horizons = forecast_horizons(horizon)
    for k, ahead in enumerate(horizons):
        frame = min(int(round(ahead / DT)), len(forecast)) - 1
        markers.append(_lines(NS_FORECAST, marker_id(person_id, k), forecast[frame],
                              _forecast_colour(k, len(horizons))))
    markers.extend(MarkerSpec(NS_FORECAST, marker_id(person_id, k), 0, Marker.DELETE)
                   for k in range(len(horizons), FORECAST_SLOTS))
    head = observed[JOINT_INDEX['head']]
    # Above the head along the person's own up (pelvis to head): a camera frame's up is
    # not z (up_axis auto).
    up = head - observed[JOINT_INDEX['pelvis']]
    length = np.linalg.norm(up)
    up = up / length if length > 0.0 else np.array([0.0, 0.0, 1.0])
    label = head + TEXT_ABOVE_HEAD * up
    markers.append(MarkerSpec(
        NS_LABEL, marker_id(person_id), Marker.TEXT_VIEW_FACING, Marker.ADD,
        position=tuple(label),
        scale=(0.0, 0.0, TEXT_HEIGHT), color=_TEXT, text=text))
    return markers


def _delete(header: Header, ns: str, mid: int) -> Marker:
    return Marker(header=header, ns=ns, id=mid, action=Marker.DELETE)


def forecast_markers(header: Header, person_ids: Sequence[int], observed: np.ndarray,
                     forecasts: np.ndarray, horizon: float, texts: Sequence[str]) -> bytes:
    """
    Serialise the MarkerArray of persons with observed [P, 17, 3] and forecast [P, H, 17, 3].

    Written from arrays (marker_cdr.write_marker_array): publishers and bags take bytes.
    """
    return write_marker_array(header, [
        marker for pid, obs, fut, text in zip(person_ids, observed, forecasts, texts)
        for marker in person_markers(pid, obs, fut, horizon, text)])


def deleted_markers(header: Header, person_ids: Sequence[int]) -> MarkerArray:
    """DELETE actions for every marker of the given persons."""
    return MarkerArray(markers=[
        _delete(header, ns, marker_id(pid, k)) for pid in person_ids
        for ns, slots in ((NS_OBSERVED, 1), (NS_FORECAST, FORECAST_SLOTS), (NS_LABEL, 1))
        for k in range(slots)])


def delete_all(header: Header) -> MarkerArray:
    """One DELETEALL action: clears every marker of this publisher."""
    return MarkerArray(markers=[Marker(header=header, action=Marker.DELETEALL)])
