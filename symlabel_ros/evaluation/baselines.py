# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The zero- and constant-velocity baselines, forecasting through the Predictor contract."""

from dataclasses import dataclass

import numpy as np

from symlabel_ros.resample import RATE_HZ


@dataclass
class BaselineForecast:
    """What a baseline returns: poses [P, H, 17, 3] and their times ahead [H] (s)."""

    poses: np.ndarray
    times: np.ndarray


def _check_history(history, needed: int) -> np.ndarray:
    history = np.asarray(history, dtype=float)
    if history.ndim != 4 or history.shape[-1] != 3:
        raise ValueError(f'history must be [P, F, J, 3], got shape {history.shape}')
    if history.shape[1] < needed:
        raise ValueError(f'history has {history.shape[1]} frames; {needed} are needed')
    return history


def _times(horizon_frames: int) -> np.ndarray:
    return np.arange(1, horizon_frames + 1) / RATE_HZ


class ZeroVelocity:
    """Baseline: the last observed pose, held for every future frame."""

    history_frames = 1
    label_names = ()
    default_warmup = 0

    def forecast(self, history, horizon_frames: int, warmup=None) -> BaselineForecast:
        history = _check_history(history, self.history_frames)
        poses = np.repeat(history[:, -1:], horizon_frames, axis=1)
        return BaselineForecast(poses, _times(horizon_frames))


class ConstantVelocity:
    """
    Baseline: the last observed velocity, extrapolated linearly.

    The velocity is the mean frame-to-frame displacement over the last
    ``velocity_frames`` steps, (x_t - x_{t-n}) / n; the future frame k (k = 1, 2, ...)
    is x_t + k v. ``velocity_frames=1`` is the plain last-step difference x_t - x_{t-1};
    the default 5 (100 ms) is the one the project's reference numbers use.
    """

    label_names = ()
    default_warmup = 0

    def __init__(self, velocity_frames: int = 5):
        if velocity_frames < 1:
            raise ValueError('velocity_frames must be at least 1')
        self.velocity_frames = int(velocity_frames)

    @property
    def history_frames(self) -> int:
        return self.velocity_frames + 1

    def forecast(self, history, horizon_frames: int, warmup=None) -> BaselineForecast:
        history = _check_history(history, self.history_frames)
        n = self.velocity_frames
        velocity = (history[:, -1] - history[:, -1 - n]) / n
        steps = np.arange(1, horizon_frames + 1)[None, :, None, None]
        poses = history[:, -1:] + steps * velocity[:, None]
        return BaselineForecast(poses, _times(horizon_frames))
