"""The median of finite values, ``np.median``'s number without its overhead: numpy 2 checks
for masked arrays in ``np.median`` (importing ``numpy.ma`` on its first call, ~10-20 ms) and
for NaN. A whole run imports ``numpy.ma`` anyway (``np.unique`` checks for masked arrays too),
so this saves a plan's time when it is measured alone (the planner benchmarks), not a cold run."""

from __future__ import annotations

import numpy as np


def median(values: np.ndarray) -> float:
    """The median of the finite values ``values`` (n,), n ≥ 1: ``np.median``'s number (the
    middle order statistic, or the mean ``(a + b) / 2`` of the two middle ones)."""
    v = np.asarray(values, dtype=float).ravel()
    n = v.shape[0]
    h = n // 2
    if n % 2:
        return float(np.partition(v, h)[h])
    part = np.partition(v, [h - 1, h])
    return float((part[h - 1] + part[h]) / 2.0)
