"""T-RRT over the RMP space (section 5.3, Algorithm 2) with OMPL 1.7's ``geometric.TRRT``.

The state space is ``RealVectorStateSpace(2)``: k in path units and the planner coordinate
``(δα + offset) · dalpha_scale`` (degrees, see ``TRRTSettings``), bounds from the map (Eq. 14);
start and goal from Eq. 15. The state cost is read from the map by bilinear interpolation in a
Python ``stateCost`` override of the objective:

* ``work`` → ``MechanicalWorkOptimizationObjective(si, ε)`` (Eq. 12), whose ``motionCost`` (what
  T-RRT's transition test sees) is the positive cost variation of the motion alone;
* ``mean`` → ``StateCostIntegralObjective`` (its ``motionCost`` also overridden: the mean cost
  of the motion's ends, i.e. the integral per unit length; see ``_make_objective``);
* ``max`` → ``MinimaxObjective``.

The overridden ``stateCost`` returns the map cost minus the map's lowest valid cost: differences
(work) and orderings (max) are unchanged, and T-RRT's transition test then sees costs that start
at zero in the valleys.

Between a junction row and the next row the state lies on the next edge, in its frame; the
interpolation there uses the corner circle seen from the next edge (``θ = δα + shift``) as the
lower row. The motion validator rejects ``Δk ≤ 0``, enforces ``|Δδα| ≤ rate · Δk · mm_per_k``
within an edge and checks every grid cell the straight motion crosses (an off-grid state is valid
when its surrounding grid points are). A motion across one junction holds δα up to the corner,
turns in place to ``δα₂ + shift`` (either sense, every swept corner sample valid, both
neighbours of an end between samples) and holds δα₂ in the next edge; motions across two
junctions are rejected.

A plan grows ``TRRTSettings.trees`` independent trees one after the other (each from the start
to its first exact solution); the planner keeps the best of their paths by the shared evaluator
(``planner.plan``). OMPL's random generator is process-global and ``util.RNG.setSeed`` only takes
effect before the first sample of the process: a seed reproduces a plan only when it is the first
plan in a fresh process. The number of trees is fixed, so the random stream is consumed in the
same order on every run; only a stalled search is time-dependent (``restart_after_s``: a tree
without a solution after this long is restarted, so a seed reproduces a path only when both runs
solve within the same slices), and trees not started when the time limit is reached are skipped.
"""

from __future__ import annotations

import math
import time
from bisect import bisect_left
from dataclasses import dataclass, field

import numpy as np

from rmp._ompl import base, geometric, util
from rmp.planning.problem import Problem

_SEEDED = {"done": False}


@dataclass(frozen=True)
class TRRTSettings:
    """T-RRT parameters (OMPL names); ``range_k`` is the extension length in planner units.

    ``range_k`` None is half the mean edge length in path units (l / 2: a motion crosses one
    junction at most). ``frontier_threshold`` None is half the range (OMPL's 1 % of the space
    extent exceeds the range on long paths, and its minimum-expansion control then rejects every
    extension). ``temp_change_factor`` is OMPL's: a failed transition multiplies the temperature
    by its exponential. ``goal_tolerance`` is the distance at which a tree state counts as the
    goal (the snapped path ends exactly on the goal column). ``frame`` is the second coordinate
    of the state space: ``"edge"`` is δα in each edge's own frame (Eq. 14); ``"continuous"``
    adds the shifts of the corners passed, so holding the coordinate across a junction means no
    physical turn; ``"aligned"`` (default) offsets each edge so the valid regions meet at the
    corners (``frame_offsets``). T-RRT's extension length (the range) bounds how far δα can jump
    in one motion, also through a corner: without an offset that lines the edges up, the tree
    cannot pass corners whose valid bands are shifted. ``dalpha_scale`` multiplies the second
    coordinate (OMPL's distance, range and sampling box see ``(k, scale · (δα + offset))``);
    None: ``1 / rate`` in path units per degree, capped to [0.25, 1]. ``transition``: what the
    transition test sees as a motion's cost (``_make_objective``). ``trees``: independent trees
    per plan, the best path by the evaluator is kept. ``restart_after``: a tree without a
    solution after this many T-RRT iterations is restarted (the random stream goes on), the next
    budget twice as large, up to the time limit; counted in iterations, not seconds, so a seed
    reproduces its plan. The time to a first solution of forward-only, rate-limited RRTs is
    heavy-tailed (a tree whose frontier sits at dead ends, or whose temperature dropped to 0,
    never recovers). None: one search per tree.
    """

    range_k: float | None = None
    goal_bias: float = 0.2
    init_temperature: float = 1e-4
    temp_change_factor: float = 0.2
    frontier_threshold: float | None = None
    frontier_node_ratio: float = 0.1
    goal_tolerance: float = 0.5
    frame: str = "aligned"
    dalpha_scale: float | None = None
    transition: str = "rise"
    trees: int = 8
    restart_after: int | None = 2000
    extra: dict = field(default_factory=dict)


