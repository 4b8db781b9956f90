"""In-place corner turns: every sweep from a column to a corner exit, in both directions.

For a junction, the turn from column ``a`` (corner sample ``p_a``) to exit ``e`` (position
``x_e`` on the corner circle, generally between samples) sweeps ``t`` samples forwards
(``t = (x_e - p_a) mod n_c``) or backwards (``t = (p_a - x_e) mod n_c``). The sweep visits
``p_a``, the samples strictly inside the turn and the end point, whose cost is interpolated
between its two neighbouring samples and which is valid when both are (the sequence the
evaluator walks, ``objectives.path_metrics``). Cumulative validity and positive cost variation
and a range-maximum table along the circle (tripled, starting sample in the middle copy) give
every sweep at once, shape (n_a, n_e).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.planning.corner_interpolation import on_corner_circle
from rmp.planning.prefix_sums import prefix_sum, variations
from rmp.planning.problem import JunctionGeometry, Problem
from rmp.planning.range_extremum import SparseTable, range_queries


@dataclass(frozen=True)
class Sweeps:
    """All sweeps of one junction in one direction, each array shape (n_a, n_e).

    ``ok``: every sample of the sweep valid; ``max_cost``: highest cost along the sweep (None
    unless asked for); ``rise``: sum of positive cost variations along it (Eq. 12 on the
    circle); ``swept_deg``: signed angle; ``turns``: integer ``(α_a + swept - θ_e) / 360``, the
    full turns the sweep adds (θ_e the exit angle in ``[θ_0, θ_0 + 360)``).
    """

    direction: int
    ok: np.ndarray
    max_cost: np.ndarray | None
    rise: np.ndarray
    swept_deg: np.ndarray
    turns: np.ndarray


def exit_costs(problem: Problem, jg: JunctionGeometry) -> tuple[np.ndarray, np.ndarray]:
    """Cost and validity of the corner state each exit leaves from, shape (n_e,) each.

    Linear between the two neighbouring samples; valid when both are (one when on a sample).
    """
    key = ("exit_costs", jg.index)
    hit = problem.cache.get(key)
    if hit is not None:
        return hit
    cc, cv = problem.corner_cost[jg.index], problem.corner_valid[jg.index]
    # exit positions are exactly on a sample or clearly between two (``problem._junction``)
    out = problem.cache[key] = on_corner_circle(cc, cv, jg.exit_pos, tol=0.0)
    return out


def _circle(problem: Problem, jg: JunctionGeometry, need_max: bool):
    """Tables over the tripled corner circle: cost, steps, invalid/rise/drop prefix sums and
    (when asked) the range-maximum table; cached per junction."""
    key = ("circle", jg.index)
    hit = problem.cache.get(key)
    if hit is None:
        cc = problem.corner_cost[jg.index]
        cv = problem.corner_valid[jg.index]
        c3 = np.concatenate([cc, cc, cc])
        var = variations(c3)
        bad = prefix_sum(np.tile(~cv, 3))
        hit = problem.cache[key] = [c3, var.step, bad, var.up, var.down, None]
    if need_max and hit[5] is None:
        hit[5] = SparseTable(hit[0], "max")
    return hit


def junction_sweeps(
    problem: Problem, jg: JunctionGeometry, need_max: bool = True, cols=None, exits=None
) -> tuple[Sweeps, Sweeps]:
    """Forward (+1) and backward (-1) sweeps from every column to every exit of ``jg``.

    Prefix sums (validity, rises) and a range-maximum table over the tripled circle answer each
    sweep in O(1); the partial last step to an exit between samples adds ``f · max(Δc, 0)`` of
    its sample interval (``f`` the fraction travelled in it). A zero-angle turn appears in the
    forward table only, so no turn counts twice. ``cols`` and ``exits`` restrict the start
    columns (rows of the tables) and the exits (columns of the tables) to those given.
    """
    n_c = problem.n_c
    cols = np.arange(problem.n_a) if cols is None else np.asarray(cols, dtype=np.int64)
    p0 = problem.col_corner[cols]
    p = p0[:, None] + n_c  # start sample on the tripled circle (middle copy)
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)[cols]
    c_step = problem.corner_step_deg
    ex = np.arange(jg.n_e) if exits is None else np.asarray(exits, dtype=np.int64)
    pos, frac = jg.exit_pos[ex], jg.exit_frac[ex]
    theta = float(problem.costmap.corner_alpha_deg[0]) + c_step * pos
    _, d3, bad, up, down, table = _circle(problem, jg, need_max)
    end_cost = exit_costs(problem, jg)[0][ex]
    frac = frac[None, :]
    on = frac == 0.0
    out = []
    for d in (1, -1):
        t = np.mod(d * (pos[None, :] - p0[:, None]), n_c)  # samples swept, real
        if d == 1:
            g = p + np.floor(t).astype(np.int64)  # last sample reached (integer part)
            part = np.where(on, 0.0, frac)
            top = np.where(on, g, g + 1)  # the end's upper neighbour must be valid too
            ok = bad[top + 1] - bad[p] == 0
            rise = up[g] - up[p] + part * np.maximum(d3[np.minimum(g, 3 * n_c - 2)], 0.0)
            lo, hi = p, g
        else:
            h = p - np.ceil(t).astype(np.int64) + np.where(on, 0, 1)  # last sample reached
            part = np.where(on, 0.0, 1.0 - frac)
            low = np.where(on, h, h - 1)
            ok = (bad[p + 1] - bad[low] == 0) & (t > 0)
            rise = down[p] - down[h] + part * np.maximum(-d3[np.maximum(h - 1, 0)], 0.0)
            lo, hi = h, p
        lo, hi = np.broadcast_arrays(lo, hi)
        swept = d * t * c_step
        turns = np.rint((alpha[:, None] + swept - theta[None, :]) / 360.0).astype(np.int64)
        max_cost = None
        if need_max:
            max_cost = np.maximum(table.extremum(range_queries(lo, hi)), end_cost[None, :])
        out.append(
            Sweeps(direction=d, ok=ok, max_cost=max_cost, rise=rise, swept_deg=swept, turns=turns)
        )
    return out[0], out[1]
