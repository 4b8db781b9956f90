"""The planning problem on a cost map: rate windows, corner exits, start and goal (Eq. 14-15).

A path visits every row of the map once, forward in k. Within an edge the tool rotation may change
by at most ``rate_deg_per_mm · Δs`` between rows, ``Δs = Δk · mm_per_k`` of the edge the step
lies on (row ``i + 1``'s edge, Algorithm 1: ``k ∈ ((m-1)l, ml]`` is edge m). At a junction row ``i``
the tool turns in place on the corner circle to an angle θ (frame of the ending edge); it leaves
the corner with ``b = θ - shift`` in the next edge's frame and moves rate-limited from ``b`` to
row ``i + 1``. The exits ``b`` of a junction lie on the δα grid of the next edge (every column,
extended by the rate window on both sides): a turn ending at ``θ = b + shift`` lets the tool
reach row ``i + 1`` holding δα = ``b``, which needs no rotation, whatever the shift. θ is
generally off the corner circle's samples; its cost and validity come from the circle by
linear interpolation (valid when both neighbouring samples are).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rmp.errors import InfeasibleTaskError, InputError
from rmp.median import median
from rmp.planning.prefix_sums import prefix_sum
from rmp.rmpspace.costmap import CostMap
from rmp.tolerances import GRID_SNAP, GRID_UNIFORM_REL, WINDOW_FLOOR

EPSILON_RELATIVE = 1e-3


@dataclass(frozen=True)
class JunctionGeometry:
    """Corner exits of one junction, all arrays shape (n_e,), ordered by ``b``.

    ``exit_col[e]`` is the column index of the exit on the next edge's δα grid (it may lie up to
    the rate window outside ``0 .. n_a - 1``), ``exit_b[e] = δα_0 + step · exit_col[e]``. The
    turn ends at ``θ = exit_b + shift``: position ``exit_pos[e] ∈ [0, n_c)`` on the corner circle
    (in samples from ``corner_alpha_deg[0]``; integer when θ is a sample), ``exit_q[e]`` and
    ``exit_frac[e]`` its lower sample and fraction, and ``exit_m[e]`` the full turns with
    ``exit_b = corner_alpha_deg[0] + exit_pos · step_c - shift + 360 · exit_m``. ``window``:
    the columns an exit reaches in row ``i + 1`` are ``|j - exit_col| ≤ window``.
    """

    index: int
    row: int
    shift_deg: float
    limit_deg: float
    window: int
    exit_col: np.ndarray
    exit_b: np.ndarray
    exit_pos: np.ndarray
    exit_q: np.ndarray
    exit_frac: np.ndarray
    exit_m: np.ndarray

    @property
    def n_e(self) -> int:
        return int(self.exit_b.shape[0])


@dataclass(frozen=True)
class Problem:
    """A cost map checked and prepared for the planners.

    ``cost`` is ``cost_mm`` with invalid states set to 0 (validity is carried by ``valid``);
    ``step_limit_deg[i]`` and ``window[i]`` (columns) bound ``|δα_{i+1} - δα_i|``, shape (n_k-1,);
    ``col_corner[j]`` is the corner sample of column ``j``, shape (n_a,); ``segment[i]`` the number
    of junctions before row ``i``; ``cum_shift_deg[s]`` the sum of the shifts before segment ``s``;
    ``cache`` holds tables derived from the map alone (the planners fill it on first use).
    """

    costmap: CostMap
    rate_deg_per_mm: float
    cost: np.ndarray
    valid: np.ndarray
    corner_cost: np.ndarray
    corner_valid: np.ndarray
    step_limit_deg: np.ndarray
    window: np.ndarray
    col_corner: np.ndarray
    junctions: tuple[JunctionGeometry, ...]
    junction_at: np.ndarray
    segment: np.ndarray
    cum_shift_deg: np.ndarray
    corner_step_deg: float
    cache: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def n_k(self) -> int:
        return self.costmap.n_k

    @property
    def n_a(self) -> int:
        return self.costmap.n_alpha

    @property
    def n_c(self) -> int:
        return int(self.corner_cost.shape[1]) if self.corner_cost.ndim == 2 else 0


def default_epsilon(costmap: CostMap) -> float:
    """ε of Eq. 12: ``EPSILON_RELATIVE`` times the median valid state cost (mm per unit length).

    The length is measured in the (k, δα°) space, so ε·length is small against the cost variations
    (paper §6.1: ε "set low in relation to the motion cost values").
    """
    values = np.asarray(costmap.cost_mm)[np.asarray(costmap.valid, dtype=bool)]
    values = values[np.isfinite(values)]
    scale = median(values) if values.size else 1.0
    return EPSILON_RELATIVE * (scale if scale > 0 else 1.0)


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise InputError(f"cost map: {message}")


def _check_costmap(cm: CostMap) -> None:
    n_k, n_a = cm.n_k, cm.n_alpha
    _require(n_k >= 2 and n_a >= 1, f"needs at least 2 rows and 1 column, got {n_k} x {n_a}")
    _require(np.shape(cm.cost_mm) == (n_k, n_a), f"cost_mm shape {np.shape(cm.cost_mm)}")
    _require(np.shape(cm.valid) == (n_k, n_a), f"valid shape {np.shape(cm.valid)}")
    _require(np.shape(cm.edge) == (n_k,), f"edge shape {np.shape(cm.edge)}")
    _require(np.shape(cm.mm_per_k) == (n_k,), f"mm_per_k shape {np.shape(cm.mm_per_k)}")
    k = np.asarray(cm.k, dtype=float)
    _require(bool(np.all(np.isfinite(k))) and bool(np.all(np.diff(k) > 0)), "k must increase")
    a = np.asarray(cm.dalpha_deg, dtype=float)
    if n_a > 1:
        d = np.diff(a)
        _require(
            bool(np.all(d > 0)) and np.ptp(d) <= GRID_UNIFORM_REL * d[0],
            "dalpha_deg must be uniform",
        )
    mm = np.asarray(cm.mm_per_k, dtype=float)
    _require(bool(np.all(np.isfinite(mm) & (mm > 0))), "mm_per_k must be positive")
    valid = np.asarray(cm.valid, dtype=bool)
    cost = np.asarray(cm.cost_mm, dtype=float)
    _require(bool(np.all(np.isfinite(cost[valid]))), "cost_mm must be finite where valid")
    jr = np.asarray(cm.junction_rows)
    n_j = jr.shape[0]
    edge = np.asarray(cm.edge)
    expected = np.flatnonzero(edge[:-1] != edge[1:])
    _require(np.array_equal(np.sort(jr), expected), "junction_rows disagree with edge")
    _require(np.shape(cm.corner_shift_deg) == (n_j,), "corner_shift_deg needs one per junction")
    if n_j:
        n_c = np.shape(cm.corner_alpha_deg)[0]
        _require(np.shape(cm.corner_cost_mm) == (n_j, n_c), "corner_cost_mm shape")
        _require(np.shape(cm.corner_valid) == (n_j, n_c), "corner_valid shape")
        c = np.asarray(cm.corner_alpha_deg, dtype=float)
        _require(n_c >= 2 and bool(np.all(np.diff(c) > 0)), "corner_alpha_deg must increase")
        step = 360.0 / n_c
        _require(
            np.allclose(np.diff(c), step, atol=GRID_UNIFORM_REL * step), "corner circle not uniform"
        )
        cv = np.asarray(cm.corner_valid, dtype=bool)
        cc = np.asarray(cm.corner_cost_mm, dtype=float)
        _require(bool(np.all(np.isfinite(cc[cv]))), "corner_cost_mm must be finite where valid")


def _corner_index(angles: np.ndarray, c0: float, step: float, n_c: int) -> np.ndarray:
    u = (np.asarray(angles, dtype=float) - c0) / step
    q = np.rint(u)
    _require(
        bool(np.all(np.abs(u - q) <= GRID_SNAP)), "corner samples are not aligned with dalpha_deg"
    )
    return (q.astype(np.int64) % n_c).astype(np.int64)


def _junction(jj, row, shift, limit, alpha, step, c_alpha) -> JunctionGeometry:
    """Exits of junction ``jj``: the grid columns within ``limit`` of the next row's range."""
    n_a = alpha.shape[0]
    n_c = c_alpha.shape[0]
    c_step = 360.0 / n_c
    w = int(np.floor(limit / step + WINDOW_FLOOR)) if n_a > 1 else 0
    w = min(w, n_a + n_c)  # farther exits only repeat closer ones a full turn away
    col = np.arange(-w, n_a + w, dtype=np.int64)
    inside = (col >= 0) & (col < n_a)
    b = np.where(inside, alpha[np.clip(col, 0, n_a - 1)], alpha[0] + step * col)
    u = (b + shift - c_alpha[0]) / c_step
    near = np.rint(u)
    u = np.where(np.abs(u - near) <= GRID_SNAP, near, u)  # θ on a sample: exactly on it
    pos = np.mod(u, n_c)
    pos = np.where(pos >= n_c, 0.0, pos)
    q = np.floor(pos).astype(np.int64)
    return JunctionGeometry(
        index=jj,
        row=row,
        shift_deg=shift,
        limit_deg=limit,
        window=w,
        exit_col=col,
        exit_b=b,
        exit_pos=pos,
        exit_q=q,
        exit_frac=pos - q,
        exit_m=np.rint((u - pos) / n_c).astype(np.int64),
    )