@dataclass
class RawSolution:
    """One tree's path: vertices (k, δα + offset of their edge) and what its search did."""

    k: np.ndarray
    coordinate: np.ndarray
    seconds: float
    attempts: int = 1
    iterations: int = 0


@dataclass
class TRRTRun:
    """All trees of one plan: their solutions (solved trees only) and the totals.

    ``seconds`` includes the set-up (frame offsets, map tables); each solution's ``seconds`` is
    its tree's search alone.
    """

    solutions: list[RawSolution]
    offsets: np.ndarray
    seconds: float
    state_cost_calls: int
    motion_checks: int
    trees: int
    attempts: int

    @property
    def exact(self) -> bool:
        return bool(self.solutions)


def default_settings(objective: str) -> TRRTSettings:
    """The settings of ``objective``: the same for all three, tuned with
    ``benchmarks/bench_planners_synthetic.py`` and on the shipped paper_square job.

    T-RRT's transition test sees the cost rise of each motion; a cold search (OMPL's
    ``temp_change_factor`` 0.2, near its default 0.1) follows the valleys of the map, and the
    best of 8 trees by the evaluator lands within a few per cent of the grid optimum for every
    objective on the shipped job.
    """
    del objective  # one setting serves all three
    return TRRTSettings()


class MapModel:
    """Tables of the cost map for the OMPL callbacks (bilinear cost, validity), scalar access.

    ``row_pref[r]`` and ``lower_pref[r]`` are prefix counts of invalid columns (n_a + 1) of row
    ``r`` and of the lower row of the interval ``[k_r, k_{r+1}]`` (row r, or at a junction row
    the corner seen from the next edge, ``θ = δα + shift``); ``corner_pref[n]`` the prefix counts
    of invalid samples of corner ``n`` over three turns.
    """

    def __init__(self, problem: Problem, offsets=None):
        cm = problem.costmap
        self.problem = problem
        k = np.asarray(cm.k, dtype=float)
        alpha = np.asarray(cm.dalpha_deg, dtype=float)
        self.k0, self.dk = float(k[0]), float(k[1] - k[0])
        self.uniform_k = bool(np.allclose(np.diff(k), self.dk, rtol=1e-9, atol=1e-12))
        self.k = k.tolist()
        self.k_arr = k
        self.n_k, self.n_a = problem.n_k, problem.n_a
        self.a0, self.step = float(alpha[0]), float(cm.dalpha_step_deg)
        self.a_max = float(alpha[-1])
        cost = problem.cost
        valid = problem.valid
        self.cost_tab = cost
        self.junction_k = [float(k[jg.row]) for jg in problem.junctions]
        vals = cost[valid]
        self.cost_floor = float(vals.min()) if vals.size else 0.0
        n_c = problem.n_c
        c_alpha = np.asarray(cm.corner_alpha_deg, dtype=float)
        self.c0 = float(c_alpha[0]) if n_c else 0.0
        self.n_c = n_c
        self.c_step = problem.corner_step_deg
        self.shift = [jg.shift_deg for jg in problem.junctions]
        pref = np.zeros((self.n_k, self.n_a + 1), dtype=np.int32)
        np.cumsum(~valid, axis=1, dtype=np.int32, out=pref[:, 1:])
        lower_pref = pref[:-1].copy()
        self.corner_lower = {}
        for jg in problem.junctions:
            # the corner seen from the next edge: δα of edge m+1 is the turn θ = δα + shift
            cc, cv = problem.corner_cost[jg.index], problem.corner_valid[jg.index]
            u = ((alpha + jg.shift_deg - self.c0) / self.c_step) % n_c
            q0 = np.floor(u + 1e-9).astype(np.int64) % n_c
            fr = np.where(np.abs(u - np.rint(u)) <= 1e-9, 0.0, u - np.floor(u))
            q1 = (q0 + 1) % n_c
            self.corner_lower[jg.row] = (1 - fr) * cc[q0] + fr * cc[q1]
            lower_pref[jg.row, 1:] = np.cumsum(~(cv[q0] & ((fr == 0) | cv[q1])))
        self.row_pref, self.lower_pref = pref, lower_pref
        corner_pref = np.zeros((len(problem.junctions), 3 * n_c + 1), dtype=np.int32)
        if n_c:
            np.cumsum(np.tile(~problem.corner_valid, 3), axis=1, out=corner_pref[:, 1:])
        self.corner_pref = corner_pref
        mm = np.asarray(cm.mm_per_k, dtype=float)
        self.rate_per_k = (problem.rate_deg_per_mm * mm[1:]).tolist()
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
        av = self.to_dalpha(tv, self.off_row[r] if fr <= 1e-12 else self.off_up[r])
        tab = self.cost_tab
        if self.n_a == 1:
            low = self.corner_lower.get(r) if fr > 1e-12 else None
            c0 = float(tab[r, 0] if low is None else low[0])
            return c0 + fr * (float(tab[r + 1, 0]) - c0)
        v = (av - self.a0) / self.step
        j = int(v)
        if j < 0:
            j = 0
        elif j > self.n_a - 2:
            j = self.n_a - 2
        fa = v - j
        low = self.corner_lower.get(r) if fr > 1e-12 else None
        lo0, lo1 = (tab[r, j], tab[r, j + 1]) if low is None else (low[j], low[j + 1])
        c0 = float(lo0 + fa * (lo1 - lo0))
        up0, up1 = tab[r + 1, j], tab[r + 1, j + 1]
        c1 = float(up0 + fa * (up1 - up0))
        return c0 + fr * (c1 - c0)

    def _cols(self, a_lo: float, a_hi: float) -> tuple[int, int]:
        j0 = int(math.floor((a_lo - self.a0) / self.step + 1e-9))
        j1 = int(math.ceil((a_hi - self.a0) / self.step - 1e-9))
        return max(j0, 0), min(j1, self.n_a - 1)

    def state_valid(self, kv: float, tv: float) -> bool:
        """Validity at planner coordinates; off-grid: all surrounding grid points valid."""
        r, fr = self.interval(kv)
        av = self.to_dalpha(tv, self.off_row[r] if fr <= 1e-12 else self.off_up[r])
        if av < self.a0 - 1e-9 or av > self.a_max + 1e-9:
            return False
        j0, j1 = self._cols(av, av)
        j1 += 1
        row = self.row_pref
        if fr <= 1e-12:
            return bool(row[r, j1] == row[r, j0])
        if fr >= 1 - 1e-12:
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
        if f2 <= 1e-12 and r2 > r1:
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
            j0 = np.maximum(np.floor(lo + 1e-9).astype(np.int64), 0)
            j1 = np.minimum(np.ceil(hi - 1e-9).astype(np.int64), self.n_a - 1) + 1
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
        lo = int(math.floor(pa + 1e-9))
        hi = int(math.ceil(pa + delta - 1e-9))
        if pref[hi + 1] == pref[lo]:
            return True
        lo_b = int(math.floor(pa - (self.n_c - delta) + 1e-9)) + self.n_c
        hi_b = int(math.ceil(pa - 1e-9)) + self.n_c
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
            if a1 < self.a0 - 1e-9 or a1 > self.a_max + 1e-9:
                return False
            if a2 < self.a0 - 1e-9 or a2 > self.a_max + 1e-9:
                return False
            if kj > k1 and not self.segment_valid(k1, a1, kj, a1):
                return False
            if not self.corner_ok(n, a1, a2 + self.shift[n]):
                return False
            return self.segment_valid(kj, a2, k2, a2)
        a1 = self.to_dalpha(t1, off[n])
        a2 = a1 + (t2 - t1)  # no wrap within an edge: δα is an interval there
        if min(a1, a2) < self.a0 - 1e-9 or max(a1, a2) > self.a_max + 1e-9:
            return False
        r, f2 = self.interval(k2)
        if f2 <= 1e-12 and r > 0:
            r -= 1
        if abs(a2 - a1) > self.rate_per_k[r] * (k2 - k1) + 1e-9:
            return False
        return self.segment_valid(k1, a1, k2, a2)


