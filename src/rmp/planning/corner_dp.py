"""The junction step of the dynamic programme: row ``i`` → corner turn → exit → row ``i + 1``.

The corner circle is unrolled onto a line of samples, ``v = (θ - θ_0) / step`` (unwrapped, so a
column ``a`` sits at the integer ``u_a`` and one exit ``b`` at ``x = pos + n_c · j`` for every
full turn ``j``). A forward turn from ``u_a`` to ``x`` sweeps ``[u_a, x]`` with
``x - n_c < u_a ≤ x``, a backward one ``[x, u_a]`` with ``x < u_a < x + n_c``; it is valid when
every sample it covers is valid, including both neighbours of an end between samples.

For the ``sum`` and ``work`` objectives the sweep's cost separates into a part of the start and
a part of the end (Eq. 12 on the line: prefix sums ``UP``/``DOWN`` of the positive variations
in either sense plus ``ε`` times the angle), and the valid starts of an end form a contiguous
range of columns (bounded by the nearest invalid sample). Every end is then answered by one
range-minimum query over the columns, O((n_a + n_e) log n_a) per junction; a cap on the swept
costs (the second pass of ``max``) only adds blockers. The ``max`` objective itself (a
bottleneck over the swept samples) uses the dense n_a × n_e sweep tables of
``corners.junction_sweeps``.

Ties: the lowest value, then the shortest turn, then the forward sense, then the lowest full
turn ``j``; between columns of equal value and turn (two columns on one corner sample), the
lowest column.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.planning.corners import exit_costs, junction_sweeps
from rmp.planning.prefix_sums import prefix_sum, variations
from rmp.planning.problem import JunctionGeometry, Problem
from rmp.planning.range_extremum import RangeQueries, SparseTable, range_queries


def _better(value, swept, cur_value, cur_swept) -> np.ndarray:
    """Where a candidate turn beats the current one: a lower value, then a shorter turn."""
    return (value < cur_value) | ((value == cur_value) & (np.abs(swept) < np.abs(cur_swept)))


@dataclass
class _Sense:
    """The candidate ends one sense of turn can reach, their column ranges and cost tails."""

    sel: np.ndarray
    queries: RangeQueries
    x: np.ndarray
    rise: np.ndarray


@dataclass
class _Static:
    """What a junction's separable step needs besides ``f`` (cached per problem)."""

    v_lo: int
    ua: np.ndarray
    up: np.ndarray
    down: np.ndarray
    e_of: np.ndarray
    j_of: np.ndarray
    senses: tuple
    slots: tuple | None = None


def _ends(problem: Problem, jg: JunctionGeometry, u0: int, cap: float | None):
    """Every exit at every full turn ``j`` that has starting columns in reach (within a turn of
    the columns ``u0 .. u0 + n_a - 1``) and, under a cap, a cost within it: line coordinates
    ``x = pos + n_c · j`` (n_x,), the exit and the ``j`` of each."""
    n_c, n_a, n_e = problem.n_c, problem.n_a, jg.n_e
    js = np.arange(int(np.floor((u0 - n_c) / n_c)) - 1, int(np.ceil((u0 + n_a + n_c) / n_c)) + 2)
    x = (jg.exit_pos[:, None] + n_c * js[None, :]).ravel()  # line coordinates
    e_of = np.repeat(np.arange(n_e), js.shape[0])
    j_of = np.tile(js, n_e)
    keep = (x > u0 - n_c) & (x < u0 + n_a - 1 + n_c)
    if cap is not None:
        keep &= (exit_costs(problem, jg)[0] <= cap)[e_of]
    return x[keep], e_of[keep], j_of[keep]


