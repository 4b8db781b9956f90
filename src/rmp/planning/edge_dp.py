"""The in-edge steps of the dynamic programme: row ``i`` → row ``i + 1`` within an edge.

For a rate window of ``w`` columns, ``f_{i+1}[j] = min_{o=-w..w} f_i[j + o] + x_o[j]`` then the
node term of the mode: ``x_o[j] = max(c_{i+1}[j] - c_i[j + o], 0) + ε·|(Δk, step·o)|`` for
``work`` (Eq. 12), 0 for ``sum`` and ``max``, which add or max the node cost of row ``i + 1``.
Ties keep the lowest offset, i.e. the lowest predecessor column. States outside the allowed
mask are inf.

``edge_run`` runs a stretch of consecutive in-edge steps on the columns between the first and
last allowed state of each row (``allowed_spans``) and keeps ``f`` as that stretch of columns
from row to row: a tube of the T-RRT's refinement covers a fraction of the row, and every numpy
call of a step works on that fraction alone (the steps are sequential, the cost per row is
that of a few calls on small arrays).
"""

from __future__ import annotations

import numpy as np

from rmp.planning.problem import Problem

#: Largest work table (states × offsets) ``cached_work_table`` keeps for a map (8 B each).
WORK_EXTRA_CACHE_STATES = 4_000_000


def work_extra(w, c0, c1, eps, dk, step) -> np.ndarray:
    """The work of every in-edge move to row ``i + 1`` (Eq. 12), one row per offset ``-w..w``:
    ``max(c1 - c0[j + o], 0) + ε·|(Δk, step·o)|``, shape (2w + 1, n_a) (predecessors outside the
    columns cost 0 here; their f is inf)."""
    n_a = c1.shape[0]
    cp = np.zeros(n_a + 2 * w)
    cp[w : w + n_a] = c0
    out = np.empty((2 * w + 1, n_a))
    for n, o in enumerate(range(-w, w + 1)):
        extra = np.maximum(c1 - cp[w + o : w + o + n_a], 0.0)
        extra += eps * float(np.hypot(dk, step * o))
        out[n] = extra
    return out


def cached_work_table(problem: Problem, spec) -> dict | None:
    """``work_extra`` of every in-edge step on the map's own costs (row → (2w + 1, n_a)), kept
    in ``problem.cache`` per ε (the snapping and tube DPs of every T-RRT tree and the grid
    optimum share it) while it stays below ``WORK_EXTRA_CACHE_STATES`` states and made at once
    on first use (``_work_tables``); None for other node costs or a larger table."""
    if spec.node is not problem.cost:
        return None
    key = ("work_extra", float(spec.eps))
    table = problem.cache.get(key)
    if table is None:
        if problem.n_k * problem.n_a * (2 * int(problem.window.max(initial=0)) + 1) > (
            WORK_EXTRA_CACHE_STATES
        ):
            return None
        step = problem.costmap.dalpha_step_deg
        table = problem.cache[key] = _work_tables(problem, spec.eps, step)
    return table


def _work_tables(problem: Problem, eps: float, step: float) -> dict:
    """``work_extra`` of every in-edge step (window ≥ 1), the steps of one window at once: the
    same operations on the same numbers, element by element. A dict row → (2w + 1, n_a)."""
    k = np.asarray(problem.costmap.k, dtype=float)
    cost, n_a = problem.cost, problem.n_a
    in_edge = (problem.junction_at[:-1] < 0) & (problem.window > 0)
    out = {}
    for w in np.unique(problem.window[in_edge]).tolist():
        rows = np.flatnonzero(in_edge & (problem.window == w))
        cp = np.zeros((rows.shape[0], n_a + 2 * w))
        cp[:, w : w + n_a] = cost[rows]
        c1 = cost[rows + 1]
        dk = (k[rows + 1] - k[rows])[:, None]
        length = eps * np.hypot(dk, step * np.arange(-w, w + 1)[None, :])  # (n_rows, 2w + 1)
        tab = np.empty((rows.shape[0], 2 * w + 1, n_a))
        for n in range(2 * w + 1):  # in place: no temporaries of the table's size
            part = tab[:, n]
            np.subtract(c1, cp[:, n : n + n_a], out=part)
            np.maximum(part, 0.0, out=part)
            part += length[:, n : n + 1]
        out.update(zip(rows.tolist(), tab, strict=True))
    return out