def full_circle(problem: Problem) -> bool:
    """The δα columns cover the whole circle (δα_max - δα_min ≥ 360° - step)."""
    cm = problem.costmap
    span = float(cm.dalpha_deg[-1] - cm.dalpha_deg[0])
    return span >= 360.0 - cm.dalpha_step_deg * (1 - 1e-9)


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
    step = problem.costmap.dalpha_step_deg
    n_a = problem.n_a
    circle = full_circle(problem)
    rows = np.asarray([jg.row for jg in problem.junctions], dtype=np.int64)
    end = problem.valid[rows].astype(float)
    nxt = problem.valid[rows + 1].astype(float)
    if circle:  # circular overlap of every shift, all junctions at once
        n_c = int(round(360.0 / step))
        e, x = end[:, :n_c], nxt[:, :n_c]
        spectrum = np.fft.rfft(x, axis=1) * np.conj(np.fft.rfft(e, axis=1))
        overlaps = np.rint(np.fft.irfft(spectrum, n=n_c, axis=1)).astype(np.int64)
        shifts = np.arange(n_c)  # overlaps[:, sh] = Σ_j end[j] nxt[(j + sh) mod n_c]
    else:
        shifts = np.arange(-(n_a - 1), n_a)
    off = [0.0]
    for n, jg in enumerate(problem.junctions):
        if circle:
            overlap = overlaps[n]
        else:  # [n]: Σ_j end[j] nxt[j + n - n_a + 1]
            overlap = np.rint(np.correlate(nxt[n], end[n], mode="full")).astype(np.int64)
        cand = off[-1] - shifts * step  # t = δα_end + off = δα_next + cand
        keep = overlap >= 0.5 * max(int(overlap.max()), 1)
        physical = off[-1] + jg.shift_deg
        turn = np.abs((cand - physical + 180.0) % 360.0 - 180.0)
        order = np.lexsort((np.abs(cand), turn, ~keep))
        best = float(cand[order[0]])
        if circle:  # the coordinate is periodic: keep the offsets compact
            best = (best + 180.0) % 360.0 - 180.0
        off.append(best)
    return np.asarray(off)