def _static(problem: Problem, jg: JunctionGeometry, cap: float | None) -> _Static:
    """The unrolled corner circle around the columns and every (exit, full turn) end on it.

    A blocker of a sweep is an invalid sample, or one costlier than ``cap``; the far neighbour
    of an end between samples needs validity alone, the end itself a cost within ``cap``.
    """
    n_c, n_a = problem.n_c, problem.n_a
    c_step = problem.corner_step_deg
    c0 = float(problem.costmap.corner_alpha_deg[0])
    u0 = int(np.rint((float(problem.costmap.dalpha_deg[0]) - c0) / c_step))
    v_lo = u0 - n_c - 2
    v = np.arange(v_lo, u0 + n_a + n_c + 3)
    q = np.mod(v, n_c)
    c = problem.corner_cost[jg.index][q]
    bad = ~problem.corner_valid[jg.index][q]
    block = bad if cap is None else (bad | (c > cap))
    var = variations(c)
    d, up, down = var.step, var.up, var.down
    n_line = v.shape[0]
    line = np.arange(n_line)
    prev_bad = np.maximum.accumulate(np.where(block, line, -1))
    next_bad = np.minimum.accumulate(np.where(block, line, n_line)[::-1])[::-1]
    ua = u0 + np.arange(n_a) - v_lo  # line index of each column
    col0 = int(ua[0])
    x, e_of, j_of = _ends(problem, jg, u0, cap)
    on = (jg.exit_frac == 0.0)[e_of]
    frac = jg.exit_frac[e_of]
    # floor(x) as a line index (x is an integer exactly when the exit is on a sample)
    hi_s = np.where(on, np.rint(x), np.floor(x)).astype(np.int64) - v_lo
    low_s = hi_s + np.where(on, 0, 1)  # ceil(x)
    # forward: u_a ∈ [max(blocker before hi + 1, hi - n_c + 1), hi]; off-grid: hi + 1 valid
    lo_f = np.maximum(np.maximum(prev_bad[hi_s] + 1, hi_s - n_c + 1) - col0, 0)
    hi_f = np.minimum(hi_s - col0, n_a - 1)
    ok_f = (lo_f <= hi_f) & (on | ~bad[np.minimum(hi_s + 1, n_line - 1)])
    rise_f = up[hi_s] + frac * np.maximum(d[np.minimum(hi_s, d.shape[0] - 1)], 0.0)
    # backward: u_a ∈ [hi + 1, min(blocker after ceil x - 1, hi + n_c - on)]; off-grid: hi valid
    lo_b = np.maximum(hi_s + 1 - col0, 0)
    top_b = np.minimum(next_bad[low_s] - 1, hi_s + n_c - on.astype(np.int64))
    hi_b = np.minimum(top_b - col0, n_a - 1)
    ok_b = (lo_b <= hi_b) & (on | ~bad[hi_s])
    part = np.where(on, 0.0, 1.0 - frac)
    rise_b = -down[low_s] + part * np.maximum(-d[low_s - 1], 0.0)
    senses = []
    for ok, lo, hi, rise in ((ok_f, lo_f, hi_f, rise_f), (ok_b, lo_b, hi_b, rise_b)):
        sel = np.flatnonzero(ok)
        senses.append(_Sense(sel, range_queries(lo[sel], hi[sel]), x[sel], rise[sel]))
    return _Static(v_lo, ua, up, down, e_of, j_of, tuple(senses))


@dataclass
class _Best:
    """The best turn found so far into each target, arrays (n_w, n_t): its value, source
    winding and column and signed swept angle."""

    value: np.ndarray
    winding: np.ndarray
    column: np.ndarray
    swept: np.ndarray

    @classmethod
    def empty(cls, n_w: int, n_t: int) -> _Best:
        zeros = np.zeros((n_w, n_t), dtype=np.int64)
        return cls(np.full((n_w, n_t), np.inf), zeros, zeros.copy(), np.zeros((n_w, n_t)))

    def offer(self, index, value, swept, column, winding=None) -> None:
        """Keep the candidates at ``index`` that beat the current ones (``_better``)."""
        cur_v, cur_s = self.value[index], self.swept[index]
        better = _better(value, swept, cur_v, cur_s)
        self.value[index] = np.where(better, value, cur_v)
        self.swept[index] = np.where(better, swept, cur_s)
        self.column[index] = np.where(better, column, self.column[index])
        if winding is not None:
            self.winding[index] = np.where(better, winding, self.winding[index])

    def returns(self):
        """``(g, from_n, from_a, from_swept)``, the junction step's choices."""
        return self.value, self.winding, self.column, self.swept


def _separable_static(problem: Problem, jg: JunctionGeometry, cap: float | None) -> _Static:
    """``_static`` of the junction, cached per problem without a cap."""
    if cap is not None:
        return _static(problem, jg, cap)
    key = ("separable", jg.index)
    st = problem.cache.get(key)
    if st is None:
        st = problem.cache[key] = _static(problem, jg, None)
    return st


