"""The cost map as the T-RRT sees it: scalar cost, validity and motion checks (section 5.3).

``MapModel`` answers OMPL's callbacks in planner coordinates ``(k, t = δα + offset)`` from
tables of the map: bilinear cost (Eq. 10 interpolated), validity of a state (an off-grid state
is valid when its surrounding grid points are) and of a motion (every grid cell a straight
motion crosses; at a junction an in-place turn with every swept corner sample valid). The
queries are scalar (one OMPL callback each), the tables vectorised. ``frame_offsets`` gives the
offset of each edge's coordinate.
"""

from __future__ import annotations

import math
from bisect import bisect_left

import numpy as np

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
)


class MapModel:
    """Tables of the cost map for the OMPL callbacks (bilinear cost, validity), scalar access.

    ``row_pref[r]`` and ``lower_pref[r]`` are prefix counts of invalid columns (n_a + 1) of row
    ``r`` and of the lower row of the interval ``[k_r, k_{r+1}]`` (row r, or at a junction row
    the corner seen from the next edge, ``θ = δα + shift``); ``corner_pref[n]`` the prefix counts
    of invalid samples of corner ``n`` over three turns.
    """

    def __init__(self, problem: Problem, offsets=None):
        self.problem = problem
        self._sampler_cache: dict[float, tuple[list, list, list, list]] = {}
        self._grid(problem)
        self._validity_tables(problem)
        self._frames(problem, offsets)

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
        pref = prefix_sum(~problem.valid, dtype=np.int32)
        lower_pref = pref[:-1].copy()
        self.corner_lower = {}
        for jg in problem.junctions:
            # the corner seen from the next edge: δα of edge m+1 is the turn θ = δα + shift
            cc, cv = problem.corner_cost[jg.index], problem.corner_valid[jg.index]
            u = ((alpha + jg.shift_deg - self.c0) / self.c_step) % self.n_c
            cost, ok = on_corner_circle(cc, cv, u, TRRT_GRID)
            self.corner_lower[jg.row] = cost
            lower_pref[jg.row] = prefix_sum(~ok, dtype=np.int32)
        self.row_pref, self.lower_pref = pref, lower_pref
        self.corner_pref = prefix_sum(np.tile(~problem.corner_valid, 3), dtype=np.int32)

    def _frames(self, problem: Problem, offsets) -> None:
        """Offsets of the planner coordinate per segment, per row and per row interval."""
        alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
        n_seg = len(problem.junctions) + 1
        off = np.zeros(n_seg) if offsets is None else np.asarray(offsets, dtype=float)
        self.offsets = off.tolist()
        self.off_row = off[problem.segment].tolist()
        self.off_up = off[problem.segment[1:]].tolist()
        self.t_low = float(alpha[0] + off.min())
        self.t_high = float(alpha[-1] + off.max())
        self.wrap = full_circle(problem)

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
        av = self.to_dalpha(tv, self.off_row[r] if fr <= TRRT_ON_ROW else self.off_up[r])
        tab = self.cost_tab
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
        c0 = float(lo0 + fa * (lo1 - lo0))
        up0, up1 = tab[r + 1, j], tab[r + 1, j + 1]
        c1 = float(up0 + fa * (up1 - up0))
        return c0 + fr * (c1 - c0)

    def _cols(self, a_lo: float, a_hi: float) -> tuple[int, int]:
        j0 = int(math.floor((a_lo - self.a0) / self.step + TRRT_GRID))
        j1 = int(math.ceil((a_hi - self.a0) / self.step - TRRT_GRID))
        return max(j0, 0), min(j1, self.n_a - 1)

    def state_valid(self, kv: float, tv: float) -> bool:
        """Validity at planner coordinates; off-grid: all surrounding grid points valid."""
        r, fr = self.interval(kv)
        av = self.to_dalpha(tv, self.off_row[r] if fr <= TRRT_ON_ROW else self.off_up[r])
        if av < self.a0 - TRRT_GRID or av > self.a_max + TRRT_GRID:
            return False
        j0, j1 = self._cols(av, av)
        j1 += 1
        row = self.row_pref
        if fr <= TRRT_ON_ROW:
            return bool(row[r, j1] == row[r, j0])
        if fr >= 1 - TRRT_ON_ROW:
            return bool(row[r + 1, j1] == row[r + 1, j0])
        low = self.lower_pref
        return bool(low[r, j1] == low[r, j0] and row[r + 1, j1] == row[r + 1, j0])

    def segment_valid(self, k1: float, a1: float, k2: float, a2: float) -> bool:
        """Every grid cell the straight segment crosses is valid (one edge frame, k1 < k2).

        In interval r the segment spans columns ``j0..j1``; the lower row of the interval (row r,
        or the corner seen from the next edge at a junction) and row r + 1 must be valid there.
        """
        r1, _ = self.interval(k1)
        r2, f2 = self.interval(k2)
        if f2 <= TRRT_ON_ROW and r2 > r1:
            r2 -= 1  # k2 on a row: the last interval is the one below it
        slope = (a2 - a1) / (k2 - k1)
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
            low, row = self.lower_pref, self.row_pref
            return not (
                np.any(low[rs, j1] - low[rs, j0]) or np.any(row[rs + 1, j1] - row[rs + 1, j0])
            )
        low, row = self.lower_pref, self.row_pref
        for r in range(r1, r2 + 1):
            ka = k1 if r == r1 else self.k[r]
            kb = k2 if r == r2 else self.k[r + 1]
            aa = a1 + slope * (ka - k1)
            ab = a1 + slope * (kb - k1)
            j0, j1 = self._cols(aa, ab) if aa <= ab else self._cols(ab, aa)
            if low[r, j1 + 1] != low[r, j0] or row[r + 1, j1 + 1] != row[r + 1, j0]:
                return False
        return True

    def corner_ok(self, n: int, a_from: float, theta: float) -> bool:
        """A valid in-place turn from ``a_from`` to ``theta`` (ending frame) exists."""
        pa = ((a_from - self.c0) / self.c_step) % self.n_c
        delta = ((theta - a_from) / self.c_step) % self.n_c
        if pa >= self.n_c:  # x % n can round up to n for a tiny negative x
            pa -= self.n_c
        if delta >= self.n_c:
            delta -= self.n_c
        pref = self.corner_pref[n]
        lo = int(math.floor(pa + TRRT_GRID))
        hi = int(math.ceil(pa + delta - TRRT_GRID))
        if pref[hi + 1] == pref[lo]:
            return True
        lo_b = int(math.floor(pa - (self.n_c - delta) + TRRT_GRID)) + self.n_c
        hi_b = int(math.ceil(pa - TRRT_GRID)) + self.n_c
        return bool(pref[hi_b + 1] == pref[lo_b])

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
            a1, a2 = self.to_dalpha(t1, off[n]), self.to_dalpha(t2, off[n + 1])
            if a1 < self.a0 - TRRT_GRID or a1 > self.a_max + TRRT_GRID:
                return False
            if a2 < self.a0 - TRRT_GRID or a2 > self.a_max + TRRT_GRID:
                return False
            if kj > k1 and not self.segment_valid(k1, a1, kj, a1):
                return False
            if not self.corner_ok(n, a1, a2 + self.shift[n]):
                return False
            return self.segment_valid(kj, a2, k2, a2)
        a1 = self.to_dalpha(t1, off[n])
        a2 = a1 + (t2 - t1)  # no wrap within an edge: δα is an interval there
        if min(a1, a2) < self.a0 - TRRT_GRID or max(a1, a2) > self.a_max + TRRT_GRID:
            return False
        r, f2 = self.interval(k2)
        if f2 <= TRRT_ON_ROW and r > 0:
            r -= 1
        if abs(a2 - a1) > self.rate_per_k[r] * (k2 - k1) + TRRT_GRID:
            return False
        return self.segment_valid(k1, a1, k2, a2)

    def row_samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The valid grid states of every row in planner coordinates, for the state sampler:
        ``t`` (n_valid,) row by row (``δα + offset`` of the row's edge), ``start`` and ``count``
        (n_k,) of each row's run in ``t``."""
        valid = self.problem.valid
        rows, cols = np.nonzero(valid)
        alpha = self.a0 + self.step * np.arange(self.n_a)
        t = alpha[cols] + np.asarray(self.off_row)[rows]
        count = valid.sum(axis=1)
        start = np.concatenate([[0], np.cumsum(count)[:-1]])
        return t, start.astype(np.int64), count.astype(np.int64)

    def sampler_tables(self, scale: float) -> tuple[list, list, list, list]:
        """:meth:`row_samples` as Python lists for a sampler, ``t`` times ``scale``: the row k,
        ``t``, ``start`` and ``count``. Made once per scale: every search of a T-RRT run
        allocates a sampler, and all of them read the same (read-only) tables."""
        if scale not in self._sampler_cache:
            t, start, count = self.row_samples()
            lists = (list(self.k), (t * scale).tolist(), start.tolist(), count.tolist())
            self._sampler_cache[scale] = lists
        return self._sampler_cache[scale]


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