def _make_objective(
    objective: str, si, model: MapModel, eps: float, counter: dict, inv: float, transition: str
):
    """The OMPL objective with map-based ``stateCost``; ``inv`` undoes the coordinate scale.

    ``transition`` is what OMPL's T-RRT transition test sees as a motion's cost (the objective's
    ``motionCost``): ``"rise"`` the positive state-cost variation from the motion's start to its
    end (Jaillet et al.'s transition test, for every objective); ``"objective"`` the objective's
    own motion cost (work: rise + ε·length, Eq. 12; mean: the mean cost of the motion's ends,
    the integral per unit length; max: OMPL's minimax). OMPL divides the temperature by
    ``exp(motion cost / (0.1 · cost range))`` after an accepted transition; a motion cost well
    above the cost range of the tree (any absolute cost level, or ε·length on a flat landscape)
    overflows that to a temperature of exactly 0 and the tree never grows again.
    """
    cost = model.cost
    floor = model.cost_floor

    def state_cost(s):
        counter["cost"] += 1
        return base.Cost(cost(s[0], s[1] * inv) - floor)

    def rise(s1, s2):
        counter["cost"] += 2
        r = cost(s2[0], s2[1] * inv) - cost(s1[0], s1[1] * inv)
        return base.Cost(r if r > 0.0 else 0.0)

    by_rise = transition == "rise"
    if objective == "work":

        class Work(base.MechanicalWorkOptimizationObjective):
            def stateCost(self, s):  # noqa: N802 (OMPL's name)
                return state_cost(s)

            if by_rise:

                def motionCost(self, s1, s2):  # noqa: N802
                    return rise(s1, s2)

        return Work(si, eps)
    if objective == "mean":

        class Integral(base.StateCostIntegralObjective):
            def stateCost(self, s):  # noqa: N802
                return state_cost(s)

            def motionCost(self, s1, s2):  # noqa: N802
                if by_rise:
                    return rise(s1, s2)
                # the integral per unit length: one growing with the motion length would
                # freeze the temperature after the first accepted motion
                counter["cost"] += 2
                c1 = cost(s1[0], s1[1] * inv) - floor
                c2 = cost(s2[0], s2[1] * inv) - floor
                return base.Cost(0.5 * (c1 + c2))

        return Integral(si, False)

    class Minimax(base.MinimaxObjective):
        def stateCost(self, s):  # noqa: N802
            return state_cost(s)

        if by_rise:

            def motionCost(self, s1, s2):  # noqa: N802
                return rise(s1, s2)

    return Minimax(si)