def _start_values(problem: Problem, jg: JunctionGeometry, st: _Static, f: np.ndarray, spec):
    """``f`` plus the start columns' part of the sweep cost, forwards and backwards (n_w, n_a):
    for ``work`` the rise onto the corner, ``-UP[u_a]`` / ``+DOWN[u_a]`` and ``∓ε·step·u_a``."""
    if spec.mode != "work":
        return f, f
    ua, v_lo = st.ua, st.v_lo
    cc = problem.corner_cost[jg.index]
    enter = np.maximum(cc[problem.col_corner] - spec.node[jg.row], 0.0)
    lin = spec.eps * problem.corner_step_deg * (ua + v_lo)
    return f + (enter - st.up[ua] - lin), f + (enter + st.down[ua] + lin)


def _finite_span(f: np.ndarray) -> tuple[int, int]:
    """The columns ``j0 .. j1 - 1`` from the first to the last finite entry of ``f`` (n_w, n_a)
    in any row; ``(0, 0)`` when there is none."""
    live = np.isfinite(f).any(axis=0)
    if not live.any():
        return 0, 0
    return int(live.argmax()), int(live.shape[0] - live[::-1].argmax())


def _range_min(values: np.ndarray, q: RangeQueries, prefer: str, span: tuple[int, int]):
    """The minima of ``values`` (n_w, n_a) over the queries ``q`` and where they are (ties by
    ``prefer``), from a table of the columns ``span`` alone: every finite value lies there, so
    every finite minimum and its place are those of the whole row; a query outside the span is
    inf (its place is then of no use)."""
    j0, j1 = span
    if (j0, j1) == (0, values.shape[-1]):
        return SparseTable(values, "min", prefer, with_index=True).arg_extremum(q)
    if j0 >= j1:
        shape = (values.shape[0],) + q.first.shape
        return np.full(shape, np.inf), np.zeros(shape, dtype=np.int64)
    lo = np.maximum(q.first, j0)
    hi = np.minimum(q.second + (1 << q.level) - 1, j1 - 1)
    empty = lo > hi
    lo, hi = np.where(empty, j0, lo) - j0, np.where(empty, j0, hi) - j0
    table = SparseTable(values[:, j0:j1], "min", prefer, with_index=True)
    val, at = table.arg_extremum(range_queries(lo, hi))
    return np.where(empty[None, :], np.inf, val), at + j0


def _best_per_end(problem: Problem, jg: JunctionGeometry, st: _Static, f, spec) -> _Best:
    """The best start column of every (exit, full turn) end, both senses: one range-minimum
    query per end and sense, shape (n_w, n_x)."""
    n_w = f.shape[0]
    c_step = problem.corner_step_deg
    f_fwd, f_bwd = _start_values(problem, jg, st, f, spec)
    best = _Best.empty(n_w, st.e_of.shape[0])
    span = _finite_span(f)
    # forward first: it keeps exact ties; within a sense the shortest turn (``prefer``)
    for direction, values, prefer, sense in (
        (1, f_fwd, "high", st.senses[0]),
        (-1, f_bwd, "low", st.senses[1]),
    ):
        if sense.sel.size == 0:
            continue
        val, a_sel = _range_min(values, sense.queries, prefer, span)
        if spec.mode == "work":
            val = val + (sense.rise + direction * spec.eps * c_step * sense.x)[None, :]
        swept = np.abs(sense.x[None, :] - (st.ua[a_sel] + st.v_lo)) * c_step
        best.offer((slice(None), sense.sel), val, direction * swept, a_sel)
    return best


def _exit_slots(st: _Static) -> tuple[np.ndarray, list[np.ndarray]]:
    """The exits that have ends (ascending) and, per full-turn rank ``q``, the index of each
    exit's ``q``-th end in ascending ``j`` (-1 where the exit has fewer): ``_ends`` lists the
    ends exit by exit, ``j`` ascending. Cached on ``st``."""
    if st.slots is None:
        exits, first, count = np.unique(st.e_of, return_index=True, return_counts=True)
        q = np.arange(int(count.max(initial=0)))
        slot = np.where(q[None, :] < count[:, None], first[:, None] + q[None, :], -1)
        st.slots = (exits, [slot[:, n] for n in range(slot.shape[1])])
    return st.slots


