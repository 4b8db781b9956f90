"""Exact reachability on the grid: the ends every planner uses, and which k band blocks every
path (for exit-3 messages).

The same DP as the grid optimum, with zero costs: a state is reachable when some valid,
rate-limited path with valid corner turns leads to it from the start. ``plan_ends`` keeps
Eq. 15's start and goal when a path joins them; otherwise the goal becomes the valid
minimum-cost δα of the last row among those reachable from that start, and when no last-row
state is reachable from it the start becomes the minimum-cost valid first-row state from which
one is (``Ends``). The task fixes the tool's position and axis at both ends, not its rotation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rmp.errors import InfeasibleTaskError
from rmp.planning.grid import DPSpec, run_dp
from rmp.planning.problem import Problem, collision_note, edge_label, prepare, start_goal
from rmp.rmpspace.costmap import CostMap

#: How an end was chosen: Eq. 15 (the valid minimum of its row), or the valid minimum among
#: the states a feasible path joins to the other end.
EQ15, REACHABLE_MINIMUM = "Eq. 15", "reachable minimum"


@dataclass(frozen=True)
class Blocking:
    """The first band of rows no path from the start gets through.

    ``first_row``..``last_row`` (inclusive), their k values, the 0-based ``edge`` of the first
    row and a short ``reason``.
    """

    first_row: int
    last_row: int
    k_from: float
    k_to: float
    edge: int
    reason: str

    def message(self) -> str:
        """One line for ``InfeasibleTaskError``."""
        where = (
            f"k {self.k_from:g}"
            if self.first_row == self.last_row
            else (f"k {self.k_from:g}-{self.k_to:g}")
        )
        return f"no feasible path: {self.reason} at {where} (edge {self.edge + 1})"


@dataclass(frozen=True)
class Ends:
    """The columns of RMP_ini and RMP_goal every planner uses and Eq. 15's own two, with the
    map's δα grid ``dalpha_deg`` (n_a,) to name them.

    ``start``/``goal`` differ from ``eq15_start``/``eq15_goal`` only when no feasible path
    joins Eq. 15's pair (``plan_ends``).
    """

    start: int
    goal: int
    eq15_start: int
    eq15_goal: int
    dalpha_deg: np.ndarray = field(compare=False, repr=False)

    @property
    def moved(self) -> bool:
        """An end is not Eq. 15's."""
        return (self.start, self.goal) != (self.eq15_start, self.eq15_goal)

    def _columns(self, end: str) -> tuple[int, int]:
        if end == "start":
            return self.start, self.eq15_start
        return self.goal, self.eq15_goal

    def rule(self, end: str) -> str:
        """``EQ15`` when the ``"start"`` or ``"goal"`` column is Eq. 15's, else
        ``REACHABLE_MINIMUM``."""
        col, eq15 = self._columns(end)
        return EQ15 if col == eq15 else REACHABLE_MINIMUM

    def reason(self, end: str) -> str | None:
        """Why the ``"start"`` or ``"goal"`` moved from Eq. 15's choice (None: it did not)."""
        if self.rule(end) == EQ15:
            return None
        if self.start != self.eq15_start:
            return "no goal is reachable from Eq. 15's start"
        return "Eq. 15's goal is not reachable from the start"

    def entry(self, end: str) -> dict:
        """The summary entry of the ``"start"`` or ``"goal"``: ``rule``, ``deg``, ``eq15_deg``
        and ``reason`` (None when the end is Eq. 15's)."""
        col, eq15 = self._columns(end)
        return {
            "rule": self.rule(end),
            "deg": float(self.dalpha_deg[col]),
            "eq15_deg": float(self.dalpha_deg[eq15]),
            "reason": self.reason(end),
        }

    def notes(self) -> list[str]:
        """One line per end that moved from Eq. 15's choice, for the run's warnings."""
        out = []
        for end in ("start", "goal"):
            col, eq15 = self._columns(end)
            if col != eq15:
                new, old = float(self.dalpha_deg[col]), float(self.dalpha_deg[eq15])
                out.append(
                    f"{end} rotation {new:g} deg instead of Eq. 15's {old:g} deg: "
                    f"{self.reason(end)} (the {REACHABLE_MINIMUM})"
                )
        return out


def _blocking(cm: CostMap, first: int, last: int, reason: str) -> Blocking:
    k = np.asarray(cm.k, dtype=float)
    note = None if "collides" in reason else collision_note(cm, first, last)
    if note is not None:
        reason = f"{reason}: {note}"
    return Blocking(first, last, float(k[first]), float(k[last]), int(cm.edge[first]), reason)


