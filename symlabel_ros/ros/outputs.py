# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The forecaster's output messages of a ``pipeline.Publication``.

One builder for the node and the bag analysis, so that a bag's forecast.bag holds what
the live node publishes.
"""

from typing import Collection, Iterator, Tuple

from sensor_msgs.msg import PointCloud2
from std_msgs.msg import String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from symlabel_ros.pipeline import Publication
from symlabel_ros.ros import markers, messages
from symlabel_ros.ros.trajectory_cdr import trajectory_cdr

# Output name -> (message type, topic relative to the node's name).
TOPICS = {
    'points': (PointCloud2, 'forecast/points'),
    'trajectory': (MultiDOFJointTrajectory, 'forecast/trajectory'),
    'labels': (String, 'labels'),
    'markers': (MarkerArray, 'markers'),
}


def build(publication: Publication, wanted: Collection[str]) -> Iterator[Tuple[str, object]]:
    """
    Build the wanted outputs (names of TOPICS) of one publication, one at a time.

    In the order of TOPICS, points first: the node publishes each as it comes, so the
    point cloud a guard reads is not held back while the others are built. The
    trajectory comes serialised (bytes, which publishers and bag writers take): as an
    rclpy message it cost more than the forecast.
    """
    p = publication
    if 'points' in wanted:
        yield 'points', messages.forecast_points(p.header, p.ids, p.observed,
                                                 p.current_labels, p.poses, p.ahead, p.labels)
    if 'trajectory' in wanted:
        yield 'trajectory', trajectory_cdr(p.header, p.ids, p.poses, p.ahead.max(axis=0))
    if 'labels' in wanted:
        yield 'labels', messages.labels_message(p.lines)
    if 'markers' in wanted:
        yield 'markers', markers.forecast_markers(p.header, p.ids, p.observed, p.poses,
                                                  p.horizon, p.lines)
