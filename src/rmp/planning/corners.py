"""In-place corner turns: every sweep from a column to a corner exit, in both directions.

For a junction, the turn from column ``a`` (corner sample ``p_a``) to exit ``e`` (corner sample
``q_e``) sweeps ``t`` samples of the corner circle forwards (``t = (q_e - p_a) mod n_c``) or
backwards (``t = (p_a - q_e) mod n_c``). Cumulative validity, maximum and positive cost variation
along the circle (rolled to start at ``p_a``) give every sweep at once, shape (n_a, n_e).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.planning.problem import JunctionGeometry, Problem


@dataclass(frozen=True)
class Sweeps:
    """All sweeps of one junction in one direction, each array shape (n_a, n_e).

    ``ok``: every sample of the sweep valid; ``max_cost``: highest sample cost; ``rise``: sum of
    positive cost variations along the sweep (Eq. 12 on the circle); ``swept_deg``: signed angle;
    ``turns``: integer ``(α_a + swept - θ_q) / 360``, the full turns the sweep adds;
    ``max_cost`` is None unless asked for.
    """

    direction: int
    ok: np.ndarray
    max_cost: np.ndarray
    rise: np.ndarray
    swept_deg: np.ndarray
    turns: np.ndarray


def _range_max_table(values: np.ndarray) -> np.ndarray:
    """Sparse table, shape (n_levels, n): row ``L`` holds the max of ``values[u : u + 2**L]``."""
    n = values.shape[0]
    table = [values]
    span = 1
    while 2 * span <= n:
        prev = table[-1]
        row = np.full(n, -np.inf)
        row[: n - span] = np.maximum(prev[: n - span], prev[span:])
        table.append(row)
        span *= 2
    return np.stack(table)


def _range_max(table: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Maximum of ``values[lo..hi]`` (inclusive, ``lo <= hi``), elementwise."""
    level = np.log2(hi - lo + 1).astype(np.int64)  # exact for powers of two, floor otherwise
    return np.maximum(table[level, lo], table[level, hi - (1 << level) + 1])


def junction_sweeps(
    problem: Problem, jg: JunctionGeometry, need_max: bool = True, cols=None
) -> tuple[Sweeps, Sweeps]:
    """Forward (+1) and backward (-1) sweeps from every column to every exit of ``jg``.

    Prefix sums (validity, rises) and a range-maximum table over the doubled circle answer each
    sweep in O(1). A zero-angle turn appears in the forward table only, so no turn counts twice.
    ``cols`` restricts the start columns (rows of the tables) to those given.
    """
    n_c = problem.n_c
    cc = problem.corner_cost[jg.index]
    cv = problem.corner_valid[jg.index]
    cols = np.arange(problem.n_a) if cols is None else np.asarray(cols, dtype=np.int64)
    p0 = problem.col_corner[cols]
    p = p0[:, None] + n_c  # start sample on the doubled circle (middle copy)
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)[cols]
    theta = np.asarray(problem.costmap.corner_alpha_deg, dtype=float)[jg.exit_q]
    c3 = np.concatenate([cc, cc, cc])
    bad = np.concatenate([[0], np.cumsum(np.tile(~cv, 3))])
    up = np.concatenate([[0.0], np.cumsum(np.maximum(np.diff(c3), 0.0))])
    down = np.concatenate([[0.0], np.cumsum(np.maximum(-np.diff(c3), 0.0))])
    table = _range_max_table(c3) if need_max else None
    out = []
    for d in (1, -1):
        t = (d * (jg.exit_q[None, :] - p0[:, None])) % n_c
        lo, hi = (p, p + t) if d == 1 else (p - t, p)
        lo, hi = np.broadcast_arrays(lo, hi)
        ok = bad[hi + 1] - bad[lo] == 0
        rise = up[hi] - up[lo] if d == 1 else down[hi] - down[lo]
        if d == -1:
            ok &= t > 0
        swept = d * t * problem.corner_step_deg
        turns = np.rint((alpha[:, None] + swept - theta[None, :]) / 360.0).astype(np.int64)
        out.append(
            Sweeps(
                direction=d,
                ok=ok,
                max_cost=_range_max(table, lo, hi) if need_max else None,
                rise=rise,
                swept_deg=swept,
                turns=turns,
            )
        )
    return out[0], out[1]