def _rate_windows(cm: CostMap, rate_deg_per_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Rate limit of every step ``|δα_{i+1} - δα_i|`` in degrees and whole columns, (n_k - 1,)."""
    limit = cm.rate_limit_deg(rate_deg_per_mm)
    window = np.floor(limit / cm.dalpha_step_deg + WINDOW_FLOOR)
    return limit, np.minimum(window, cm.n_alpha - 1).astype(np.int64)


def _segments(cm: CostMap) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Junction index of each row (-1 elsewhere), junctions before each row (n_k,) and the sum
    of the corner shifts before each segment (n_j + 1,)."""
    n_k = cm.n_k
    jr = np.asarray(cm.junction_rows, dtype=np.int64)
    junction_at = np.full(n_k, -1, dtype=np.int64)
    junction_at[jr] = np.arange(jr.shape[0])
    segment = np.searchsorted(jr, np.arange(n_k), side="left").astype(np.int64)
    return junction_at, segment, prefix_sum(np.asarray(cm.corner_shift_deg, dtype=float))


def _corner_tables(cm: CostMap, alpha: np.ndarray, step: float):
    """Corner circles: angles (n_c,), step, corner sample of each column (n_a,), costs (invalid
    set to 0) and validity (n_j, n_c); empty without junctions."""
    n_a = alpha.shape[0]
    if not np.asarray(cm.junction_rows).shape[0]:
        empty = np.zeros((0, 0))
        return np.zeros(0), step, np.zeros(n_a, dtype=np.int64), empty, empty.astype(bool)
    c_alpha = np.asarray(cm.corner_alpha_deg, dtype=float)
    n_c = c_alpha.shape[0]
    c_step = 360.0 / n_c
    _require(
        abs(c_step - step) <= GRID_UNIFORM_REL * step or n_a == 1,
        "corner step differs from δα step",
    )
    col_corner = _corner_index(alpha, c_alpha[0], c_step, n_c)
    corner_valid = np.asarray(cm.corner_valid, dtype=bool)
    corner_cost = np.where(corner_valid, np.asarray(cm.corner_cost_mm, dtype=float), 0.0)
    return c_alpha, c_step, col_corner, corner_cost, corner_valid


def check_map(costmap: CostMap, rate_deg_per_mm: float = 2.0) -> None:
    """The checks of ``prepare`` alone (the same ``InputError``), for the planners that only
    score a path on the map (the baselines)."""
    if not (np.isfinite(rate_deg_per_mm) and rate_deg_per_mm > 0):
        raise InputError(f"rotation rate limit must be positive, got {rate_deg_per_mm!r} deg/mm")
    _check_costmap(costmap)
    _corner_tables(costmap, np.asarray(costmap.dalpha_deg, dtype=float), costmap.dalpha_step_deg)


def prepare(costmap: CostMap, rate_deg_per_mm: float = 2.0) -> Problem:
    """Check ``costmap`` and precompute rate windows and corner exits.

    Raises
    ------
    InputError
        Inconsistent shapes, non-uniform δα, misaligned corner circle, rate not positive.
    """
    check_map(costmap, rate_deg_per_mm)
    cm = costmap
    alpha = np.asarray(cm.dalpha_deg, dtype=float)
    step = cm.dalpha_step_deg
    valid = np.asarray(cm.valid, dtype=bool)
    limit, window = _rate_windows(cm, rate_deg_per_mm)
    junction_at, segment, cum_shift = _segments(cm)
    c_alpha, c_step, col_corner, corner_cost, corner_valid = _corner_tables(cm, alpha, step)
    jr = np.asarray(cm.junction_rows, dtype=np.int64)
    shifts = np.asarray(cm.corner_shift_deg, dtype=float)
    junctions = tuple(
        _junction(jj, int(jr[jj]), float(shifts[jj]), float(limit[jr[jj]]), alpha, step, c_alpha)
        for jj in range(jr.shape[0])
    )
    return Problem(
        costmap=cm,
        rate_deg_per_mm=float(rate_deg_per_mm),
        cost=np.where(valid, np.asarray(cm.cost_mm, dtype=float), 0.0),
        valid=valid,
        corner_cost=corner_cost,
        corner_valid=corner_valid,
        step_limit_deg=limit,
        window=window,
        col_corner=col_corner,
        junctions=junctions,
        junction_at=junction_at,
        segment=segment,
        cum_shift_deg=cum_shift,
        corner_step_deg=float(c_step),
    )


def edge_label(costmap: CostMap, row: int) -> str:
    """``"edge m"`` (1-based, Algorithm 1) of a row, for messages."""
    return f"edge {int(np.asarray(costmap.edge)[row]) + 1}"


def collision_note(cm: CostMap, first: int, last: int, extent: bool = False) -> str | None:
    """``'<body> vs <obstacle> collides'`` for the pair that takes out most states of rows
    ``first..last`` (None when no collision does); with ``extent`` also the k range of the
    rows around them that pair hits."""
    pairs = getattr(cm, "collision_pair", None)
    if pairs is None:
        return None
    pairs = np.asarray(pairs)
    band = pairs[first : last + 1]
    band = band[band >= 0]
    if band.size == 0:
        return None
    values, counts = np.unique(band, return_counts=True)
    pair = int(values[np.argmax(counts)])
    note = f"{cm.collision_label(pair)} collides"
    if extent:
        rows = np.any(pairs == pair, axis=1)
        lo, hi = first, last
        while lo > 0 and rows[lo - 1]:
            lo -= 1
        while hi + 1 < len(rows) and rows[hi + 1]:
            hi += 1
        note += f" at k {float(cm.k[lo]):g}-{float(cm.k[hi]):g}"
    return note


def start_goal(costmap: CostMap) -> tuple[int, int]:
    """Columns of RMP_ini and RMP_goal, Eq. 15: the valid minimum-cost δα at k = 0 and k = k_max.

    Ties go to the lowest column. Raises InfeasibleTaskError when an end has no valid state.
    Each end is chosen alone; the planners keep this pair when a feasible path joins it, else
    they use ``feasibility.plan_ends``'s reachable minimum.
    """
    valid = np.asarray(costmap.valid, dtype=bool)
    cost = np.asarray(costmap.cost_mm, dtype=float)
    out = []
    for row, name in ((0, "start"), (costmap.n_k - 1, "goal")):
        ok = valid[row]
        if not ok.any():
            note = collision_note(costmap, row, row, extent=True)
            raise InfeasibleTaskError(
                f"no valid tool rotation at the {name} (k {float(costmap.k[row]):g}, "
                f"{edge_label(costmap, row)})" + ("" if note is None else f": {note}")
            )
        out.append(int(np.argmin(np.where(ok, cost[row], np.inf))))
    return out[0], out[1]
