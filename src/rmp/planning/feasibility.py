"""Exact reachability from RMP_ini: which k band blocks every path (for exit-3 messages).

The same DP as the grid optimum, with zero costs: a state is reachable when some valid,
rate-limited path with valid corner turns leads to it from the start (Eq. 15).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.errors import InfeasibleTaskError
from rmp.planning.grid import DPSpec, run_dp
from rmp.planning.problem import Problem, collision_note, edge_label, prepare, start_goal
from rmp.rmpspace.costmap import CostMap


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


def _blocking(cm: CostMap, first: int, last: int, reason: str) -> Blocking:
    k = np.asarray(cm.k, dtype=float)
    note = None if "collides" in reason else collision_note(cm, first, last)
    if note is not None:
        reason = f"{reason}: {note}"
    return Blocking(first, last, float(k[first]), float(k[last]), int(cm.edge[first]), reason)


def blocking_of(
    problem: Problem, start: int, goal: int, rotation_limit_deg: float | None = None
) -> Blocking | None:
    """The blocking band of a prepared problem, or None when the goal is reachable."""
    cm = problem.costmap
    zeros = np.zeros((problem.n_k, problem.n_a))
    spec = DPSpec(mode="sum", node=zeros, mask=problem.valid)
    trace = run_dp(problem, spec, start, rotation_limit_deg, stop_when_dead=True)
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


def find_blocking(
    costmap: CostMap, rate_deg_per_mm: float = 2.0, rotation_limit_deg: float | None = None
) -> Blocking | None:
    """First blocked k range and edge, or None when a feasible path exists.

    A map whose start or goal row has no valid state is blocked at that row.
    """
    try:
        start, goal = start_goal(costmap)
    except InfeasibleTaskError:
        valid = np.asarray(costmap.valid, dtype=bool)
        row = 0 if not valid[0].any() else costmap.n_k - 1
        name = "start" if row == 0 else "goal"
        return _blocking(costmap, row, row, f"no valid tool rotation at the {name}")
    return blocking_of(prepare(costmap, rate_deg_per_mm), start, goal, rotation_limit_deg)