def _one_winding(st: _Static, per_end: _Best, n_e: int) -> _Best:
    """Per exit the best of its ends, lexicographically (value, shorter turn, lower j); row by
    row (one winding, or the members of a batch DP: each row's source is itself). The ends of
    an exit are compared in ascending j, a later one kept only when strictly better."""
    n_r = per_end.value.shape[0]
    out = _Best.empty(n_r, n_e)
    exits, slots = _exit_slots(st)
    if exits.size == 0:
        return out
    v, s, c = per_end.value, per_end.swept, per_end.column
    idx = slots[0]
    bv, bs, bc = v[:, idx], s[:, idx], c[:, idx]
    for idx in slots[1:]:
        has = idx >= 0
        at = np.where(has, idx, 0)
        cv, cs = v[:, at], s[:, at]
        better = _better(cv, cs, bv, bs) & has[None, :]
        bv = np.where(better, cv, bv)
        bs = np.where(better, cs, bs)
        bc = np.where(better, c[:, at], bc)
    out.value[:, exits], out.swept[:, exits], out.column[:, exits] = bv, bs, bc
    out.winding[:, exits] = np.arange(n_r)[:, None]
    return out


def _merge_windings(jg: JunctionGeometry, st: _Static, per_end: _Best, n_w: int) -> _Best:
    """Per exit and winding the best end: an end of full turn ``j`` shifts the winding by
    ``dn = j - m_e`` (shorter turn on ties, then lower j)."""
    out = _Best.empty(n_w, jg.n_e)
    e_of, j_of = st.e_of, st.j_of
    dn_all = j_of - jg.exit_m[e_of]
    src_all = np.arange(n_w)
    for jv in np.unique(j_of):
        at_j = j_of == jv
        for dn in np.unique(dn_all[at_j]):
            cand = np.flatnonzero(at_j & (dn_all == dn))
            dst = src_all + int(dn)
            m = (dst >= 0) & (dst < n_w)
            src, dst = src_all[m], dst[m]
            if src.size == 0:
                continue
            pick = np.ix_(src, cand)
            out.offer(
                np.ix_(dst, e_of[cand]),
                per_end.value[pick],
                per_end.swept[pick],
                per_end.column[pick],
                src[:, None],
            )
    return out


def separable_step(problem: Problem, jg: JunctionGeometry, f: np.ndarray, spec, windings_on):
    """Best turn into every exit for ``sum`` / ``work`` specs (with or without a cap on the
    swept samples): ``g`` (n_w, n_e) and the choices.

    Returns ``g, from_n, from_a, from_swept`` (each (n_w, n_e)): value on arriving at the exit
    (before the move to row ``i + 1``), the source winding and column and the signed turn.
    """
    st = _separable_static(problem, jg, spec.cap)
    per_end = _best_per_end(problem, jg, st, f, spec)
    if not windings_on:
        return _one_winding(st, per_end, jg.n_e).returns()
    return _merge_windings(jg, st, per_end, f.shape[0]).returns()


def _reachable_exits(jg: JunctionGeometry, spec) -> np.ndarray:
    """The exits that reach an allowed column of row ``i + 1`` within their window (of any
    member of a batch DP)."""
    n_a = spec.mask.shape[-1]
    row = spec.mask[jg.row + 1]
    allowed = prefix_sum(row if row.ndim == 1 else row.any(axis=0))
    lo = np.clip(jg.exit_col - jg.window, 0, n_a)
    hi = np.clip(jg.exit_col + jg.window + 1, 0, n_a)
    return np.flatnonzero(allowed[hi] - allowed[lo] > 0)


def _sweep_cost(problem: Problem, jg: JunctionGeometry, sw, spec, cols) -> np.ndarray:
    """The cost of every sweep of ``sw`` for the spec, inf where invalid, shape (n_cols, n_ex)."""
    ok = sw.ok
    if spec.cap is not None:
        ok = ok & (sw.max_cost <= spec.cap)
    if spec.mode == "sum":
        return np.where(ok, 0.0, np.inf)
    if spec.mode == "max":
        return np.where(ok, sw.max_cost, np.inf)
    cc = problem.corner_cost[jg.index]
    enter = np.maximum(cc[problem.col_corner[cols]] - spec.node[jg.row, cols], 0.0)
    return np.where(ok, enter[:, None] + sw.rise + spec.eps * np.abs(sw.swept_deg), np.inf)


