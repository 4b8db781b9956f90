"""Exact dynamic programming over the cost map: the grid optimum of each objective.

The state is ``(row, column, winding)``; a path takes one column per row. Within an edge the step
from row ``i`` to ``i + 1`` is a sliding-window minimum over the rate window (numpy, vectorised
over δα); a run of rows whose rate windows are 0 (less than one column per row: δα stays
constant) is one vectorised step (``runs``). At a junction the step turns in place to every
corner exit (``corner_dp.corner_step``: range-minimum queries on the unrolled corner circle, or
the dense sweep tables for ``max``) and moves rate-limited from the exit to row ``i + 1``.

Objectives (same definitions as ``objectives.path_metrics``):

* ``work`` (Eq. 12): sum of ``max(0, c_next - c)`` over consecutive states (corner samples
  included) plus ε times the (k, δα°) length (corner sweeps count their swept angle);
* ``mean``: sum of row costs (divided by n_k for the value);
* ``max``: min-max DP for the bottleneck ``M*``, then a second, sum DP restricted to states and
  sweeps with cost ≤ ``M*``: the returned path has the lowest mean among all paths of maximum M*.

Windings: the accumulated tool rotation is ``δα + S_s + 360 N - δα_start`` (``S_s`` the sum of
the shifts before segment ``s``). With a rotation limit ``L`` the DP carries ``N`` and keeps
``|rotation| ≤ L`` at every row and corner exit; without a limit all windings merge.

Ties go to the lowest index in the candidate order: lowest predecessor column within an edge;
at a junction the shortest turn, then the forward sense (``corner_dp``); lowest exit; lowest
winding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.planning.corner_dp import corner_step
from rmp.planning.corners import exit_costs, junction_sweeps
from rmp.planning.edge_dp import EdgeRun, allowed_spans, edge_run, offset_tables
from rmp.planning.path import CornerTurn
from rmp.planning.problem import Problem
from rmp.tolerances import DP_CAP_ABS, DP_CAP_REL, DP_ROTATION_DEG


@dataclass(frozen=True)
class DPSpec:
    """What the DP minimises.

    ``mode`` is ``"sum"`` (node costs added), ``"max"`` (node and corner costs maxed) or
    ``"work"`` (Eq. 12); ``node`` shape (n_k, n_a) (the corner circles' costs are the map's);
    ``mask`` the allowed states (n_k, n_a); ``cap`` forbids corner sweeps costlier than it.
    A ``mask`` of shape (n_k, n_b, n_a) is a batch of ``n_b`` DPs on the same node costs, one
    per member, run side by side (no rotation limit: the winding axis is the member axis).
    """

    mode: str
    node: np.ndarray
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
    batch: bool = False
    second: np.ndarray | None = None  # edge_dp.EdgeRun.second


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
    return _within(base[None, :] + 360.0 * windings[:, None], limit)


def _within(rotation_deg: np.ndarray, limit: float) -> np.ndarray:
    """Where the accumulated rotation keeps within ``±limit`` (the DP's rotation test)."""
    return np.abs(rotation_deg) <= limit + DP_ROTATION_DEG


def _exit_rotation_ok(problem, jg, windings, start, limit):
    """Rotation-limit mask of a junction's corner exits, shape (n_w, n_e)."""
    alpha0 = float(problem.costmap.dalpha_deg[start])
    shift = problem.cum_shift_deg[problem.segment[jg.row + 1]]
    return _within(jg.exit_b[None, :] + shift + 360.0 * windings[:, None] - alpha0, limit)


def runs(problem: Problem) -> list[tuple[int, int, str]]:
    """The steps of the forward pass: ``(i0, i1, kind)`` moves from row ``i0`` to ``i1``.

    ``"corner"`` at a junction (``i1 = i0 + 1``), ``"edge"`` for one in-edge step with a rate
    window of at least one column, ``"hold"`` for a run of in-edge steps whose windows are 0
    (δα stays constant, all rows of the run at once).
    """
    cached = problem.cache.get("runs")
    if cached is not None:
        return cached
    out = []
    i, n = 0, problem.n_k - 1
    window, junction_at = problem.window.tolist(), problem.junction_at.tolist()
    while i < n:
        if junction_at[i] >= 0:
            out.append((i, i + 1, "corner"))
            i += 1
        elif window[i] > 0:
            out.append((i, i + 1, "edge"))
            i += 1
        else:
            j = i + 1
            while j < n and junction_at[j] < 0 and window[j] == 0:
                j += 1
            out.append((i, j, "hold"))
            i = j
    problem.cache["runs"] = out
    return out


def _grouped_runs(problem: Problem) -> list[tuple[int, int, str]]:
    """``runs`` with every stretch of consecutive ``"edge"`` steps merged into one
    ``(i_first, i_last, "edges")`` (``edge_dp.edge_run`` steps through them)."""
    cached = problem.cache.get("grouped_runs")
    if cached is not None:
        return cached
    out = []
    for i0, i1, kind in runs(problem):
        if kind == "edge" and out and out[-1][2] == "edges":
            out[-1] = (out[-1][0], i1, "edges")
        else:
            out.append((i0, i1, "edges" if kind == "edge" else kind))
    problem.cache["grouped_runs"] = out
    return out


def _hold(f, spec, k, i0, i1):
    """Rows ``i0 + 1 .. i1`` at the column of row ``i0`` (window 0): f at row i1 (n_w, n_a)."""
    rows = spec.node[i0 : i1 + 1]
    if spec.mode == "sum":
        return f + rows[1:].sum(axis=0)
    if spec.mode == "max":
        return np.maximum(f, rows[1:].max(axis=0))
    rise = np.maximum(np.diff(rows, axis=0), 0.0).sum(axis=0)
    return f + (rise + spec.eps * float(k[i1] - k[i0]))


def run_dp(
    problem: Problem,
    spec: DPSpec,
    start: int,
    rotation_limit_deg: float | None = None,
    stop_when_dead: bool = False,
) -> _Trace:
    """Forward pass from column ``start`` at row 0; keeps what backtracking needs.

    A batch ``spec`` (mask (n_k, n_b, n_a)) runs its members as the rows of ``f`` (n_b, n_a);
    every step is row by row, so each member gets the numbers of its own run.
    """
    n_a = problem.n_a
    batch = spec.mask.ndim == 3
    if batch and rotation_limit_deg is not None:
        raise ValueError("a batch of DPs takes no rotation limit")
    n_lo, n_hi = _winding_range(problem, start, rotation_limit_deg)
    windings = np.arange(n_lo, n_hi + 1)
    n_w = spec.mask.shape[1] if batch else windings.shape[0]
    windings_on = rotation_limit_deg is not None
    k = np.asarray(problem.costmap.k, dtype=float)
    offsets, second = offset_tables(problem, n_w)
    corner = {}
    f = np.full((n_w, n_a), np.inf)
    first = spec.node[0][..., start] if spec.mode != "work" else 0.0
    if batch:
        f[:, start] = np.where(spec.mask[0, :, start], first, np.inf)
    elif spec.mask[0, start]:
        f[-n_lo, start] = first
    dead = None if np.isfinite(f).any() else 0
    spans = allowed_spans(spec.mask)
    run = EdgeRun(problem, spec, spans, offsets, second, None, stop_when_dead)
    for i0, i1, kind in _grouped_runs(problem):
        if dead is not None and stop_when_dead:
            break
        if kind == "edges":  # in-edge steps i0 → i1, one segment (edge_dp)
            if windings_on:
                run.keep = _rotation_ok(problem, i1, windings, start, rotation_limit_deg)
            f, dead_at = edge_run(run, f, i0, i1)
            if dead is None and dead_at is not None:
                dead = dead_at
            continue
        if kind == "corner":
            jj = int(problem.junction_at[i0])
            jg = problem.junctions[jj]
            exit_ok = None
            if windings_on:
                exit_ok = _exit_rotation_ok(problem, jg, windings, start, rotation_limit_deg)
            f, choice = corner_step(problem, jg, f, spec, k[i1] - k[i0], windings_on, exit_ok)
            corner[jj] = choice
            allowed = spec.mask[i1]
        else:
            f = _hold(f, spec, k, i0, i1)
            allowed = np.logical_and.reduce(spec.mask[i0 + 1 : i1 + 1], axis=0)
        if windings_on:  # one segment: the same rotation bound on every row of a run
            f = np.where(_rotation_ok(problem, i1, windings, start, rotation_limit_deg), f, np.inf)
        before = f if (stop_when_dead and kind == "hold") else None
        f = np.where(allowed, f, np.inf)
        if stop_when_dead and dead is None and not np.isfinite(f).any():
            dead = i1 if before is None else _first_dead(spec, before, i0, i1)
    return _Trace(offsets, corner, f, n_lo, dead, batch, second)


def _first_dead(spec, f_held, i0, i1) -> int:
    """First row of the hold run ``i0 + 1 .. i1`` after which no state is left alive."""
    alive = np.isfinite(f_held).any(axis=0)
    cum = np.logical_and.accumulate(spec.mask[i0 + 1 : i1 + 1], axis=0) & alive[None, :]
    return int(i0 + 1 + np.flatnonzero(~cum.any(axis=1))[0])


def backtrack(problem: Problem, trace: _Trace, goal: int, member: int = 0) -> DPResult | None:
    """The optimal path into column ``goal`` of the last row, or None if unreachable;
    ``member`` of a batch trace (``run_dp``)."""
    n_k = problem.n_k
    col = trace.f_last[member : member + 1, goal] if trace.batch else trace.f_last[:, goal]
    if not np.isfinite(col).any():
        return None
    n = member if trace.batch else int(np.argmin(col))
    value = float(trace.f_last[n, goal])
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    turns, held = [], []  # held: (rows of the run, its column, its winding), last run first
    offsets = trace.offsets
    one_column = None if trace.second is None else (problem.window == 1).tolist()
    c, n_end = goal, n
    for i0, i1, kind in reversed(runs(problem)):
        if kind == "corner":
            jj = int(problem.junction_at[i0])
            e_best, from_n, from_a, from_s = trace.corner[jj]
            jg = problem.junctions[jj]
            e = int(e_best[n, c])
            a, swept, n = int(from_a[n, e]), float(from_s[n, e]), int(from_n[n, e])
            turns.append(CornerTurn.turning(jj, i0, alpha[a], swept, jg.exit_b[e]))
            c = a
        elif kind == "edge":
            o = offsets.item(i1, n, c)
            if one_column is not None and one_column[i0]:
                o = 1 if trace.second.item(i1, n, c) else o - 1
            c += o
        held.append((i1 - i0, c, n))  # a hold run keeps the column of its last row
    length, c_run, n_run = (np.asarray(v[::-1], dtype=np.int64) for v in zip(*held, strict=True))
    cols = np.append(np.repeat(c_run, length), goal)
    wind = np.append(np.repeat(n_run, length), n_end)
    return DPResult(
        value=value,
        columns=cols,
        corners=tuple(reversed(turns)),
        windings=np.zeros(n_k, dtype=np.int64) if trace.batch else wind + trace.n_lo,
    )


def _edge_columns(problem: Problem, trace: _Trace, members, c, i_first: int, i_last: int, cols):
    """Backtracking through the in-edge steps from row ``i_last`` to ``i_first`` for every
    member (batch trace) from its column ``c`` (n_m,) at row ``i_last``: writes the columns of
    rows ``i_first + 1 .. i_last - 1`` into ``cols`` and returns those of row ``i_first``."""
    offsets, second = trace.offsets, trace.second
    one_column = None if second is None else (problem.window == 1).tolist()
    block = np.empty((i_last - i_first, members.size), dtype=np.int64)
    for m, (n, col) in enumerate(zip(members.tolist(), c.tolist(), strict=True)):
        for i1 in range(i_last, i_first, -1):
            o = offsets.item(i1, n, col)
            if one_column is not None and one_column[i1 - 1]:  # edge_dp.EdgeRun.second
                o = 1 if second.item(i1, n, col) else o - 1
            col += o
            block[i1 - 1 - i_first, m] = col
    cols[i_first + 1 : i_last] = block[1:]
    return block[0]


def backtrack_batch(problem: Problem, trace: _Trace, goal: int) -> list[DPResult | None]:
    """``backtrack`` of every member of a batch trace (``run_dp``), all members at once: a
    corner's choices are read for all reachable members in one index, a stretch of in-edge
    steps member by member as scalars (fewer calls than an index per row)."""
    n_k = problem.n_k
    f_goal = trace.f_last[:, goal]
    members = np.flatnonzero(np.isfinite(f_goal))
    out: list[DPResult | None] = [None] * f_goal.shape[0]
    if members.size == 0:
        return out
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    c = np.full(members.size, goal, dtype=np.int64)
    cols = np.empty((n_k, members.size), dtype=np.int64)
    cols[n_k - 1] = goal
    turns = []  # (junction, row, from, swept, exit) arrays over the members
    for i0, i1, kind in reversed(_grouped_runs(problem)):
        if kind == "corner":
            jj = int(problem.junction_at[i0])
            e_best, _, from_a, from_s = trace.corner[jj]
            e = e_best[members, c]
            a, swept = from_a[members, e], from_s[members, e]
            turns.append((jj, int(i0), a, swept, problem.junctions[jj].exit_b[e]))
            c = a.astype(np.int64)
        elif kind == "edges":
            c = _edge_columns(problem, trace, members, c, i0, i1, cols)
            cols[i0] = c
            continue
        cols[i0:i1] = c  # a hold run keeps the column of its last row
    for m, n in enumerate(members.tolist()):
        corners = tuple(
            CornerTurn.turning(jj, row, alpha[a[m]], swept[m], exit_b[m])
            for jj, row, a, swept, exit_b in reversed(turns)
        )
        out[n] = DPResult(
            value=float(f_goal[n]),
            columns=np.ascontiguousarray(cols[:, m]),
            corners=corners,
            windings=np.zeros(n_k, dtype=np.int64),
        )
    return out


def objective_spec(problem: Problem, objective: str, eps: float, mask=None) -> DPSpec:
    """The DP of one objective (``work``, ``mean`` → sum, ``max``) on the map's costs."""
    mode = {"work": "work", "mean": "sum", "max": "max"}[objective]
    return DPSpec(
        mode=mode,
        node=problem.cost,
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
    return _min_mean_of_bottleneck(problem, res, spec.mask, start, goal, rotation_limit_deg)


def solve_objective_batch(
    problem: Problem,
    objective: str,
    eps: float,
    start: int,
    goal: int,
    masks: np.ndarray,
) -> list[DPResult | None]:
    """``solve_objective`` (no rotation limit) restricted to each member ``b`` of ``masks``
    (n_k, n_b, n_a; member b is ``masks[:, b]``, ``run_dp``'s layout): one batch DP for all of
    them, the same result for each as its own run.

    For ``max`` the bottleneck pass is batched and each member's capped second pass is its own.
    """
    mode = objective_spec(problem, objective, eps).mode
    member_masks = np.logical_and(masks, problem.valid[:, None, :])
    spec = DPSpec(mode=mode, node=problem.cost, mask=member_masks, eps=eps)
    trace = run_dp(problem, spec, start)
    out = []
    for b, res in enumerate(backtrack_batch(problem, trace, goal)):
        if res is None or objective == "work":
            out.append(res)
        elif objective == "mean":
            out.append(DPResult(res.value / problem.n_k, res.columns, res.corners, res.windings))
        else:
            out.append(_min_mean_of_bottleneck(problem, res, spec.mask[:, b], start, goal, None))
    return out


def _min_mean_of_bottleneck(problem, res: DPResult, mask, start, goal, limit) -> DPResult:
    """The ``max`` objective's second pass: the lowest-mean path among those whose bottleneck
    is ``res.value`` (``M*``, within ``DP_CAP_REL``/``DP_CAP_ABS``), on the states of ``mask``."""
    cap = res.value * (1.0 + DP_CAP_REL) + DP_CAP_ABS
    capped = DPSpec(
        mode="sum",
        node=problem.cost,
        mask=mask & (problem.cost <= cap),
        cap=cap,
    )
    second = backtrack(problem, run_dp(problem, capped, start, limit), goal)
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
    return complete_corners_many(problem, [columns], objective, eps)[0]


def complete_corners_many(
    problem: Problem, paths: list, objective: str, eps: float
) -> list[tuple[CornerTurn, ...] | None]:
    """``complete_corners`` of every path of ``paths`` (each (n_k,) columns): per junction the
    sweeps of all paths' (column, exit) pairs come from one ``junction_sweeps`` call (its tables
    are element by element the same numbers whatever columns and exits it is given)."""
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    turns: list[list | None] = [[] for _ in paths]
    for jg in problem.junctions:
        live = [n for n, t in enumerate(turns) if t is not None]
        if not live:
            break
        a_of = [int(paths[n][jg.row]) for n in live]
        c_of = [int(paths[n][jg.row + 1]) for n in live]
        ex_of = [np.flatnonzero(np.abs(c - jg.exit_col) <= jg.window) for c in c_of]
        cols, exits = np.unique(a_of), np.unique(np.concatenate(ex_of))
        sweeps = junction_sweeps(problem, jg, objective == "max", cols=cols, exits=exits)
        for n, a, c, ex in zip(live, a_of, c_of, ex_of, strict=True):
            ra, at = int(np.searchsorted(cols, a)), np.searchsorted(exits, ex)
            pairs = [_pair(sw, ra, at) for sw in sweeps]
            best = _fixed_rows_turn(problem, jg, a, c, ex, pairs, objective, eps)
            if best is None:
                turns[n] = None
                continue
            e, swept = best
            turns[n].append(CornerTurn.turning(jg.index, jg.row, alpha[a], swept, jg.exit_b[e]))
    return [None if t is None else tuple(t) for t in turns]


def _pair(sw, row: int, at: np.ndarray):
    """The sweeps of ``sw`` from its column ``row`` to its exits ``at``: ``(ok, rise, swept,
    max_cost or None)``, each (n_ex,)."""
    top = None if sw.max_cost is None else sw.max_cost[row, at]
    return sw.ok[row, at], sw.rise[row, at], sw.swept_deg[row, at], top


def _fixed_rows_turn(problem: Problem, jg, a, c, ex, pairs, objective: str, eps: float):
    """The best turn from column ``a`` of the junction row to column ``c`` of the next row
    through the exits ``ex`` (n_ex,) that reach ``c``, from the sweeps ``pairs`` of both senses
    (``_pair``): ``(exit, signed swept angle)`` or None when no valid turn reaches ``c``."""
    k = np.asarray(problem.costmap.k, dtype=float)
    step = problem.costmap.dalpha_step_deg
    i = jg.row
    cc = problem.corner_cost[jg.index]
    end_cost = exit_costs(problem, jg)[0][ex]
    best = None
    for ok, rise, swept, top in pairs:
        if not ok.any():
            continue
        if objective == "work":
            enter = max(cc[problem.col_corner[a]] - problem.cost[i, a], 0.0)
            leave = np.maximum(problem.cost[i + 1, c] - end_cost, 0.0)
            length = np.hypot(k[i + 1] - k[i], step * (c - jg.exit_col[ex]))
            score = enter + rise + eps * (np.abs(swept) + length) + leave
        elif objective == "max":
            score = top
        else:
            score = np.zeros_like(swept)
        order = np.lexsort((np.abs(swept), np.where(ok, score, np.inf)))
        e = int(order[0])
        key = (float(score[e]), float(abs(swept[e])))
        if ok[e] and (best is None or key < best[0]):
            best = (key, int(ex[e]), float(swept[e]))
    return None if best is None else best[1:]