def span_work_extra(w, c0, c1, eps, dk, step, j0: int, j1: int, lengths=None) -> np.ndarray:
    """``work_extra(w, c0, c1, eps, dk, step)[:, j0:j1]`` made for those columns alone (the
    same operations on the same numbers: the differences of all offsets, then their positive
    parts and lengths at once), shape (2w + 1, j1 - j0). ``lengths``: ``move_lengths`` of the
    step when the caller has it."""
    n_a, m = c1.shape[0], j1 - j0
    s0, s1 = max(j0 - w, 0), min(j1 + w, n_a)
    if s0 == j0 - w and s1 == j1 + w:
        cp = c0[s0:s1]  # c0 of the predecessors j0 - w .. j1 + w - 1
    else:
        cp = np.zeros(m + 2 * w)  # 0 off the grid
        cp[s0 - j0 + w : s1 - j0 + w] = c0[s0:s1]
    out = np.empty((2 * w + 1, m))
    c1s = c1[j0:j1]
    for n in range(2 * w + 1):
        np.subtract(c1s, cp[n : n + m], out=out[n])
    np.maximum(out, 0.0, out=out)
    out += move_lengths(w, eps, dk, step) if lengths is None else lengths
    return out


def move_lengths(w: int, eps: float, dk: float, step: float) -> np.ndarray:
    """``ε·|(Δk, step·o)|`` of the offsets ``o = -w..w`` (Eq. 12's length term) as a column
    (2w + 1, 1), each ``eps * float(np.hypot(dk, step * o))``."""
    return np.asarray([eps * float(np.hypot(dk, step * o)) for o in range(-w, w + 1)])[:, None]


def _narrow(spans: list[tuple[int, int]], n_a: int) -> bool:
    """Whether a DP's allowed spans cover less than half the columns on average (a tube's:
    its move costs are then made row by row for the span, not tabled for the whole map)."""
    return 2 * sum(j1 - j0 for j0, j1 in spans) < n_a * len(spans)


def allowed_spans(mask: np.ndarray) -> list[tuple[int, int]]:
    """Per row the columns ``j0 .. j1 - 1`` from the first to the last allowed state of any
    member, ``mask`` (n_k, n_a) or (n_k, n_b, n_a); ``(0, 0)`` for a row without one."""
    live = mask if mask.ndim == 2 else mask.any(axis=1)
    n_a = live.shape[1]
    some = live.any(axis=1)
    j0 = np.where(some, live.argmax(axis=1), 0)
    j1 = np.where(some, n_a - live[:, ::-1].argmax(axis=1), 0)
    return list(zip(j0.tolist(), j1.tolist(), strict=True))


def _best_offset(pad: np.ndarray, w: int, m: int, extra):
    """The best of the ``2w + 1`` predecessors of each of ``m`` columns: ``pad`` (n_w, m + 2w)
    holds f of the predecessors (column ``j + n`` of ``pad`` is offset ``n - w`` of column j),
    ``extra`` (2w + 1, m) or None their move costs. Returns the values (n_w, m) and the offset
    index ``n`` of each (ties: the lowest), an integer array."""
    cur = pad[:, 0:m] + extra[0] if extra is not None else pad[:, 0:m].copy()
    idx = None
    for n in range(1, 2 * w + 1):
        src = pad[:, n : n + m]
        cand = src + extra[n] if extra is not None else src
        lt = cand < cur
        np.minimum(cur, cand, out=cur)
        if idx is None:
            idx = lt.view(np.uint8) if w <= 127 else lt.astype(np.int16)
        elif w <= 127:  # n grows, so the latest lower candidate is the largest index so far
            np.maximum(idx, lt.view(np.uint8) * np.uint8(n), out=idx)
        else:
            np.maximum(idx, lt * np.int16(n), out=idx)
    return cur, idx


class EdgeRun:
    """What ``edge_run`` reads of one DP: the problem, the spec, the allowed spans, the tables it
    writes, an extra mask ``keep`` (n_w, n_a) or None (the rotation limit of the segment), and
    whether to stop at the first row without a state. ``narrow``: the spans cover less than
    half the columns (``_narrow``).

    ``offsets`` (n_k, n_w, n_a) holds each state's best offset; on a row whose rate window is
    one column it holds whether the middle predecessor beats the lower one and ``second``
    (n_k, n_w, n_a) bool whether the upper one beats both (backtracking reads either)."""

    def __init__(self, problem, spec, spans, offsets, second, keep=None, stop_when_dead=False):
        self.problem, self.spec, self.spans = problem, spec, spans
        self.offsets, self.second = offsets, second
        self.keep, self.stop_when_dead = keep, stop_when_dead
        self.k = np.asarray(problem.costmap.k, dtype=float).tolist()
        self.window = problem.window.tolist()
        self.step = problem.costmap.dalpha_step_deg
        self.narrow = _narrow(spans, problem.n_a)
        self._lengths: dict[tuple[int, float], np.ndarray] = {}

    def lengths(self, w: int, dk: float) -> np.ndarray:
        """``move_lengths`` of a step of ``w`` columns and ``dk``, kept (rows repeat them)."""
        out = self._lengths.get((w, dk))
        if out is None:
            out = self._lengths[w, dk] = move_lengths(w, self.spec.eps, dk, self.step)
        return out