def _offer_class(best: _Best, fc, kv, swept, cols, dn: int, mode: str) -> None:
    """Offer the best start column of every exit for sweeps ``kv`` (n_cols, n_ex) of one
    winding shift ``dn`` from ``fc`` (n_w, n_cols)."""
    n_w = fc.shape[0]
    if mode == "max":
        cand = np.maximum(fc[:, :, None], kv[None, :, :])  # (n_w, n_cols, n_ex)
    else:
        cand = fc[:, :, None] + kv[None, :, :]
    a_best = cand.argmin(axis=1)
    val = np.take_along_axis(cand, a_best[:, None, :], axis=1)[:, 0, :]
    src = np.arange(n_w)
    dst = src + int(dn)
    keep = (dst >= 0) & (dst < n_w)
    src, dst = src[keep], dst[keep]
    s = np.take_along_axis(swept, a_best[src], axis=0)
    best.offer((dst,), val[src], s, cols[a_best[src]], src[:, None])


def dense_step(problem: Problem, jg: JunctionGeometry, f: np.ndarray, spec, windings_on):
    """Best turn into every exit from the dense sweep tables (any spec, ``max`` and capped).

    Only columns reachable in ``f`` and exits that reach an allowed column of row ``i + 1`` are
    tabulated. Same returns as ``separable_step``.
    """
    n_w = f.shape[0]
    out = _Best.empty(n_w, jg.n_e)
    cols = np.flatnonzero(np.isfinite(f).any(axis=0))
    ex = _reachable_exits(jg, spec)
    if cols.size == 0 or ex.size == 0:
        return out.returns()
    fc = f[:, cols]
    best = _Best.empty(n_w, ex.size)
    need_max = spec.mode == "max" or spec.cap is not None
    for sw in junction_sweeps(problem, jg, need_max, cols=cols, exits=ex):
        kmat = _sweep_cost(problem, jg, sw, spec, cols)
        if not windings_on:
            _offer_class(best, fc, kmat, sw.swept_deg, cols, 0, spec.mode)
            continue
        dn = sw.turns - jg.exit_m[ex][None, :]
        ok = np.isfinite(kmat)
        for v in np.unique(dn[ok]) if ok.any() else ():
            kv = np.where(dn == v, kmat, np.inf)
            _offer_class(best, fc, kv, sw.swept_deg, cols, int(v), spec.mode)
    out.value[:, ex], out.winding[:, ex] = best.value, best.winding
    out.column[:, ex], out.swept[:, ex] = best.column, best.swept
    return out.returns()


def corner_step(problem, jg, f, spec, dk, windings_on, exit_ok=None):
    """Junction step: f at row ``i + 1`` (n_w, n_a) and the choices for backtracking.

    The turn into every exit (``separable_step`` or ``dense_step``), then the rate-limited move
    from each exit to the columns of row ``i + 1`` within its window (a band of 2w + 1 offsets;
    ties keep the lowest exit). ``exit_ok`` (n_w, n_e) marks the exits within the rotation limit.
    """
    n_w, n_a = f.shape
    if spec.mode == "max":
        g, from_n, from_a, from_s = dense_step(problem, jg, f, spec, windings_on)
    else:
        g, from_n, from_a, from_s = separable_step(problem, jg, f, spec, windings_on)
    if exit_ok is not None:
        g = np.where(exit_ok, g, np.inf)
    w = jg.window
    step = problem.costmap.dalpha_step_deg
    c1 = spec.node[jg.row + 1]
    end_cost, _ = exit_costs(problem, jg)
    cols = np.arange(n_a)
    val = np.full((n_w, n_a), np.inf)
    e_best = np.zeros((n_w, n_a), dtype=np.int64)
    for o in range(w, -w - 1, -1):  # exit e = j - o + w reaches column j, e ascending
        e = cols - o + w
        cand = g[:, e]
        if spec.mode == "work":
            rise = np.maximum(c1 - end_cost[e], 0.0)
            cand = cand + (rise + spec.eps * float(np.hypot(dk, step * o)))
        better = cand < val
        np.copyto(val, cand, where=better)
        np.copyto(e_best, e[None, :], where=better)
    if spec.mode == "sum":
        val = val + c1
    elif spec.mode == "max":
        val = np.maximum(val, c1)
    return val, (e_best, from_n, from_a, from_s)
