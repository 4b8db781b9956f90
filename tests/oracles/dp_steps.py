"""Steps of the grid DP as they were first written. Test oracles:

* ``edge_run``: the in-edge step one full-width row at a time (for each offset of the rate
  window the candidates of every column, the lower one kept: ties go to the first, the lowest
  predecessor column; then the allowed mask over the whole row), each step's move costs from
  ``work_extra`` row by row; ``rmp.planning.edge_dp.edge_run`` keeps f as the allowed stretch
  of columns and makes the move costs of all rows at once;
* ``complete_corners``: the best corner turns of a fixed path, the sweeps of each junction
  made for its one column and exits (``rmp.planning.grid.complete_corners_many`` makes them
  for the columns and exits of many paths at once);
* ``range_min``: the range minima of a corner's start columns from a table of the whole row
  (``rmp.planning.corner_dp._range_min`` tables the columns where f is finite);
* ``one_winding``: the best end of every corner exit by one lexicographic sort (exit, value,
  turn, full turns) per row; ``rmp.planning.corner_dp._one_winding`` compares each exit's ends
  in turn.
"""

from __future__ import annotations

import numpy as np

from rmp.planning import grid
from rmp.planning.corner_dp import _Best
from rmp.planning.corners import junction_sweeps
from rmp.planning.edge_dp import work_extra
from rmp.planning.path import CornerTurn
from rmp.planning.problem import Problem
from rmp.planning.range_extremum import SparseTable


def edge_step(f, w, c0, c1, spec, dk, step, extra=None, off=None):
    """One in-edge step of f (n_w, n_a): f of row ``i + 1`` before the mask and the offsets
    (n_w, n_a), written into ``off`` when given."""
    n_w, n_a = f.shape
    work = spec.mode == "work"
    if work and extra is None:
        extra = work_extra(w, c0, c1, spec.eps, dk, step)
    best = np.full((n_w, n_a), np.inf)
    if off is None:
        off = np.full((n_w, n_a), -w, dtype=np.int16)
    else:
        off.fill(-w)
    for n, o in enumerate(range(-w, w + 1)):
        lo, hi = max(-o, 0), min(n_a - o, n_a)  # columns j whose predecessor j + o exists
        if lo >= hi:
            continue
        src = f[:, lo + o : hi + o]
        cand = src + extra[n, lo:hi] if work else src
        if n == 0:
            best[:, lo:hi] = cand
            continue
        cur = best[:, lo:hi]
        np.copyto(off[:, lo:hi], o, where=cand < cur)
        np.minimum(cur, cand, out=cur)
    if spec.mode == "sum":
        best += c1
    elif spec.mode == "max":
        np.maximum(best, c1, out=best)
    return best, off


def edge_run(run, f, i_first, i_last):
    """``rmp.planning.edge_dp.edge_run`` by ``edge_step``, row by row over whole rows."""
    problem, spec = run.problem, run.spec
    k = np.asarray(problem.costmap.k, dtype=float)
    step = problem.costmap.dalpha_step_deg
    for i0 in range(i_first, i_last):
        i1 = i0 + 1
        w = int(problem.window[i0])
        dk = k[i1] - k[i0]
        f, off = edge_step(
            f, w, spec.node[i0], spec.node[i1], spec, dk, step, None, run.offsets[i1]
        )
        if w == 1:  # the tables of a one-column window (``EdgeRun``): middle wins, upper wins
            run.second[i1] = off == 1
            run.offsets[i1] = off == 0
        if run.keep is not None:
            f = np.where(run.keep, f, np.inf)
        f = np.where(spec.mask[i1], f, np.inf)
        if run.stop_when_dead and not np.isfinite(f).any():
            return np.full_like(f, np.inf), i1
    return f, None


def one_winding(st, per_end, n_e: int):
    """``rmp.planning.corner_dp._one_winding`` by a lexicographic sort of every row's ends."""
    n_r = per_end.value.shape[0]
    out = _Best.empty(n_r, n_e)
    v, s = per_end.value, per_end.swept
    e_of = np.broadcast_to(st.e_of, v.shape)
    order = np.lexsort((np.broadcast_to(st.j_of, v.shape), np.abs(s), v, e_of))  # per row
    e_sorted = np.sort(st.e_of)  # every row's exits in its order (the first key)
    first = order[:, np.flatnonzero(np.r_[True, np.diff(e_sorted) != 0])]
    e = st.e_of[first[0]]
    out.value[:, e] = np.take_along_axis(v, first, axis=1)
    out.column[:, e] = np.take_along_axis(per_end.column, first, axis=1)
    out.swept[:, e] = np.take_along_axis(s, first, axis=1)
    out.winding[:, e] = np.arange(n_r)[:, None]
    return out


def complete_corners(
    problem: Problem, columns: np.ndarray, objective: str, eps: float
) -> tuple[CornerTurn, ...] | None:
    """Best corner turns for fixed rows (no rotation limit), or None if a corner has none.

    For each junction, among every (exit, sense) that is valid and reaches the next row's column
    within the rate limit: the lowest contribution to ``objective``, then the shortest turn.
    """
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    turns = []
    for jg in problem.junctions:
        a, c = int(columns[jg.row]), int(columns[jg.row + 1])
        best = _fixed_rows_turn(problem, jg, a, c, objective, eps)
        if best is None:
            return None
        e, swept = best
        turns.append(CornerTurn.turning(jg.index, jg.row, alpha[a], swept, jg.exit_b[e]))
    return tuple(turns)


def _fixed_rows_turn(problem: Problem, jg, a: int, c: int, objective: str, eps: float):
    """The best turn from column ``a`` of the junction row to column ``c`` of the next row:
    ``(exit, signed swept angle)`` or None when no valid turn reaches ``c``. The sweeps are
    this path's own (``junction_sweeps`` of column ``a`` and the exits that reach ``c``); they
    are scored by the module's ``grid._fixed_rows_turn``, as the shared sweeps are."""
    ex = np.flatnonzero(np.abs(c - jg.exit_col) <= jg.window)  # exits that reach column c
    sweeps = junction_sweeps(problem, jg, objective == "max", cols=[a], exits=ex)
    pairs = [grid._pair(sw, 0, np.arange(ex.size)) for sw in sweeps]
    return grid._fixed_rows_turn(problem, jg, a, c, ex, pairs, objective, eps)


def range_min(values, q, prefer, span):
    """``rmp.planning.corner_dp._range_min`` from a table of the whole row (``span`` unused)."""
    del span
    return SparseTable(values, "min", prefer, with_index=True).arg_extremum(q)
