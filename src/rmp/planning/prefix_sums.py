"""Prefix sums with a leading zero: any range sum in O(1) as a difference of two entries.

``S[..., u] = Σ values[..., :u]`` (shape (..., n + 1)), so ``Σ values[..., a:b] = S[b] - S[a]``:
counts of invalid samples (a range is valid when its count is 0), the rises and falls of Eq. 12
along a line of costs, the accumulated tool rotation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def prefix_sum(values, dtype=None) -> np.ndarray:
    """Running sums over the last axis with a leading zero, shape (..., n + 1).

    Booleans count as integers (``int64`` unless ``dtype`` says otherwise).
    """
    values = np.asarray(values)
    if dtype is None:
        dtype = np.int64 if values.dtype == bool else values.dtype
    out = np.zeros(values.shape[:-1] + (values.shape[-1] + 1,), dtype=dtype)
    np.cumsum(values, axis=-1, dtype=dtype, out=out[..., 1:])
    return out


@dataclass(frozen=True)
class Variations:
    """Steps ``d = diff(c)`` (n - 1,) of a line of costs and the prefix sums (n,) of their
    positive parts (``up``) and negative parts (``down``): Eq. 12's rise over samples ``a..b``
    is ``up[b] - up[a]`` forwards and ``down[a] - down[b]`` backwards."""

    step: np.ndarray
    up: np.ndarray
    down: np.ndarray


def variations(cost: np.ndarray) -> Variations:
    """The ``Variations`` of a line of costs, shape (n,)."""
    d = np.diff(cost)
    return Variations(
        step=d, up=prefix_sum(np.maximum(d, 0.0)), down=prefix_sum(np.maximum(-d, 0.0))
    )
