"""Exact dynamic programming over the cost map: the grid optimum of each objective.

The state is ``(row, column, winding)``; a path takes one column per row. Within an edge the step
from row ``i`` to ``i + 1`` is a sliding-window minimum over the rate window (numpy, vectorised
over δα). At a junction the step is an n_a × n_e sweep (``corners.junction_sweeps``) followed by
an n_e × n_a rate-limited move from the corner exit to row ``i + 1``.

Objectives (same definitions as ``objectives.path_metrics``):

* ``work`` (Eq. 12): sum of ``max(0, c_next - c)`` over consecutive states (corner samples
  included) plus ε times the (k, δα°) length (corner sweeps count their swept angle);
* ``mean``: sum of row costs (divided by n_k for the value);
* ``max``: min-max DP for the bottleneck ``M*``, then a second, sum DP restricted to states and
  sweeps with cost ≤ ``M*``: the returned path has the lowest mean among all paths of maximum M*.

Windings: the accumulated tool rotation is ``δα + S_s + 360 N - δα_start`` (``S_s`` the sum of
the shifts before segment ``s``). With a rotation limit ``L`` the DP carries ``N`` and keeps
``|rotation| ≤ L`` at every row and corner exit; without a limit all windings merge.

Ties go to the lowest index in the candidate order: lowest predecessor column; between the two
sweeps to the same exit, the shorter turn (then the forward one); lowest exit (corner sample, then
360° multiple); lowest winding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.planning.corners import junction_sweeps
from rmp.planning.path import CornerTurn
from rmp.planning.problem import Problem

_TOL = 1e-9


@dataclass(frozen=True)
class DPSpec:
    """What the DP minimises.

    ``mode`` is ``"sum"`` (node costs added), ``"max"`` (node and corner costs maxed) or
    ``"work"`` (Eq. 12); ``node`` shape (n_k, n_a), ``corner`` shape (n_j, n_c); ``mask`` the
    allowed states (n_k, n_a); ``cap`` forbids corner samples costlier than it.
    """

    mode: str
    node: np.ndarray
    corner: np.ndarray
    mask: np.ndarray
    eps: float = 0.0
    cap: float | None = None


@dataclass(frozen=True)
class DPResult:
    """Solution of one DP run: value at the goal, columns (n_k,), corner choices, windings."""

    value: float
    columns: np.ndarray
    corners: tuple[CornerTurn, ...]
    windings: np.ndarray


@dataclass
class _Trace:
    offsets: np.ndarray
    corner: dict
    f_last: np.ndarray
    n_lo: int
    dead_row: int | None


def _winding_range(problem: Problem, start: int, limit: float | None) -> tuple[int, int]:
    if limit is None:
        return 0, 0
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    pad = float(problem.step_limit_deg.max()) if problem.step_limit_deg.size else 0.0
    lo_a, hi_a = alpha[0] - pad, alpha[-1] + pad
    s = problem.cum_shift_deg - alpha[start]
    n_lo = np.ceil((-limit - (hi_a + s)) / 360.0)
    n_hi = np.floor((limit - (lo_a + s)) / 360.0)
    return int(min(n_lo.min(), 0)), int(max(n_hi.max(), 0))


def _rotation_ok(problem, row, windings, start, limit):
    """Rotation-limit mask of one row, shape (n_w, n_a)."""
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    base = alpha - alpha[start] + problem.cum_shift_deg[problem.segment[row]]
    rot = base[None, :] + 360.0 * windings[:, None]
    return np.abs(rot) <= limit + _TOL


def _edge_step(f, w, c0, c1, spec, dk, step):
    """One in-edge step: for each column the best predecessor within ``±w`` columns.

    Loops over the 2w + 1 offsets (vectorised over windings and columns); ties keep the first,
    i.e. the lowest predecessor column.
    """
    n_w, n_a = f.shape
    fp = np.full((n_w, n_a + 2 * w), np.inf)
    fp[:, w : w + n_a] = f
    work = spec.mode == "work"
    if work:
        cp = np.zeros(n_a + 2 * w)
        cp[w : w + n_a] = c0
    best = np.full((n_w, n_a), np.inf)
    off = np.zeros((n_w, n_a), dtype=np.int16)
    for o in range(-w, w + 1):
        cand = fp[:, w + o : w + o + n_a]
        if work:
            extra = np.maximum(c1 - cp[w + o : w + o + n_a], 0.0)
            extra += spec.eps * float(np.hypot(dk, step * o))
            cand = cand + extra
        better = cand < best
        np.copyto(best, cand, where=better)
        np.copyto(off, o, where=better)
    if spec.mode == "sum":
        best += c1
    elif spec.mode == "max":
        np.maximum(best, c1, out=best)
    return best, off


def _combine(f, k, mode):
    return np.maximum(f, k) if mode == "max" else f + k


def _corner_step(problem, jg, f, spec, dk, windings_on, exit_ok=None):
    """Junction step, returns f at row i+1 and the choices for backtracking.

    ``exit_ok`` (n_w, n_e) marks the corner exits within the rotation limit.
    """
    i = jg.row
    n_w, n_a = f.shape
    n_e = jg.exit_q.shape[0]
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    cc = spec.corner[jg.index]
    g = np.full((n_w, n_e), np.inf)
    from_n = np.zeros((n_w, n_e), dtype=np.int64)
    from_a = np.zeros((n_w, n_e), dtype=np.int64)
    from_d = np.zeros((n_w, n_e), dtype=np.int8)
    turn = np.full((n_w, n_e), np.inf)
    need_max = spec.mode == "max" or spec.cap is not None
    for sw in junction_sweeps(problem, jg, need_max):
        abs_swept = np.abs(sw.swept_deg)
        ok = sw.ok
        if spec.cap is not None:
            ok = ok & (sw.max_cost <= spec.cap)
        if spec.mode == "sum":
            kmat = np.where(ok, 0.0, np.inf)
        elif spec.mode == "max":
            kmat = np.where(ok, sw.max_cost, np.inf)
        else:
            enter = np.maximum(cc[problem.col_corner] - spec.node[i], 0.0)
            kmat = enter[:, None] + sw.rise + spec.eps * np.abs(sw.swept_deg)
            kmat = np.where(ok, kmat, np.inf)
        if windings_on:
            dn = sw.turns - jg.exit_m[None, :]
            classes = np.unique(dn[ok]) if ok.any() else np.zeros(0, dtype=np.int64)
        else:
            dn, classes = None, np.zeros(1, dtype=np.int64)
        for v in classes:
            kv = kmat if dn is None else np.where(dn == v, kmat, np.inf)
            cand = _combine(f[:, :, None], kv[None, :, :], spec.mode)  # (n_w, n_a, n_e)
            a_best = cand.argmin(axis=1)
            val = np.take_along_axis(cand, a_best[:, None, :], axis=1)[:, 0, :]
            src = np.arange(n_w)
            dst = src + int(v)
            keep = (dst >= 0) & (dst < n_w)
            src, dst = src[keep], dst[keep]
            sweep = np.take_along_axis(abs_swept, a_best[src], axis=0)
            better = (val[src] < g[dst]) | ((val[src] == g[dst]) & (sweep < turn[dst]))
            g[dst] = np.where(better, val[src], g[dst])
            turn[dst] = np.where(better, sweep, turn[dst])
            from_n[dst] = np.where(better, src[:, None], from_n[dst])
            from_a[dst] = np.where(better, a_best[src], from_a[dst])
            from_d[dst] = np.where(better, sw.direction, from_d[dst])
    if exit_ok is not None:
        g = np.where(exit_ok, g, np.inf)
    b = jg.exit_b
    reach = np.abs(alpha[None, :] - b[:, None]) <= jg.limit_deg + _TOL  # (n_e, n_a)
    c1 = spec.node[i + 1]
    if spec.mode == "work":
        rise = np.maximum(c1[None, :] - cc[jg.exit_q][:, None], 0.0)
        length = np.sqrt(dk * dk + (alpha[None, :] - b[:, None]) ** 2)
        xmat = np.where(reach, rise + spec.eps * length, np.inf)
    else:
        xmat = np.where(reach, 0.0, np.inf)
    cand = g[:, :, None] + xmat[None]  # (n_w, n_e, n_a)
    e_best = cand.argmin(axis=1)
    val = np.take_along_axis(cand, e_best[:, None, :], axis=1)[:, 0, :]
    if spec.mode == "sum":
        val = val + c1[None, :]
    elif spec.mode == "max":
        val = np.maximum(val, c1[None, :])
    return val, (e_best, from_n, from_a, from_d)


def run_dp(
    problem: Problem,
    spec: DPSpec,
    start: int,
    rotation_limit_deg: float | None = None,
    stop_when_dead: bool = False,
) -> _Trace:
    """Forward pass from column ``start`` at row 0; keeps what backtracking needs."""
    n_k, n_a = problem.n_k, problem.n_a
    n_lo, n_hi = _winding_range(problem, start, rotation_limit_deg)
    windings = np.arange(n_lo, n_hi + 1)
    n_w = windings.shape[0]
    windings_on = rotation_limit_deg is not None
    k = np.asarray(problem.costmap.k, dtype=float)
    step = problem.costmap.dalpha_step_deg
    offsets = np.zeros((n_k, n_w, n_a), dtype=np.int16)
    corner = {}
    f = np.full((n_w, n_a), np.inf)
    if spec.mask[0, start]:
        f[-n_lo, start] = spec.node[0, start] if spec.mode != "work" else 0.0
    dead = None if np.isfinite(f).any() else 0
    for i in range(n_k - 1):
        if dead is not None and stop_when_dead:
            break
        dk = k[i + 1] - k[i]
        jj = problem.junction_at[i]
        if jj >= 0:
            jg = problem.junctions[jj]
            exit_ok = None
            if windings_on:
                alpha0 = float(problem.costmap.dalpha_deg[start])
                shift = problem.cum_shift_deg[problem.segment[i + 1]]
                rot = jg.exit_b[None, :] + shift + 360.0 * windings[:, None] - alpha0
                exit_ok = np.abs(rot) <= rotation_limit_deg + _TOL
            f, choice = _corner_step(problem, jg, f, spec, dk, windings_on, exit_ok)
            corner[int(jj)] = choice
        else:
            w = int(problem.window[i])
            f, offsets[i + 1] = _edge_step(f, w, spec.node[i], spec.node[i + 1], spec, dk, step)
        allowed = spec.mask[i + 1][None, :]
        if windings_on:
            allowed = allowed & _rotation_ok(problem, i + 1, windings, start, rotation_limit_deg)
        np.copyto(f, np.inf, where=~allowed)
        if stop_when_dead and dead is None and not np.isfinite(f).any():
            dead = i + 1
    return _Trace(offsets=offsets, corner=corner, f_last=f, n_lo=n_lo, dead_row=dead)


def backtrack(problem: Problem, trace: _Trace, goal: int) -> DPResult | None:
    """The optimal path into column ``goal`` of the last row, or None if unreachable."""
    n_k = problem.n_k
    col = trace.f_last[:, goal]
    if not np.isfinite(col).any():
        return None
    n = int(np.argmin(col))
    value = float(col[n])
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    cols = np.zeros(n_k, dtype=np.int64)
    wind = np.zeros(n_k, dtype=np.int64)
    cols[-1], wind[-1] = goal, n
    turns = []
    c = goal
    for i in range(n_k - 2, -1, -1):
        jj = problem.junction_at[i]
        if jj >= 0:
            e_best, from_n, from_a, from_d = trace.corner[int(jj)]
            jg = problem.junctions[jj]
            e = int(e_best[n, c])
            a, d, n = int(from_a[n, e]), int(from_d[n, e]), int(from_n[n, e])
            t = (d * (jg.exit_q[e] - problem.col_corner[a])) % problem.n_c
            swept = float(d * t * problem.corner_step_deg)
            turns.append(
                CornerTurn(
                    junction=int(jj),
                    row=int(i),
                    from_deg=float(alpha[a]),
                    to_deg=float(alpha[a] + swept),
                    exit_deg=float(jg.exit_b[e]),
                    swept_deg=swept,
                )
            )
            c = a
        else:
            c = c + int(trace.offsets[i + 1][n, c])
        cols[i], wind[i] = c, n
    return DPResult(
        value=value,
        columns=cols,
        corners=tuple(reversed(turns)),
        windings=wind + trace.n_lo,
    )


def objective_spec(problem: Problem, objective: str, eps: float, mask=None) -> DPSpec:
    """The DP of one objective (``work``, ``mean`` → sum, ``max``) on the map's costs."""
    mode = {"work": "work", "mean": "sum", "max": "max"}[objective]
    return DPSpec(
        mode=mode,
        node=problem.cost,
        corner=problem.corner_cost,
        mask=problem.valid if mask is None else (problem.valid & mask),
        eps=eps,
    )


