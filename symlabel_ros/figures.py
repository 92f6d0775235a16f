# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The one stick-figure drawer of every plot (eval examples, bag report, demo)."""

import numpy as np

from symlabel_ros.skeleton import BONES


def draw_side_view(axes, pose: np.ndarray, color, style: str = '-', width: float = 1.5,
                   alpha: float = 1.0, label: str = None) -> None:
    """
    Draw the bones of one [17, 3] pose seen from the side: x (forward) right, z up.

    One LineCollection, so a legend gets one entry (``label``) per pose.
    """
    from matplotlib.collections import LineCollection
    segments = [pose[[parent, child]][:, [0, 2]] for parent, child in BONES]
    axes.add_collection(LineCollection(segments, colors=color, linewidths=width,
                                       linestyles=style, alpha=alpha, label=label))
