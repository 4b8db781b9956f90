"""The median of finite values without ``np.median``: numpy 2 imports ``numpy.ma`` on the first
call of ``np.median`` on floats (its NaN check), some 20 ms of a plan's time."""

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
