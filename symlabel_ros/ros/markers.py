# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
RViz markers of observed and forecast skeletons and their labels.

Every person owns the ids ``person_id * 10 + k`` in the namespaces ``observed``,
``forecast`` (k = horizon slot) and ``label``, so a person's markers are replaced in
place each cycle and can be deleted by id when the person vanishes.
"""

from typing import List, Sequence

from geometry_msgs.msg import Point, Pose, Vector3
import numpy as np
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from symlabel_ros.resample import DT
from symlabel_ros.skeleton import BONES, JOINT_INDEX, LEFT_JOINTS, RIGHT_JOINTS

NS_OBSERVED, NS_FORECAST, NS_LABEL = 'observed', 'forecast', 'label'
IDS_PER_PERSON = 10
# Forecast skeletons drawn at these times ahead (s), cut at the horizon, plus the horizon.
HORIZONS = (0.25, 0.5, 1.0, 2.0, 3.0)
FORECAST_SLOTS = len(HORIZONS) + 1
LINE_WIDTH = 0.02
TEXT_HEIGHT = 0.12
TEXT_ABOVE_HEAD = 0.3

_LEFT = ColorRGBA(r=0.1, g=0.3, b=1.0, a=1.0)
_RIGHT = ColorRGBA(r=1.0, g=0.15, b=0.1, a=1.0)
_CENTRE = ColorRGBA(r=0.7, g=0.3, b=0.8, a=1.0)
_TEXT = ColorRGBA(r=1.0, g=1.0, b=1.0, a=1.0)


def _side_colour(child: int) -> ColorRGBA:
    if child in LEFT_JOINTS:
        return _LEFT
    return _RIGHT if child in RIGHT_JOINTS else _CENTRE


_BONE_COLOURS = [_side_colour(child) for _, child in BONES]


def marker_id(person_id: int, slot: int = 0) -> int:
    return person_id * IDS_PER_PERSON + slot


def forecast_horizons(horizon: float) -> List[float]:
    """Return the times ahead (s) at which forecast skeletons are drawn."""
    return [h for h in HORIZONS if h < horizon - DT / 2] + [horizon]


def _lines(header: Header, ns: str, mid: int, joints: np.ndarray, colours) -> Marker:
    ends = [Point(x=x, y=y, z=z)
            for bone in BONES for x, y, z in joints[list(bone)].tolist()]
    return Marker(header=header, ns=ns, id=mid, type=Marker.LINE_LIST, action=Marker.ADD,
                  pose=Pose(), scale=Vector3(x=LINE_WIDTH), points=ends,
                  colors=[c for c in colours for _ in range(2)])


def _forecast_colour(k: int, count: int) -> ColorRGBA:
    """Yellow for the nearest forecast skeleton to green for the farthest."""
    share = k / max(count - 1, 1)
    return ColorRGBA(r=1.0 - share, g=1.0, b=0.0, a=0.8)


def person_markers(header: Header, person_id: int, observed: np.ndarray,
                   forecast: np.ndarray, horizon: float, text: str) -> List[Marker]:
    """Observed [17, 3] and forecast [H, 17, 3] skeletons of one person and its label."""
    markers = [_lines(header, NS_OBSERVED, marker_id(person_id), observed, _BONE_COLOURS)]
    horizons = forecast_horizons(horizon)
    for k, ahead in enumerate(horizons):
        frame = min(int(round(ahead / DT)), len(forecast)) - 1
        colour = _forecast_colour(k, len(horizons))
        markers.append(_lines(header, NS_FORECAST, marker_id(person_id, k), forecast[frame],
                              [colour] * len(BONES)))
    markers.extend(_delete(header, NS_FORECAST, marker_id(person_id, k))
                   for k in range(len(horizons), FORECAST_SLOTS))
    head = observed[JOINT_INDEX['head']]
    markers.append(Marker(
        header=header, ns=NS_LABEL, id=marker_id(person_id), type=Marker.TEXT_VIEW_FACING,
        action=Marker.ADD, text=text, scale=Vector3(z=TEXT_HEIGHT), color=_TEXT,
        pose=Pose(position=Point(x=head[0], y=head[1], z=head[2] + TEXT_ABOVE_HEAD))))
    return markers


def _delete(header: Header, ns: str, mid: int) -> Marker:
    return Marker(header=header, ns=ns, id=mid, action=Marker.DELETE)


def forecast_markers(header: Header, person_ids: Sequence[int], observed: np.ndarray,
                     forecasts: np.ndarray, horizon: float,
                     texts: Sequence[str]) -> MarkerArray:
    """Markers of persons with observed [P, 17, 3] and forecast [P, H, 17, 3] joints."""
    return MarkerArray(markers=[
        marker for pid, obs, fut, text in zip(person_ids, observed, forecasts, texts)
        for marker in person_markers(header, pid, obs, fut, horizon, text)])


def deleted_markers(header: Header, person_ids: Sequence[int]) -> MarkerArray:
    """DELETE actions for every marker of the given persons."""
    return MarkerArray(markers=[
        _delete(header, ns, marker_id(pid, k)) for pid in person_ids
        for ns, slots in ((NS_OBSERVED, 1), (NS_FORECAST, FORECAST_SLOTS), (NS_LABEL, 1))
        for k in range(slots)])


def delete_all(header: Header) -> MarkerArray:
    """One DELETEALL action: clears every marker of this publisher."""
    return MarkerArray(markers=[Marker(header=header, action=Marker.DELETEALL)])
