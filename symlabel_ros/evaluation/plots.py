# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The figures of an evaluation: error against horizon, example forecasts from the side."""

from typing import List, Optional, Sequence

import numpy as np

from symlabel_ros import metrics
from symlabel_ros.evaluation.methods import ABLATION_METHOD, MODEL_METHOD, ORACLE_METHOD
from symlabel_ros.evaluation.scoring import Evaluation, TestSet
from symlabel_ros.figures import draw_side_view
from symlabel_ros.metrics import horizon_index
from symlabel_ros.model_frame import ModelFrame
from symlabel_ros.resample import RATE_HZ
from symlabel_ros.skeleton import JOINT_INDEX

COLORS = {MODEL_METHOD: 'tab:green', ABLATION_METHOD: 'tab:olive', ORACLE_METHOD: 'tab:cyan',
          'zero_velocity': 'tab:purple', 'constant_velocity': 'tab:orange'}


def _color(name: str) -> str:
    return COLORS.get(name, 'tab:red')


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def plot_errors(evaluation: Evaluation, path) -> None:
    """Plot MPJPE against horizon for every method, world and local."""
    plt = _pyplot()
    report = evaluation.report
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ms = 1000.0 * np.arange(1, report['future_frames'] + 1) / RATE_HZ
    index = [horizon_index(h) for h in report['horizons_ms']]
    for ax, frame in zip(axes, metrics.FRAMES):
        for name, curves in evaluation.curves.items():
            color = _color(name)
            ax.plot(ms, curves[frame], color=color, label=name)
            ax.plot(ms[index], curves[frame][index], 'o', color=color, ms=4)
        ax.set_title(f'MPJPE, {frame}')
        ax.set_xlabel('horizon (ms)')
        ax.set_ylabel('mm')
        ax.grid(alpha=0.3)
        ax.set_xlim(0, ms[-1])
        ax.set_ylim(bottom=0)
    axes[0].legend(loc='upper left', fontsize=8)
    fig.suptitle(f'protocol {report["protocol"]}: {report["windows"]} windows, '
                 'mean over actions', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def example_windows(test_set: TestSet, count: int = 5) -> List[int]:
    """Pick a few windows to draw: the middle window of each action, up to ``count``."""
    picks = []
    for action in test_set.action_names[:count]:
        where = np.flatnonzero(test_set.actions == action)
        picks.append(int(where[len(where) // 2]))
    return picks


def plot_examples(evaluation: Evaluation, path, count: int = 5,
                  methods: Optional[Sequence[str]] = None) -> None:
    """
    Draw forecasts against the truth: side-view stick figures in the model frame.

    One row per example window; the first column shows the observed poses (0.8 and
    0.4 s before, and the last one), the others the truth (black) and each method's
    forecast at a few horizons. Side view: x forward along the person's heading at the
    last observation, z up.
    """
    plt = _pyplot()
    test_set = evaluation.test_set
    names = list(methods or evaluation.predictions)
    picks = example_windows(test_set, count)
    future_ms = 1000.0 * test_set.protocol.future_frames / RATE_HZ
    horizons = [h for h in (160, 400, 1000, 2000, 4000) if h <= future_ms]
    fig, axes = plt.subplots(len(picks), len(horizons) + 1, squeeze=False,
                             figsize=(2.6 * (len(horizons) + 1), 2.8 * len(picks)))
    pelvis = JOINT_INDEX['pelvis']
    for row, n in enumerate(picks):
        frame = ModelFrame.from_pose(test_set.observed[n:n + 1, -1])

        def local(joints):
            return frame.to_model(joints[None])[0]
        observed = local(test_set.observed[n])
        ax = axes[row, 0]
        for back, alpha in ((40, 0.3), (20, 0.6), (1, 1.0)):
            if back <= len(observed):
                draw_side_view(ax, observed[-back], 'tab:blue', alpha=alpha)
        _frame_axes(ax, observed[-1, pelvis, 0])
        w = test_set.windows[n]
        ax.set_title(f'{test_set.sequences[w.sequence].name} @{w.start}: observed',
                     fontsize=8)
        truth = local(test_set.future[n])
        forecasts = {name: local(evaluation.predictions[name][n]) for name in names}
        for col, h in enumerate(horizons, start=1):
            ax = axes[row, col]
            k = horizon_index(h)
            draw_side_view(ax, truth[k], 'black', width=3.5, alpha=0.3)
            for name, poses in forecasts.items():
                draw_side_view(ax, poses[k], _color(name))
            _frame_axes(ax, truth[k, pelvis, 0])
            ax.set_title(f'+{h} ms', fontsize=8)
    from matplotlib.lines import Line2D
    keys = [('observed', 'tab:blue', 1.5, 1.0), ('truth', 'black', 3.5, 0.3)]
    keys += [(name, _color(name), 1.5, 1.0) for name in names]
    handles = [Line2D([], [], color=c, lw=w, alpha=a) for _, c, w, a in keys]
    fig.legend(handles, [k[0] for k in keys], loc='lower center', ncol=len(keys),
               fontsize=8)
    fig.subplots_adjust(left=0.05, right=0.98, top=0.95, bottom=0.08, wspace=0.25,
                        hspace=0.3)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _frame_axes(ax, centre_x: float) -> None:
    ax.set_xlim(centre_x - 1.0, centre_x + 1.0)
    ax.set_ylim(-0.1, 2.1)
    ax.set_aspect('equal')
    ax.set_xticks(np.round(centre_x, 1) + np.array([-0.5, 0.0, 0.5]))
    ax.set_yticks([0.0, 1.0, 2.0])
    ax.tick_params(labelsize=6)
    ax.grid(alpha=0.2)
