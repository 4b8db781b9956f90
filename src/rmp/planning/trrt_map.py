"""The cost map as the T-RRT sees it: scalar cost, validity and motion checks (section 5.3).

``MapModel`` answers OMPL's callbacks in planner coordinates ``(k, t = δα + offset)`` from
tables of the map: bilinear cost (Eq. 10 interpolated), validity of a state (an off-grid state
is valid when its surrounding grid points are) and of a motion (every grid cell a straight
motion crosses; at a junction an in-place turn with every swept corner sample valid). The
queries are scalar (one OMPL callback each), the tables vectorised. ``frame_offsets`` gives the
offset of each edge's coordinate.

Where the product frame turns along arcs (``CostMap.turn_deg_per_k``) the coordinate also
follows that turn, ``t = δα + offset + turn(k)`` (``along_turn_deg``): holding t holds the tool's
orientation in the workpiece, a valid band that turns with the frame stays level, and within an
edge δα is piecewise linear in k (one piece per row interval, each within the rate limit). The
bounds then cover every row's δα range in t, the coordinate is periodic on a full-circle map
(the sampler draws every lift of a state within the bounds), and the states from which no
rate-limited path reaches the goal are invalid (``leads_to_goal``). On maps of straight edges
the turn is 0 and all of this reduces to the per-edge offsets.
"""

from __future__ import annotations

import math
from bisect import bisect_left

import numpy as np
import numpy.fft  # noqa: F401 (frame_offsets on a full circle; imported with the T-RRT, not in a plan)

from rmp.planning.angles import wrap_deg
from rmp.planning.corner_interpolation import on_corner_circle
from rmp.planning.prefix_sums import prefix_sum
from rmp.planning.problem import Problem
from rmp.tolerances import (
    FULL_CIRCLE_REL,
    TRRT_GRID,
    TRRT_ON_ROW,
    TRRT_UNIFORM_K_ABS,
    TRRT_UNIFORM_K_REL,
    WINDOW_FLOOR,
)