def _reach(problem: Problem, start: int, rotation_limit_deg: float | None, spec=None):
    """The zero-cost DP from column ``start`` of row 0 (``grid.run_dp``, stopped where no state
    is left): ``f_last`` is finite (n_w, n_a) where a feasible path reaches the last row."""
    if spec is None:
        zeros = np.zeros((problem.n_k, problem.n_a))
        spec = DPSpec(mode="sum", node=zeros, mask=problem.valid)
    return run_dp(problem, spec, start, rotation_limit_deg, stop_when_dead=True)


def _reached(trace) -> np.ndarray:
    """The last-row columns a trace of ``_reach`` reaches, (n_a,) bool."""
    if trace.dead_row is not None:
        return np.zeros(trace.f_last.shape[-1], dtype=bool)
    return np.isfinite(trace.f_last).any(axis=0)


def blocking_of(
    problem: Problem, start: int, goal: int, rotation_limit_deg: float | None = None
) -> Blocking | None:
    """The blocking band of a prepared problem, or None when the goal is reachable."""
    trace = _reach(problem, start, rotation_limit_deg)
    return _blocking_in(problem, trace, goal, rotation_limit_deg)


def _blocking_in(problem: Problem, trace, goal: int, rotation_limit_deg) -> Blocking | None:
    """``blocking_of`` from the trace of ``_reach``."""
    cm = problem.costmap
    dead = trace.dead_row
    if dead is None:
        if np.isfinite(trace.f_last[:, goal]).any():
            return None
        alpha = float(cm.dalpha_deg[goal])
        return _blocking(
            cm, problem.n_k - 1, problem.n_k - 1, f"goal rotation {alpha:g} deg not reachable"
        )
    any_valid = problem.valid.any(axis=1)
    if not any_valid[dead]:
        last = dead
        while last + 1 < problem.n_k and not any_valid[last + 1]:
            last += 1
        return _blocking(cm, dead, last, "no valid tool rotation")
    if dead >= 1 and problem.junction_at[dead - 1] >= 0:
        reason = f"no valid corner turn from {edge_label(cm, dead - 1)} reaches a valid rotation"
        turn = _corner_collision_note(cm, int(problem.junction_at[dead - 1]))
        return _blocking(cm, dead, dead, reason if turn is None else f"{reason}: {turn}")
    reason = f"valid rotations not reachable within {problem.rate_deg_per_mm:g} deg/mm"
    if rotation_limit_deg is not None:
        reason += f" and ±{rotation_limit_deg:g} deg accumulated rotation"
    return _blocking(cm, dead, dead, reason)


def _corner_collision_note(cm: CostMap, junction: int) -> str | None:
    """The pair that takes out most turn states of corner ``junction`` (None: no collision)."""
    pairs = getattr(cm, "corner_collision_pair", None)
    if pairs is None or junction >= len(pairs):
        return None
    hits = np.asarray(pairs)[junction]
    hits = hits[hits >= 0]
    if hits.size == 0:
        return None
    values, counts = np.unique(hits, return_counts=True)
    return f"{cm.collision_label(int(values[np.argmax(counts)]))} collides in the turn"


def _cheapest(problem: Problem, row: int, ok: np.ndarray) -> int:
    """The minimum-cost column of ``row`` among ``ok`` (n_a,) bool, ties to the lowest."""
    return int(np.argmin(np.where(ok, problem.cost[row], np.inf)))


def _starts_by_cost(problem: Problem) -> np.ndarray:
    """The valid columns of row 0 by ascending cost, ties by column (Eq. 15's order)."""
    cols = np.flatnonzero(problem.valid[0])
    return cols[np.argsort(problem.cost[0, cols], kind="stable")]