class _Validator(base.MotionValidator):
    def __init__(self, si, model: MapModel, counter: dict, inv: float):
        super().__init__(si)
        self._ok = model.motion_ok
        self._counter = counter
        self._inv = inv

    def checkMotion(self, s1, s2, *rest):  # noqa: N802 (OMPL's name)
        self._counter["motion"] += 1
        inv = self._inv
        return self._ok(s1[0], s1[1] * inv, s2[0], s2[1] * inv)


def coordinate_scale(problem: Problem, settings: TRRTSettings) -> float:
    """The factor of the planner's second coordinate (``TRRTSettings.dalpha_scale``)."""
    if settings.dalpha_scale is not None:
        return float(settings.dalpha_scale)
    rate = float(np.median(problem.rate_deg_per_mm * np.asarray(problem.costmap.mm_per_k)))
    return float(np.clip(1.0 / rate, 0.25, 1.0)) if rate > 0 else 1.0


def seed_ompl(seed: int | None) -> bool:
    """Seed OMPL's process-global generator; True for the first seeding in this process.

    OMPL guarantees the seed only before the first sample of the process; re-seeding before a
    later plan reproduced runs with the 1.7.0 wheel too, but rmp promises reproducibility only
    for the first plan of a fresh process.
    """
    if seed is None:
        return False
    first = not _SEEDED["done"]
    util.RNG.setSeed(int(seed))
    _SEEDED["done"] = True
    return first


