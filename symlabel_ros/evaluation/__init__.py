# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The evaluation: protocols, baselines, methods, scoring, reports, plots, ``symlabel_eval``.

Protocols (50 Hz, 50 observed frames):

- ``strided`` (default): 50 future frames, every window at stride 10 over every test
  file long enough (363 windows over 5 actions on CMU-Mocap);
- ``8`` / ``256``: 8 or 256 random windows of 50 + 50 frames per action, seed 0;
- ``long``: 200 future frames (4 s) at stride 10, NPSS at 0-1, 1-2 and 2-4 s;
- ``robust``: the strided windows under one change at a time (other floors, frames,
  bodies, trackers, noise, idle people; ``evaluation.robustness``), each row beside
  the unchanged split;
- ``collision``: the test clips streamed past robot spheres on and beside each path:
  the guard's warning lead times and false alarms (``evaluation.collision_eval``).

Every protocol also reports whether the forecasts are valid bodies: the bone-length
error against the observed person, ankles below the observed lowest ankle, NaN.

``python -m symlabel_ros.evaluation.seeds RUN.json...`` compares the model with its
ablation over several seeds' reports (``seeds``).

Every method forecasts through the Predictor contract (``forecast(history,
horizon_frames)`` returning an object with ``.poses``): the model, its ablation without
labels, and the zero- and constant-velocity baselines defined here; on request
(``symlabel_true_labels``) the labels oracle, the model with f_G fed the true future
labels. MPJPE is the error AT a horizon's frame (index horizon / 20 ms - 1), in
millimetres, in the world frame and pelvis-relative ('local'), averaged per action and
then over actions.
"""

from symlabel_ros.evaluation.baselines import ConstantVelocity, ZeroVelocity
from symlabel_ros.evaluation.cli import main
from symlabel_ros.evaluation.methods import ABLATION_METHOD, ALL_METHODS, build_methods, \
    forecast_batched, load_model, MethodUnavailable, MODEL_METHOD, MODELS_DIR, ORACLE_METHOD
from symlabel_ros.evaluation.plots import plot_errors, plot_examples
from symlabel_ros.evaluation.protocols import OBSERVED_FRAMES, Protocol, protocol_windows, \
    PROTOCOLS
from symlabel_ros.evaluation.reports import markdown, robust_markdown
from symlabel_ros.evaluation.scoring import evaluate, evaluate_robust, Evaluation, score, \
    TestSet

__all__ = [
    'ABLATION_METHOD', 'ALL_METHODS', 'build_methods', 'ConstantVelocity', 'evaluate',
    'evaluate_robust', 'Evaluation', 'forecast_batched', 'load_model', 'main', 'markdown',
    'MethodUnavailable', 'MODEL_METHOD', 'MODELS_DIR', 'OBSERVED_FRAMES', 'ORACLE_METHOD',
    'plot_errors',
    'plot_examples', 'Protocol', 'protocol_windows', 'PROTOCOLS', 'robust_markdown', 'score',
    'TestSet', 'ZeroVelocity',
]
