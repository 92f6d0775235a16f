# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Tolerances of float32 results that two paths compute in different orders.

Two float32 computations of the same function differ by rounding only, and by how much
depends on the CPU and BLAS (their kernels sum in different orders). A fixed tolerance
fails on some machine; this one follows from float32 arithmetic instead: every operation
rounds to within the unit roundoff u = EPS / 2 of its magnitude, and n of them in a chain
(a recurrence of n steps) stay within n * u of it (the classical worst-case bound). MARGIN
covers the few roundings inside each step (a GRU's gate sums, the pose update) and their
growth through the recurrence. (On an Intel Xeon the bundled model's two numpy paths
differ by 1.1e-5 m over 250 steps, a twentieth of this tolerance.)
"""

import numpy as np

EPS = float(np.finfo(np.float32).eps)  # 2 ** -23
UNIT_ROUNDOFF = EPS / 2
MARGIN = 2.0


def tolerance(magnitude: float, steps: int) -> float:
    """Largest rounding difference of values of this magnitude after n recurrent steps."""
    return MARGIN * max(int(steps), 1) * UNIT_ROUNDOFF * float(magnitude)


def assert_close(actual, expected, limit: float, what: str) -> None:
    """Fail with one line (largest difference, where, the limit), not an array dump."""
    difference = np.abs(np.asarray(actual, np.float64) - np.asarray(expected, np.float64))
    where = np.unravel_index(np.argmax(difference), difference.shape)
    worst = float(difference[where])
    if not worst <= limit:
        raise AssertionError(f'{what}: max difference {worst:.4g} at index {tuple(where)} '
                             f'exceeds the tolerance {limit:.4g}')


def assert_equal(actual, expected, what: str) -> None:
    """Fail with one line: how many entries differ and the first of them."""
    differ = np.asarray(actual) != np.asarray(expected)
    if differ.any():
        first = tuple(int(i) for i in np.argwhere(differ)[0])
        raise AssertionError(f'{what}: {int(differ.sum())} of {differ.size} differ, the '
                             f'first at index {first}')