def solve_trrt(
    problem: Problem,
    objective: str,
    eps: float,
    start: int,
    goal: int,
    time_limit_s: float,
    settings: TRRTSettings,
) -> TRRTRun:
    """Grow ``settings.trees`` T-RRTs (OMPL) from (k_0, δα_start) to (k_max, δα_goal).

    Each tree runs to its first exact solution (restarted when it stalls); trees not started
    within ``time_limit_s`` are skipped. Returns every solved tree's raw path.
    """
    cm = problem.costmap
    t0 = time.perf_counter()
    offsets = frame_offsets(problem, settings.frame)
    model = MapModel(problem, offsets)
    scale = coordinate_scale(problem, settings)
    inv = 1.0 / scale
    counter = {"cost": 0, "motion": 0}
    space = base.RealVectorStateSpace(2)
    bounds = base.RealVectorBounds(2)
    bounds.setLow(0, float(cm.k[0]))
    bounds.setHigh(0, float(cm.k[-1]))
    bounds.setLow(1, model.t_low * scale)
    bounds.setHigh(1, max(model.t_high, model.t_low + 1e-9) * scale)
    space.setBounds(bounds)
    si = base.SpaceInformation(space)
    valid_fn = model.state_valid
    checker = base.StateValidityCheckerFn(lambda s: valid_fn(s[0], s[1] * inv))
    si.setStateValidityChecker(checker)
    validator = _Validator(si, model, counter, inv)
    si.setMotionValidator(validator)
    si.setup()
    g0 = float(cm.dalpha_deg[goal]) + offsets[-1]
    reps = [g0]
    if model.wrap:
        reps = [
            g0 + 360.0 * m for m in range(-4, 5) if model.t_low <= g0 + 360.0 * m <= model.t_high
        ]
    obj = _make_objective(objective, si, model, eps, counter, inv, settings.transition)

    def make_problem():
        s0 = base.State(space)
        s0[0], s0[1] = float(cm.k[0]), (float(cm.dalpha_deg[start]) + offsets[0]) * scale
        pdef = base.ProblemDefinition(si)
        pdef.addStartState(s0)
        goals = base.GoalStates(si)
        for value in reps:
            gs = base.State(space)
            gs[0], gs[1] = float(cm.k[-1]), value * scale
            goals.addState(gs)
        goals.setThreshold(settings.goal_tolerance)
        pdef.setGoal(goals)
        pdef.setOptimizationObjective(obj)
        return pdef

    reach = settings.range_k
    if reach is None:
        reach = 0.5 * float(cm.k[-1] - cm.k[0]) / (len(problem.junctions) + 1)
    frontier = 0.5 * reach if settings.frontier_threshold is None else settings.frontier_threshold

    def make_planner(pdef):
        planner = geometric.TRRT(si)
        planner.setProblemDefinition(pdef)
        planner.setRange(reach)
        planner.setGoalBias(settings.goal_bias)
        planner.setInitTemperature(settings.init_temperature)
        planner.setTempChangeFactor(settings.temp_change_factor)
        planner.setFrontierThreshold(frontier)
        planner.setFrontierNodeRatio(settings.frontier_node_ratio)
        planner.setup()
        return planner

    deadline = t0 + float(time_limit_s)
    clock = time.perf_counter
    solutions, attempts, trees = [], 0, 0
    for _ in range(max(int(settings.trees), 1)):
        if clock() >= deadline:
            break
        trees += 1
        t_tree = clock()
        budget = settings.restart_after
        exact, tries, iterations = False, 0, 0
        while not exact and clock() < deadline:
            slice_n = [0, budget]

            def stop(slice_n=slice_n):  # evaluated once per T-RRT iteration
                slice_n[0] += 1
                return (slice_n[1] is not None and slice_n[0] > slice_n[1]) or clock() >= deadline

            pdef = make_problem()
            planner = make_planner(pdef)
            stop_fn = base.PlannerTerminationConditionFn(stop)
            planner.solve(base.PlannerTerminationCondition(stop_fn))
            tries += 1
            iterations += slice_n[0]
            exact = bool(pdef.hasExactSolution())
            if exact:
                path = pdef.getSolutionPath()
                states = [path.getState(n) for n in range(path.getStateCount())]
                solutions.append(
                    RawSolution(
                        k=np.asarray([st[0] for st in states], dtype=float),
                        coordinate=np.asarray([st[1] * inv for st in states], dtype=float),
                        seconds=clock() - t_tree,
                        attempts=tries,
                        iterations=iterations,
                    )
                )
            elif budget is not None:
                budget = 2 * budget
            del planner, pdef
        attempts += tries
        if not exact:
            break  # out of time
    seconds = time.perf_counter() - t0
    return TRRTRun(
        solutions=solutions,
        offsets=offsets,
        seconds=seconds,
        state_cost_calls=counter["cost"],
        motion_checks=counter["motion"],
        trees=trees,
        attempts=attempts,
    )


def resample_rows(
    problem: Problem, raw_k: np.ndarray, raw_a: np.ndarray, offsets: np.ndarray | None = None
) -> np.ndarray:
    """δα at every row from the vertices (k, δα + offset), shape (n_k,).

    Linear in k between vertices of the same edge; a vertex pair across a junction holds the
    first δα up to the corner and the second one after it (the motion model of the validator).
    """
    k = np.asarray(problem.costmap.k, dtype=float)
    jk = np.asarray([k[jg.row] for jg in problem.junctions])
    frame = np.searchsorted(jk, raw_k, side="left")
    pieces: list[list[tuple[float, float]]] = [[] for _ in range(len(jk) + 1)]
    for v in range(raw_k.shape[0] - 1):
        e1, e2 = int(frame[v]), int(frame[v + 1])
        pieces[e1].append((raw_k[v], raw_a[v]))
        if e2 != e1:
            pieces[e1].append((jk[e1], raw_a[v]))
            pieces[e2].append((jk[e1], raw_a[v + 1]))
    pieces[int(frame[-1])].append((raw_k[-1], raw_a[-1]))
    out = np.empty(problem.n_k)
    off = np.zeros(len(jk) + 1) if offsets is None else np.asarray(offsets, dtype=float)
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    centre = 0.5 * (alpha[0] + alpha[-1])
    for seg in range(len(jk) + 1):
        rows = np.flatnonzero(problem.segment == seg)
        pts = np.asarray(pieces[seg], dtype=float).reshape(-1, 2)
        a = np.interp(k[rows], pts[:, 0], pts[:, 1]) - off[seg]
        if full_circle(problem):  # one representative for the whole edge (no wrap within it)
            a -= 360.0 * np.rint((np.mean(a) - centre) / 360.0)
        out[rows] = a
    return out