def _with_free_first_row(cm: CostMap, rate_deg_per_mm: float) -> CostMap:
    """``cm`` with one valid row before row 0 whose step to row 0 allows any δα (its rate window
    covers every column); the junctions move one row down with everything else."""
    span = (cm.n_alpha + 1) * cm.dalpha_step_deg / (rate_deg_per_mm * float(cm.mm_per_k[0]))
    k = np.asarray(cm.k, dtype=float)
    turn = None if cm.turn_deg_per_k is None else np.asarray(cm.turn_deg_per_k, dtype=float)

    def ahead(a: np.ndarray, first) -> np.ndarray:
        a = np.asarray(a)
        return np.concatenate([np.full((1, *a.shape[1:]), first, dtype=a.dtype), a])

    return CostMap(
        k=ahead(k, k[0] - max(span, 1.0)),
        dalpha_deg=np.asarray(cm.dalpha_deg, dtype=float),
        cost_mm=ahead(np.asarray(cm.cost_mm, dtype=float), 0.0),
        valid=ahead(np.asarray(cm.valid, dtype=bool), True),
        dx_mm=np.zeros((0, 3)),
        edge=ahead(cm.edge, np.asarray(cm.edge)[0]),
        mm_per_k=ahead(np.asarray(cm.mm_per_k, dtype=float), float(cm.mm_per_k[0])),
        junction_rows=np.asarray(cm.junction_rows, dtype=np.int64) + 1,
        corner_shift_deg=cm.corner_shift_deg,
        corner_alpha_deg=cm.corner_alpha_deg,
        corner_cost_mm=cm.corner_cost_mm,
        corner_valid=cm.corner_valid,
        turn_deg_per_k=None if turn is None else ahead(turn, 0.0),
    )


def best_start(problem: Problem, rotation_limit_deg: float | None = None) -> int | None:
    """The minimum-cost valid column of row 0 from which a feasible path reaches some state of
    the last row (ties to the lowest column); None when there is none.

    Without a rotation limit one DP answers for every start at once: on the map with a free
    row ahead of row 0 (``_with_free_first_row``) the sum DP whose only node costs are the
    starts' ranks in cost order (row 0) gives at every last-row state the lowest rank that
    reaches it. A rotation limit is counted from the start, so then the starts are tried one
    DP each in cost order.
    """
    order = _starts_by_cost(problem)
    if rotation_limit_deg is not None:
        for start in order.tolist():
            if _reached(_reach(problem, start, rotation_limit_deg)).any():
                return start
        return None
    rate = problem.rate_deg_per_mm
    free = prepare(_with_free_first_row(problem.costmap, rate), rate)
    node = np.zeros((problem.n_k + 1, problem.n_a))
    node[1, order] = np.arange(order.shape[0], dtype=float)
    spec = DPSpec(mode="sum", node=node, mask=free.valid)
    trace = _reach(free, 0, None, spec)
    if trace.dead_row is not None or not np.isfinite(trace.f_last).any():
        return None
    return int(order[int(np.min(trace.f_last))])


def plan_ends(problem: Problem, rotation_limit_deg: float | None = None) -> Ends:
    """The start and goal columns of every planner (see the module docstring).

    Eq. 15's pair when a feasible path joins it; else Eq. 15's start and the minimum-cost
    last-row state reachable from it; else the start of ``best_start`` and the minimum-cost
    last-row state reachable from that. Raises InfeasibleTaskError when an end row has no
    valid state (``start_goal``) or no pair is joined (the blocking band of Eq. 15's pair).
    """
    s0, g0 = start_goal(problem.costmap)
    alpha = np.asarray(problem.costmap.dalpha_deg, dtype=float)
    trace = _reach(problem, s0, rotation_limit_deg)
    reached = _reached(trace)
    if reached[g0]:
        return Ends(s0, g0, s0, g0, alpha)
    if reached.any():
        return Ends(s0, _cheapest(problem, -1, reached), s0, g0, alpha)
    start = best_start(problem, rotation_limit_deg)
    if start is None:
        raise InfeasibleTaskError(_blocking_in(problem, trace, g0, rotation_limit_deg).message())
    reached = _reached(_reach(problem, start, rotation_limit_deg))
    return Ends(start, _cheapest(problem, -1, reached), s0, g0, alpha)


def find_blocking(
    costmap: CostMap, rate_deg_per_mm: float = 2.0, rotation_limit_deg: float | None = None
) -> Blocking | None:
    """First blocked k range and edge of Eq. 15's pair when no feasible path joins any start
    and goal (``plan_ends``); None when one does.

    A map whose start or goal row has no valid state is blocked at that row.
    """
    try:
        start, goal = start_goal(costmap)
    except InfeasibleTaskError:
        valid = np.asarray(costmap.valid, dtype=bool)
        row = 0 if not valid[0].any() else costmap.n_k - 1
        name = "start" if row == 0 else "goal"
        return _blocking(costmap, row, row, f"no valid tool rotation at the {name}")
    problem = prepare(costmap, rate_deg_per_mm)
    try:
        plan_ends(problem, rotation_limit_deg)
    except InfeasibleTaskError:
        return blocking_of(problem, start, goal, rotation_limit_deg)
    return None