def solve_objective(
    problem: Problem,
    objective: str,
    eps: float,
    start: int,
    goal: int,
    rotation_limit_deg: float | None = None,
    mask: np.ndarray | None = None,
) -> DPResult | None:
    """Grid optimum of ``objective`` from ``start`` to ``goal``; None if the goal is unreachable.

    ``mask`` (n_k, n_a) further restricts the states (used to complete the corners of a fixed
    path). For ``max`` the value is the bottleneck ``M*`` and the path the lowest-mean one of it.
    """
    spec = objective_spec(problem, objective, eps, mask)
    res = backtrack(problem, run_dp(problem, spec, start, rotation_limit_deg), goal)
    if res is None:
        return None
    if objective == "mean":
        return DPResult(res.value / problem.n_k, res.columns, res.corners, res.windings)
    if objective == "work":
        return res
    cap = res.value * (1.0 + 1e-12) + 1e-300
    capped = DPSpec(
        mode="sum",
        node=problem.cost,
        corner=problem.corner_cost,
        mask=spec.mask & (problem.cost <= cap),
        cap=cap,
    )
    second = backtrack(problem, run_dp(problem, capped, start, rotation_limit_deg), goal)
    if second is None:  # cannot happen: the min-max path satisfies the cap
        return res
    return DPResult(
        value=res.value, columns=second.columns, corners=second.corners, windings=second.windings
    )