class MapModel:
    """Tables of the cost map for the OMPL callbacks (bilinear cost, validity), scalar access.

    ``usable`` (n_k, n_a) are the states the T-RRT may visit: the valid ones, less the dead ends
    (``leads_to_goal``) where the frame turns along arcs (``turning``; ``turn_row`` (n_k,) is
    ``along_turn_deg``). ``row_bad`` (n_k, n_a) and ``lower_bad`` (n_k - 1, n_a) are the
    unusable columns of every row and of the lower row of every interval ``[k_r, k_{r+1}]``
    (row r, or at a junction row the corner seen from the next edge, ``θ = δα + shift``); a state
    reads one or two of their columns. ``corner_pref[n]`` the prefix counts of invalid samples
    of corner ``n`` over three turns.
    """

    def __init__(self, problem: Problem, offsets=None, goal: int | None = None):
        self.problem = problem
        self.goal = goal
        self._sampler_cache: dict[float, tuple[list, list, list, list]] = {}
        self._grid(problem)
        self._frames(problem, offsets)
        self._validity_tables(problem)

    def _grid(self, problem: Problem) -> None:
        """The k rows, δα columns, corner circle and rate limits as scalars and lists."""
        cm = problem.costmap
        k = np.asarray(cm.k, dtype=float)
        alpha = np.asarray(cm.dalpha_deg, dtype=float)
        self.k0, self.dk = float(k[0]), float(k[1] - k[0])
        self.uniform_k = bool(
            np.allclose(np.diff(k), self.dk, rtol=TRRT_UNIFORM_K_REL, atol=TRRT_UNIFORM_K_ABS)
        )
        self.k = k.tolist()
        self.k_arr = k
        self.n_k, self.n_a = problem.n_k, problem.n_a
        self.a0, self.step = float(alpha[0]), float(cm.dalpha_step_deg)
        self.a_max = float(alpha[-1])
        self.cost_tab = problem.cost
        self._tab = memoryview(np.ascontiguousarray(problem.cost, dtype=float))  # Python floats
        self.junction_k = [float(k[jg.row]) for jg in problem.junctions]
        vals = problem.cost[problem.valid]
        self.cost_floor = float(vals.min()) if vals.size else 0.0
        self.n_c = problem.n_c
        self.c0 = float(np.asarray(cm.corner_alpha_deg, dtype=float)[0]) if self.n_c else 0.0
        self.c_step = problem.corner_step_deg
        self.shift = [jg.shift_deg for jg in problem.junctions]
        self.rate_per_k = cm.rate_per_k(problem.rate_deg_per_mm).tolist()

    def _validity_tables(self, problem: Problem) -> None:
        """Prefix counts of invalid grid points: rows, lower rows of the intervals, corners."""
        alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
        self.usable = problem.valid
        if self.turning:  # dead ends (leads_to_goal) where the frame turns along arcs
            self.usable = problem.valid & leads_to_goal(problem, self.goal)
        bad = ~self.usable
        lower_bad = bad[:-1].copy()
        self.corner_lower = {}
        for jg in problem.junctions:
            # the corner seen from the next edge: δα of edge m+1 is the turn θ = δα + shift
            cc, cv = problem.corner_cost[jg.index], problem.corner_valid[jg.index]
            u = ((alpha + jg.shift_deg - self.c0) / self.c_step) % self.n_c
            cost, ok = on_corner_circle(cc, cv, u, TRRT_GRID)
            self.corner_lower[jg.row] = memoryview(np.ascontiguousarray(cost, dtype=float))
            lower_bad[jg.row] = ~ok
        self.row_bad, self.lower_bad = bad, lower_bad
        self.corner_pref = prefix_sum(np.tile(~problem.corner_valid, 3), dtype=np.int32)
        self._corner_pref = memoryview(self.corner_pref)
        self._interval_tables(lower_bad | bad[1:])

    def _interval_tables(self, bad: np.ndarray) -> None:
        """``interval_pref`` (n_k - 1, n_a + 1): prefix counts of ``bad`` (n_k - 1, n_a), the
        columns of each row interval unusable in its lower row or in its upper row (a straight
        motion crossing columns ``j0..j1`` of interval r is valid there when the range count is
        0); ``interval_sat`` (n_k, n_a + 1): their running sums over the intervals, so the count
        of a box of intervals and columns is four entries."""
        big = bad.size >= np.iinfo(np.int32).max
        self.interval_pref = prefix_sum(bad, dtype=np.int64 if big else np.int32)
        sat = np.zeros((bad.shape[0] + 1, bad.shape[1] + 1), dtype=self.interval_pref.dtype)
        np.cumsum(self.interval_pref, axis=0, out=sat[1:])
        self.interval_sat = sat
        self._sat = memoryview(sat)
        self._pref = memoryview(self.interval_pref)

    def _frames(self, problem: Problem, offsets) -> None:
        """Offsets of the planner coordinate per segment, per row and per row interval."""
        alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
        n_seg = len(problem.junctions) + 1
        off = np.zeros(n_seg) if offsets is None else np.asarray(offsets, dtype=float)
        self.offsets = off.tolist()
        self.off_row = off[problem.segment].tolist()
        self.off_up = off[problem.segment[1:]].tolist()
        self.wrap = full_circle(problem)
        self.turn_row = along_turn_deg(problem)
        self.turning = bool(np.any(self.turn_row))
        self.turn = self.turn_row.tolist()
        if self.turning:  # the coordinate follows the frame along arcs: bounds row by row
            row_off = off[problem.segment] + self.turn_row
            self.t_low = float(np.min(alpha[0] + row_off))
            self.t_high = float(np.max(alpha[-1] + row_off))
        else:
            self.t_low = float(alpha[0] + off.min())
            self.t_high = float(alpha[-1] + off.max())

    # -- position helpers ------------------------------------------------------------------
    def interval(self, kv: float) -> tuple[int, float]:
        """Row interval r (k[r] ≤ kv ≤ k[r+1]) and fraction in it."""
        if self.uniform_k:
            u = (kv - self.k0) / self.dk
            r = int(u)
        else:
            r = bisect_left(self.k, kv) - 1
            u = None
        if r < 0:
            r = 0
        elif r > self.n_k - 2:
            r = self.n_k - 2
        if u is None:
            return r, (kv - self.k[r]) / (self.k[r + 1] - self.k[r])
        return r, u - r

    def turn_at(self, r: int, fr: float) -> float:
        """The frame's turn along arcs at fraction ``fr`` of row interval ``r`` (degrees)."""
        g = self.turn
        return g[r] + fr * (g[r + 1] - g[r])

    def turn_k(self, kv: float) -> float:
        """The frame's turn along arcs at path parameter ``kv`` (``along_turn_deg``)."""
        return self.turn_at(*self.interval(kv))

    def to_dalpha(self, tv: float, off: float) -> float:
        """δα of planner coordinate ``tv`` on an edge with offset ``off`` (mod 360° on a
        full-circle map, into ``[δα_min, δα_min + 360)``)."""
        a = tv - off
        if self.wrap:
            a = self.a0 + (a - self.a0) % 360.0
        return a

    def cost(self, kv: float, tv: float) -> float:
        """Bilinear state cost (Eq. 10 interpolated) at planner coordinates (k, δα + offset)."""
        r, fr = self.interval(kv)
        off = self.off_row[r] if fr <= TRRT_ON_ROW else self.off_up[r]
        if self.turning:
            off += self.turn_at(r, fr)
        av = self.to_dalpha(tv, off)
        tab = self._tab  # scalar reads as Python floats: the same numbers as the array's
        if self.n_a == 1:
            low = self.corner_lower.get(r) if fr > TRRT_ON_ROW else None
            c0 = float(tab[r, 0] if low is None else low[0])
            return c0 + fr * (float(tab[r + 1, 0]) - c0)
        v = (av - self.a0) / self.step
        j = int(v)
        if j < 0:
            j = 0
        elif j > self.n_a - 2:
            j = self.n_a - 2
        fa = v - j
        low = self.corner_lower.get(r) if fr > TRRT_ON_ROW else None
        lo0, lo1 = (tab[r, j], tab[r, j + 1]) if low is None else (low[j], low[j + 1])
        c0 = lo0 + fa * (lo1 - lo0)
        up0, up1 = tab[r + 1, j], tab[r + 1, j + 1]
        c1 = up0 + fa * (up1 - up0)
        return c0 + fr * (c1 - c0)

    def _cols(self, a_lo: float, a_hi: float) -> tuple[int, int]:
        j0 = int(math.floor((a_lo - self.a0) / self.step + TRRT_GRID))
        j1 = int(math.ceil((a_hi - self.a0) / self.step - TRRT_GRID))
        return max(j0, 0), min(j1, self.n_a - 1)

    def state_valid(self, kv: float, tv: float) -> bool:
        """Validity at planner coordinates; off-grid: all surrounding grid points valid."""
        r, fr = self.interval(kv)
        off = self.off_row[r] if fr <= TRRT_ON_ROW else self.off_up[r]
        if self.turning:
            off += self.turn_at(r, fr)
        av = self.to_dalpha(tv, off)
        if av < self.a0 - TRRT_GRID or av > self.a_max + TRRT_GRID:
            return False
        j0, j1 = self._cols(av, av)
        j1 += 1  # the one or two columns around av
        row = self.row_bad
        if fr <= TRRT_ON_ROW:
            return not row[r, j0:j1].any()
        if fr >= 1 - TRRT_ON_ROW:
            return not row[r + 1, j0:j1].any()
        return not (self.lower_bad[r, j0:j1].any() or row[r + 1, j0:j1].any())

    def segment_valid(self, k1: float, a1: float, k2: float, a2: float, at2=None) -> bool:
        """Every grid cell the straight segment crosses is valid (one edge frame, k1 < k2).

        In interval r the segment spans columns ``j0..j1``; the lower row of the interval (row r,
        or the corner seen from the next edge at a junction) and row r + 1 must be valid there.
        ``at2``: ``interval(k2)`` when the caller has it.
        """
        r1, _ = self.interval(k1)
        r2, f2 = self.interval(k2) if at2 is None else at2
        if f2 <= TRRT_ON_ROW and r2 > r1:
            r2 -= 1  # k2 on a row: the last interval is the one below it
        slope = (a2 - a1) / (k2 - k1)
        a_end = a1 + slope * (k2 - k1)  # the end as the intervals see it
        if self._box_usable(r1, r2, a1, a_end):
            return True
        if r2 - r1 >= 8:  # long segments: all intervals at once
            rs = np.arange(r1, r2 + 1)
            ka = self.k_arr[rs]
            kb = self.k_arr[rs + 1]
            ka[0], kb[-1] = k1, k2
            aa = a1 + slope * (ka - k1)
            ab = a1 + slope * (kb - k1)
            lo = (np.minimum(aa, ab) - self.a0) / self.step
            hi = (np.maximum(aa, ab) - self.a0) / self.step
            j0 = np.maximum(np.floor(lo + TRRT_GRID).astype(np.int64), 0)
            j1 = np.minimum(np.ceil(hi - TRRT_GRID).astype(np.int64), self.n_a - 1) + 1
            pref = self.interval_pref
            return not np.any(pref[rs, j1] - pref[rs, j0])
        pref = self._pref  # a memoryview: Python ints, the same counts
        for r in range(r1, r2 + 1):
            ka = k1 if r == r1 else self.k[r]
            kb = k2 if r == r2 else self.k[r + 1]
            aa = a1 + slope * (ka - k1)
            ab = a1 + slope * (kb - k1)
            j0, j1 = self._cols(aa, ab) if aa <= ab else self._cols(ab, aa)
            if pref[r, j1 + 1] != pref[r, j0]:
                return False
        return True

    def _box_usable(self, r1: int, r2: int, a1: float, a2: float) -> bool:
        """Every column between those of ``a1`` and ``a2`` is usable in every interval
        ``r1..r2`` (``interval_sat``): a box around the cells of any motion of those ends."""
        j0, j1 = self._cols(a1, a2) if a1 <= a2 else self._cols(a2, a1)
        sat = self._sat  # a memoryview: Python ints, the same sum
        j1 += 1
        r2 += 1
        return sat[r2, j1] - sat[r1, j1] - sat[r2, j0] + sat[r1, j0] == 0

    def corner_ok(self, n: int, a_from: float, theta: float) -> bool:
        """A valid in-place turn from ``a_from`` to ``theta`` (ending frame) exists."""
        pa = ((a_from - self.c0) / self.c_step) % self.n_c
        delta = ((theta - a_from) / self.c_step) % self.n_c
        if pa >= self.n_c:  # x % n can round up to n for a tiny negative x
            pa -= self.n_c
        if delta >= self.n_c:
            delta -= self.n_c
        pref = self._corner_pref
        lo = int(math.floor(pa + TRRT_GRID))
        hi = int(math.ceil(pa + delta - TRRT_GRID))
        if pref[n, hi + 1] == pref[n, lo]:
            return True
        lo_b = int(math.floor(pa - (self.n_c - delta) + TRRT_GRID)) + self.n_c
        hi_b = int(math.ceil(pa - TRRT_GRID)) + self.n_c
        return bool(pref[n, hi_b + 1] == pref[n, lo_b])

    def motion_ok(self, k1: float, t1: float, k2: float, t2: float) -> bool:
        """Forward, rate-limited, valid motion; one junction at most (turn at the corner).

        Planner coordinates ``t = δα + offset`` of the state's edge.
        """
        if k2 - k1 <= 0.0:
            return False
        jk = self.junction_k
        n = bisect_left(jk, k1)
        off = self.offsets
        if n < len(jk) and jk[n] < k2:
            if n + 1 < len(jk) and jk[n + 1] < k2:
                return False
            kj = jk[n]
            o1, o2 = off[n], off[n + 1]
            if self.turning:
                o1, o2 = o1 + self.turn_k(k1), o2 + self.turn_k(k2)
            a1, a2 = self.to_dalpha(t1, o1), self.to_dalpha(t2, o2)
            if a1 < self.a0 - TRRT_GRID or a1 > self.a_max + TRRT_GRID:
                return False
            if a2 < self.a0 - TRRT_GRID or a2 > self.a_max + TRRT_GRID:
                return False
            if kj > k1 and not self.segment_valid(k1, a1, kj, a1):
                return False
            if not self.corner_ok(n, a1, a2 + self.shift[n]):
                return False
            return self.segment_valid(kj, a2, k2, a2)
        if self.turning:
            return self._turning_motion_ok(k1, t1, k2, t2, off[n])
        a1 = self.to_dalpha(t1, off[n])
        a2 = a1 + (t2 - t1)  # no wrap within an edge: δα is an interval there
        if min(a1, a2) < self.a0 - TRRT_GRID or max(a1, a2) > self.a_max + TRRT_GRID:
            return False
        at2 = self.interval(k2)
        r, f2 = at2
        if f2 <= TRRT_ON_ROW and r > 0:
            r -= 1
        if abs(a2 - a1) > self.rate_per_k[r] * (k2 - k1) + TRRT_GRID:
            return False
        return self.segment_valid(k1, a1, k2, a2, at2)

    def _turning_motion_ok(self, k1: float, t1: float, k2: float, t2: float, off: float) -> bool:
        """``motion_ok`` within one edge whose frame turns along arcs: ``t`` linear in k, so
        ``δα = t - offset - turn(k)`` is linear in every row interval; each interval the motion
        crosses is within the δα range and the rate limit, and its grid cells are valid."""
        r1, _ = self.interval(k1)
        r2, f2 = self.interval(k2)
        if f2 <= TRRT_ON_ROW and r2 > r1:
            r2 -= 1
        rs = np.arange(r1, r2 + 1)
        kk = np.concatenate([[k1], self.k_arr[rs[1:]], [k2]])
        g = np.interp(kk, self.k_arr, self.turn_row)
        a1 = self.to_dalpha(t1, off + float(g[0]))
        a = a1 + (t2 - t1) / (k2 - k1) * (kk - k1) - (g - g[0])
        if a.min() < self.a0 - TRRT_GRID or a.max() > self.a_max + TRRT_GRID:
            return False
        rate = np.asarray(self.rate_per_k)[rs]
        if np.any(np.abs(np.diff(a)) > rate * np.diff(kk) + TRRT_GRID):
            return False
        aa, ab = a[:-1], a[1:]
        lo = (np.minimum(aa, ab) - self.a0) / self.step
        hi = (np.maximum(aa, ab) - self.a0) / self.step
        j0 = np.maximum(np.floor(lo + TRRT_GRID).astype(np.int64), 0)
        j1 = np.minimum(np.ceil(hi - TRRT_GRID).astype(np.int64), self.n_a - 1) + 1
        return not np.any(self.interval_pref[rs, j1] - self.interval_pref[rs, j0])

    def row_samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The valid grid states of every row in planner coordinates, for the state sampler:
        ``t`` (n_valid,) row by row (``δα + offset`` of the row's edge), ``start`` and ``count``
        (n_k,) of each row's run in ``t``."""
        valid = self.usable
        alpha = self.a0 + self.step * np.arange(self.n_a)
        count = valid.sum(axis=1)
        if not self.turning:  # row by row, as np.nonzero orders the states
            t = np.broadcast_to(alpha, valid.shape)[valid] + np.repeat(self.off_row, count)
        else:
            rows, cols = np.nonzero(valid)
            t = alpha[cols] + np.asarray(self.off_row)[rows]
            t = t + self.turn_row[rows]
            if self.wrap:
                rows, t = self._lifts(rows, t)
                count = np.bincount(rows, minlength=self.n_k)
        start = np.concatenate([[0], np.cumsum(count)[:-1]])
        return t, start.astype(np.int64), count.astype(np.int64)

    def _lifts(self, rows: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The states ``t`` (n,) of ``rows`` (n,) and their lifts ``t ± 360°`` within the
        bounds, row by row (the coordinate is periodic on a full-circle map)."""
        lifted = t[:, None] + 360.0 * np.arange(-2, 3)[None, :]
        inside = (lifted >= self.t_low) & (lifted <= self.t_high)
        rows_l = np.broadcast_to(rows[:, None], lifted.shape)[inside]
        t_l = lifted[inside]
        order = np.lexsort((t_l, rows_l))
        return rows_l[order], t_l[order]

    def sampler_tables(self, scale: float) -> tuple[list, memoryview, list, list]:
        """:meth:`row_samples` for a sampler's scalar reads, ``t`` times ``scale``: the row k,
        ``t`` (a memoryview of the float64 array: Python floats without a list of millions
        of them), ``start`` and ``count`` (lists). Made once per scale: every search of a
        T-RRT run allocates a sampler, and all of them read the same (read-only) tables."""
        if scale not in self._sampler_cache:
            t, start, count = self.row_samples()
            t_scaled = memoryview(np.ascontiguousarray(t * scale))
            tables = (list(self.k), t_scaled, start.tolist(), count.tolist())
            self._sampler_cache[scale] = tables
        return self._sampler_cache[scale]


def along_turn_deg(problem: Problem) -> np.ndarray:
    """Turn of the product frame about the tool axis along arcs and smooth chains from row 0
    to every row, corners left out (n_k,): ``Σ turn_deg_per_k · Δk``; zeros on straight edges.

    The T-RRT's coordinate is ``t = δα + offset + turn``: a tool holding its orientation in the
    workpiece through an arc keeps ``t``, and a valid band that follows the frame is level."""
    cm = problem.costmap
    if cm.turn_deg_per_k is None:
        return np.zeros(problem.n_k)
    step = np.asarray(cm.turn_deg_per_k, dtype=float)[1:] * np.diff(np.asarray(cm.k, float))
    return np.concatenate([[0.0], np.cumsum(step)])


def leads_to_goal(problem: Problem, goal: int | None) -> np.ndarray:
    """The grid states from which a forward, rate-limited path of valid states reaches the goal
    column of the last row, (n_k, n_a) bool (``goal`` None: any valid state of the last row).

    Backward over the rows: row ``i`` keeps its valid states within the rate limit of the step
    (rounded up to whole columns: the T-RRT's motions are continuous in δα) of a kept state of
    row ``i + 1``; a junction row keeps every valid state when row ``i + 1`` keeps any (its
    turns are not checked: a superset of the exact set). In the last row the columns within
    the last step's limit of the goal count (a motion into the goal crosses their cells).
    Where the frame turns along arcs the T-RRT treats the other states as invalid: a tree in
    such a dead end (a band that leaves the δα range through the ±180° seam of an edge, or
    that the rate limit cannot leave in time for the goal) never reaches the goal."""
    valid = problem.valid
    n_k, n_a = valid.shape
    out = np.zeros_like(valid)
    reach = np.ceil(problem.step_limit_deg / problem.costmap.dalpha_step_deg - WINDOW_FLOOR)
    window, junction = reach.astype(np.int64).tolist(), problem.junction_at.tolist()
    last = valid[-1].copy()
    if goal is not None:  # the goal and its neighbours a motion into it crosses
        last &= np.abs(np.arange(n_a) - goal) <= max(window[-1], 1)
    out[-1] = last
    nxt = last
    for i in range(n_k - 2, -1, -1):
        if junction[i] >= 0:
            row = valid[i] if nxt.any() else np.zeros(n_a, dtype=bool)
        else:
            w = window[i]
            c = np.concatenate([[0], np.cumsum(nxt, dtype=np.int64)])
            j = np.arange(n_a)
            row = valid[i] & (c[np.minimum(j + w + 1, n_a)] > c[np.maximum(j - w, 0)])
        out[i] = row
        nxt = row
    return out


def full_circle(problem: Problem) -> bool:
    """The δα columns cover the whole circle (δα_max - δα_min ≥ 360° - step)."""
    cm = problem.costmap
    span = float(cm.dalpha_deg[-1] - cm.dalpha_deg[0])
    return span >= 360.0 - cm.dalpha_step_deg * (1 - FULL_CIRCLE_REL)


def frame_offsets(problem: Problem, frame: str) -> np.ndarray:
    """Offset of the planner coordinate ``t = δα + offset`` per segment, shape (n_j + 1,).

    ``"edge"``: zeros (δα of each edge, Eq. 14). ``"continuous"``: the cumulative corner shifts
    (holding t through a corner is no physical turn). ``"aligned"``: at each junction the offset
    that lines up the valid δα of the last row before the corner with those of the first row
    after it, so a motion through the corner can keep its coordinate: among the alignments that
    overlap at least half as much as the best one, the one closest to no physical turn (mod
    360°), then the smallest offset (a compact sampling box on long paths). On a full-circle
    map the coordinate is periodic in δα (``MapModel.to_dalpha``) and the overlap is circular.
    """
    n_seg = len(problem.junctions) + 1
    if frame == "edge":
        return np.zeros(n_seg)
    if frame == "continuous":
        return problem.cum_shift_deg.copy()
    if frame != "aligned":
        raise ValueError(f"unknown T-RRT frame {frame!r}")
    circle = full_circle(problem)
    overlaps, shifts = _alignment_overlaps(problem, circle)
    step = problem.costmap.dalpha_step_deg
    off = [0.0]
    for overlap, jg in zip(overlaps, problem.junctions, strict=True):
        cand = off[-1] - shifts * step  # t = δα_end + off = δα_next + cand
        keep = overlap >= 0.5 * max(int(overlap.max()), 1)
        turn = np.abs(wrap_deg(cand - (off[-1] + jg.shift_deg)))
        best = float(cand[np.lexsort((np.abs(cand), turn, ~keep))[0]])
        off.append(wrap_deg(best) if circle else best)  # periodic: keep the offsets compact
    return np.asarray(off)


def _alignment_overlaps(problem: Problem, circle: bool) -> tuple[list, np.ndarray]:
    """Per junction the count of columns valid on both sides for every column shift ``sh``
    of the next row against the last row before the corner, and the shifts (n_s,).

    Full circle: ``overlap[sh] = Σ_j end[j] nxt[(j + sh) mod n_c]`` (all junctions at once by
    FFT); else ``overlap[n] = Σ_j end[j] nxt[j + n - n_a + 1]`` (a correlation).
    """
    n_a = problem.n_a
    rows = np.asarray([jg.row for jg in problem.junctions], dtype=np.int64)
    end = problem.valid[rows].astype(float)
    nxt = problem.valid[rows + 1].astype(float)
    if circle:
        n_c = int(round(360.0 / problem.costmap.dalpha_step_deg))
        e, x = end[:, :n_c], nxt[:, :n_c]
        spectrum = np.fft.rfft(x, axis=1) * np.conj(np.fft.rfft(e, axis=1))
        overlaps = np.rint(np.fft.irfft(spectrum, n=n_c, axis=1)).astype(np.int64)
        return list(overlaps), np.arange(n_c)
    overlaps = [
        np.rint(np.correlate(nxt[n], end[n], mode="full")).astype(np.int64)
        for n in range(rows.shape[0])
    ]
    return overlaps, np.arange(-(n_a - 1), n_a)
