# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Accuracy beside the speed: the evaluation protocol through the optimised and reference paths.

The default protocol of ``symlabel_eval`` (MPJPE at 80-1000 ms, world and local) with
the bundled model forecast both ways, so that a speed-up never hides a loss; or the
figures of a ``symlabel_eval`` JSON file.
"""

import dataclasses
import json
from pathlib import Path
from typing import Dict, Optional

import numpy as np

from symlabel_ros import dataset, evaluation
from symlabel_ros.model.reference import reference_predictor


def accuracy_section(data, model_path=None, stride: Optional[int] = None,
                     eval_json=None, log=print) -> Dict:
    """Run the default evaluation protocol through the optimised and reference paths."""
    if eval_json:
        report = json.loads(Path(eval_json).read_text())
        return {'source': str(eval_json), 'report': _accuracy_summary(report)}
    protocol = evaluation.PROTOCOLS['strided']
    if stride:
        protocol = dataclasses.replace(protocol, stride=stride)
    methods, skipped = evaluation.build_methods(evaluation.ALL_METHODS, model_path)
    model = methods.get(evaluation.MODEL_METHOD)
    if model is not None:
        methods['symlabel (before: eager reference)'] = reference_predictor(model)
    sequences = dataset.load_cmu(data, 'test')
    result = evaluation.evaluate(sequences, protocol, methods, skipped=skipped)
    summary = _accuracy_summary(result.report)
    if model is not None:
        after = result.predictions[evaluation.MODEL_METHOD]
        before = result.predictions['symlabel (before: eager reference)']
        summary['max_abs_pose_difference_m'] = float(np.abs(after - before).max())
    log(f'accuracy: {len(result.test_set.windows)} windows, protocol {protocol.name}')
    return {'source': 'evaluated now (symlabel_ros.evaluation, protocol '
                      f'{protocol.name}, stride {protocol.stride})', 'report': summary}


def _accuracy_summary(report: Dict) -> Dict:
    return {'protocol': report.get('protocol'), 'windows': report.get('windows'),
            'horizons_ms': report.get('horizons_ms'),
            'methods': {name: {'world': entry['world'], 'local': entry['local']}
                        for name, entry in report.get('methods', {}).items()},
            'skipped': report.get('skipped', {})}