def offset_tables(problem: Problem, n_w: int):
    """Empty ``EdgeRun.offsets`` and ``EdgeRun.second`` (None without rate windows of one
    column) for ``n_w`` rows of f."""
    n_k, n_a = problem.n_k, problem.n_a
    w_max = int(problem.window.max(initial=0))
    offsets = np.zeros((n_k, n_w, n_a), dtype=np.int8 if w_max <= 127 else np.int16)
    second = np.zeros((n_k, n_w, n_a), dtype=bool) if (problem.window == 1).any() else None
    return offsets, second


def _one_column_window(pad, m, extra, lower, upper):
    """``_best_offset`` for a window of one column: the values (n_w, m); writes into ``lower``
    whether the middle predecessor beats the lower one and into ``upper`` whether the upper one
    beats both (the offset: +1 where ``upper``, else 0 where ``lower``, else -1)."""
    if extra is not None:
        a = pad[:, 0:m] + extra[0]
        b = pad[:, 1 : m + 1] + extra[1]
        c = pad[:, 2 : m + 2] + extra[2]
        np.less(b, a, out=lower)
        low = np.minimum(a, b, out=a)
    else:
        a, b, c = pad[:, 0:m], pad[:, 1 : m + 1], pad[:, 2 : m + 2]
        np.less(b, a, out=lower)
        low = np.minimum(a, b)
    np.less(c, low, out=upper)
    return np.minimum(low, c, out=low)


def _padded(prev: np.ndarray, p0: int, p1: int, q0: int, q1: int) -> np.ndarray:
    """f of columns ``q0 .. q1 - 1`` (n_w, q1 - q0) from ``prev`` (n_w, p1 - p0) of columns
    ``p0 .. p1 - 1``, inf outside them."""
    pad = np.empty((prev.shape[0], q1 - q0))
    s0, s1 = max(q0, p0), min(q1, p1)
    if s0 >= s1:
        pad.fill(np.inf)
        return pad
    pad[:, s0 - q0 : s1 - q0] = prev[:, s0 - p0 : s1 - p0]
    if s0 > q0:
        pad[:, : s0 - q0] = np.inf
    if s1 < q1:
        pad[:, s1 - q0 :] = np.inf
    return pad


def edge_run(run: EdgeRun, f: np.ndarray, i_first: int, i_last: int):
    """The in-edge steps from row ``i_first`` to row ``i_last`` (each step one row, a rate window
    of at least one column), ``f`` (n_w, n_a) of row ``i_first``. Writes the offsets of every
    step into ``run.offsets[i + 1]`` (and ``run.second``; meaningful where f is finite).
    Returns f of row ``i_last`` (n_w, n_a), allowed states only, and the first row without a
    state (None: there is one in every row; with ``stop_when_dead`` the steps stop there and f
    is all inf)."""
    problem, spec, spans, window = run.problem, run.spec, run.spans, run.window
    offsets, second, mask, keep = run.offsets, run.second, spec.mask, run.keep
    n_w, n_a = f.shape
    work, mode = spec.mode == "work", spec.mode
    table = None
    if work:
        table = problem.cache.get(("work_extra", float(spec.eps)))
        if table is None and not run.narrow:
            table = cached_work_table(problem, spec)
    prev, p0, p1 = f, 0, n_a
    flags = offsets.dtype == np.int8
    node, eps, k, step, lengths_of = spec.node, spec.eps, run.k, run.step, run.lengths
    stop = run.stop_when_dead
    for i0 in range(i_first, i_last):
        i1 = i0 + 1
        w = window[i0]
        j0, j1 = spans[i1]
        m = j1 - j0
        pad = _padded(prev, p0, p1, j0 - w, j1 + w)
        extra = None
        if work:
            extra = None if table is None else table.get(i0)
            if extra is None:
                dk = k[i1] - k[i0]
                extra = span_work_extra(w, node[i0], node[i1], eps, dk, step, j0, j1,
                                        lengths_of(w, dk))  # fmt: skip
            else:
                extra = extra[:, j0:j1]
        if w == 1:
            lower = offsets[i1, :, j0:j1]
            if flags:  # int8 entries written as bool bytes: 0 or 1 without a cast
                lower = lower.view(bool)
            cur = _one_column_window(pad, m, extra, lower, second[i1, :, j0:j1])
        else:
            cur, idx = _best_offset(pad, w, m, extra)
            np.subtract(idx, np.int16(w), out=offsets[i1, :, j0:j1], casting="unsafe")
        if mode == "sum":
            cur += node[i1, ..., j0:j1]
        elif mode == "max":
            np.maximum(cur, node[i1, ..., j0:j1], out=cur)
        allowed = mask[i1, ..., j0:j1]
        if keep is not None:
            allowed = allowed & keep[:, j0:j1]
        prev, p0, p1 = np.where(allowed, cur, np.inf), j0, j1
        if stop and not np.isfinite(prev).any():
            return np.full((n_w, n_a), np.inf), i1
    out = np.full((n_w, n_a), np.inf)
    out[:, p0:p1] = prev
    return out, None
