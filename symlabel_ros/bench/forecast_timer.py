# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Time ``Predictor.forecast`` of whichever symlabel_ros comes first on the path.

Run as a script by ``bench.compare`` with another checkout on PYTHONPATH, so it uses only
what every version has: ``Predictor.load(threads=1)`` with the bundled weights and
``forecast(history, horizon_frames)``; the histories come as a .npy file
[persons, frames, 17, 3]. Writes each case's median and p99 (ms) as JSON.
"""

import argparse
import json
from pathlib import Path
import time

import numpy as np

from symlabel_ros.predictor import Predictor

WARMUP_CALLS = 5
RATE_HZ = 50.0   # every version's forecast rate (not imported: old versions differ)


def time_cases(predictor, motion, persons, horizons_s, repeats):
    """Return one row per (persons, horizon): median and p99 of ``repeats`` forecasts."""
    rows = []
    for count in persons:
        history = motion[:count, :predictor.history_frames]
        for horizon in horizons_s:
            frames = int(round(horizon * RATE_HZ))
            for _ in range(WARMUP_CALLS):
                predictor.forecast(history, frames)
            elapsed = []
            for _ in range(repeats):
                start = time.perf_counter()
                predictor.forecast(history, frames)
                elapsed.append((time.perf_counter() - start) * 1000.0)
            rows.append({'persons': count, 'horizon_s': horizon,
                         'median_ms': float(np.median(elapsed)),
                         'p99_ms': float(np.percentile(elapsed, 99)), 'n': repeats})
    return rows


def main():
    """Time the cases of the command line and write them as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--history', required=True, help='.npy [persons, frames, 17, 3]')
    parser.add_argument('--persons', required=True)
    parser.add_argument('--horizons', required=True, help='seconds, comma-separated')
    parser.add_argument('--repeats', type=int, required=True)
    parser.add_argument('--json', required=True)
    args = parser.parse_args()
    predictor = Predictor.load(threads=1)
    rows = time_cases(predictor, np.load(args.history),
                      [int(n) for n in args.persons.split(',')],
                      [float(h) for h in args.horizons.split(',')], args.repeats)
    Path(args.json).write_text(json.dumps({'rows': rows}))


if __name__ == '__main__':
    main()