def complete_corners(
    problem: Problem, columns: np.ndarray, objective: str, eps: float
) -> tuple[CornerTurn, ...] | None:
    """Best corner turns for fixed rows (no rotation limit), or None if a corner has none.

    For each junction, among every (exit, sense) that is valid and reaches the next row's column
    within the rate limit: the lowest contribution to ``objective``, then the shortest turn.
    """
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    k = np.asarray(problem.costmap.k, dtype=float)
    turns = []
    for jg in problem.junctions:
        i = jg.row
        a, c = int(columns[i]), int(columns[i + 1])
        reach = np.abs(alpha[c] - jg.exit_b) <= jg.limit_deg + _TOL
        cc = problem.corner_cost[jg.index]
        best = None
        for sw in junction_sweeps(problem, jg, objective == "max", cols=[a]):
            ok = sw.ok[0] & reach
            if not ok.any():
                continue
            swept = sw.swept_deg[0]
            if objective == "work":
                enter = max(cc[problem.col_corner[a]] - problem.cost[i, a], 0.0)
                leave = np.maximum(problem.cost[i + 1, c] - cc[jg.exit_q], 0.0)
                length = np.hypot(k[i + 1] - k[i], alpha[c] - jg.exit_b)
                score = enter + sw.rise[0] + eps * (np.abs(swept) + length) + leave
            elif objective == "max":
                score = sw.max_cost[0]
            else:
                score = np.zeros_like(swept)
            order = np.lexsort((np.abs(swept), np.where(ok, score, np.inf)))
            e = int(order[0])
            key = (float(score[e]), float(abs(swept[e])))
            if best is None or key < best[0]:
                best = (key, e, float(swept[e]))
        if best is None:
            return None
        _, e, swept = best
        turns.append(
            CornerTurn(
                junction=jg.index,
                row=i,
                from_deg=float(alpha[a]),
                to_deg=float(alpha[a] + swept),
                exit_deg=float(jg.exit_b[e]),
                swept_deg=swept,
            )
        )
    return tuple(turns)
