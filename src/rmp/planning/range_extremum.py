"""Range minimum and maximum queries over the last axis: a sparse table.

Level ``L`` of the table holds the extremum of ``values[..., u : u + 2**L]`` (O(n log n) to
build); a query ``[lo, hi]`` (inclusive) is the extremum of the two level-``L`` windows starting
at ``lo`` and ``hi - 2**L + 1``, ``2**L ≤ hi - lo + 1 < 2**(L + 1)`` (O(1) per query). Used for
the highest swept corner sample (``corners``) and the best starting column of a turn
(``corner_dp``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RangeQueries:
    """Queries ``[lo, hi]`` as table level and the starts of its two windows, any one shape."""

    level: np.ndarray
    first: np.ndarray
    second: np.ndarray


def range_queries(lo: np.ndarray, hi: np.ndarray) -> RangeQueries:
    """The queries ``[lo, hi]`` (inclusive, ``lo ≤ hi``, integer arrays of one shape)."""
    level = np.floor(np.log2(hi - lo + 1)).astype(np.int64)  # exact at powers of two
    return RangeQueries(level=level, first=lo, second=hi - (1 << level) + 1)


class SparseTable:
    """Range extremum of ``values`` (..., n) over its last axis; ``kind`` ``"min"`` or ``"max"``.

    With ``with_index`` the table also keeps where the extremum is: ``prefer="low"`` the lowest
    index among equal extrema, ``"high"`` the highest. Tables shape (..., n_levels, n); entries
    past the last full window of a level hold the neutral element (never queried).
    """

    def __init__(
        self, values: np.ndarray, kind: str = "min", prefer: str = "low", with_index: bool = False
    ):
        self.kind, self.high = kind, prefer == "high"
        n = values.shape[-1]
        neutral = np.inf if kind == "min" else -np.inf
        n_levels = max(int(n).bit_length(), 1)  # levels 0 .. floor(log2 n)
        table = np.full(values.shape[:-1] + (n_levels, n), neutral)
        table[..., 0, :] = values
        index = None
        if with_index:
            index = np.zeros(values.shape[:-1] + (n_levels, n), dtype=np.int32)
            index[..., 0, :] = np.arange(n)
        span = 1
        for level in range(1, n_levels):
            m = n - 2 * span + 1  # full windows of this level
            pv = table[..., level - 1, :]
            v1, v2 = pv[..., :m], pv[..., span : span + m]
            if with_index:
                pi = index[..., level - 1, :]
                second = self._second(v1, v2)
                table[..., level, :m] = np.where(second, v2, v1)
                index[..., level, :m] = np.where(second, pi[..., span : span + m], pi[..., :m])
            else:
                reduce = np.minimum if kind == "min" else np.maximum
                reduce(v1, v2, out=table[..., level, :m])
            span *= 2
        self.values = table
        self.index = index

    def _second(self, v1: np.ndarray, v2: np.ndarray) -> np.ndarray:
        """Where the second window wins (ties by ``prefer``)."""
        if self.kind == "min":
            return (v2 <= v1) if self.high else (v2 < v1)
        return (v2 >= v1) if self.high else (v2 > v1)

    def extremum(self, q: RangeQueries) -> np.ndarray:
        """The extrema of the queries, shape (..., *query shape)."""
        v1 = self.values[..., q.level, q.first]
        v2 = self.values[..., q.level, q.second]
        return np.minimum(v1, v2) if self.kind == "min" else np.maximum(v1, v2)

    def arg_extremum(self, q: RangeQueries) -> tuple[np.ndarray, np.ndarray]:
        """Extrema and their indices (needs ``with_index``), each shape (..., *query shape)."""
        v1 = self.values[..., q.level, q.first]
        v2 = self.values[..., q.level, q.second]
        second = self._second(v1, v2)
        i1 = self.index[..., q.level, q.first]
        i2 = self.index[..., q.level, q.second]
        return np.where(second, v2, v1), np.where(second, i2, i1)
