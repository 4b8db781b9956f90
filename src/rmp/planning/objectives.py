"""Objectives of a path: mechanical work (Eq. 12), mean and maximum state cost, and validity.

This evaluator scores every planner's result the same way. A path is the tool rotation at every
row plus one ``CornerTurn`` per junction. It is walked as a sequence of states: the rows of an
edge, then at a junction the samples of the corner circle the turn sweeps (the start angle, the
corner samples strictly inside the turn, the end angle), then the next edge's rows. Off-grid
angles are interpolated linearly between columns (between corner samples on the circle); an
off-grid state is valid when both neighbouring grid points are.

* ``work`` = Σ max(0, c_{n+1} - c_n) + ε Σ d_n over that sequence, d_n the (k, δα°) distance
  (a corner contributes its swept angle, the move off the corner ``√(Δk² + (δα - b)²)``);
* ``mean`` = mean state cost over the rows (mm); ``max`` = the largest cost of the sequence (mm).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.errors import InputError
from rmp.planning.angles import wrap_deg
from rmp.planning.corner_interpolation import on_corner_circle
from rmp.planning.path import CornerTurn
from rmp.planning.prefix_sums import prefix_sum
from rmp.planning.problem import default_epsilon, edge_label
from rmp.rmpspace.costmap import CostMap
from rmp.settings import OBJECTIVES
from rmp.tolerances import GRID_SNAP, PATH_CHECK_DEG


@dataclass(frozen=True)
class PathMetrics:
    """All objectives and the validity report of one path (shapes: rows (n_k,), corners (n_j,))."""

    work: float
    mean_mm: float
    max_mm: float
    cost_mm: np.ndarray
    row_valid: np.ndarray
    rate_ok: np.ndarray
    corner_ok: np.ndarray
    rotation_deg: np.ndarray
    corner_rotation_deg: np.ndarray
    rotation_ok: bool
    violations: tuple[str, ...]

    @property
    def valid(self) -> bool:
        return not self.violations

    @property
    def invalid_rows(self) -> np.ndarray:
        return np.flatnonzero(~self.row_valid)

    def value(self, objective: str) -> float:
        """The value of ``objective`` (``work``, ``mean`` or ``max``)."""
        check_objective(objective)
        return {"work": self.work, "mean": self.mean_mm, "max": self.max_mm}[objective]


def check_objective(objective: str) -> None:
    if objective not in OBJECTIVES:
        raise InputError(f"unknown objective {objective!r}; choose one of {', '.join(OBJECTIVES)}")


def gap(value: float, optimum: float) -> float:
    """Relative gap ``(value - optimum) / |optimum|`` (0 when both are 0, inf when only it is)."""
    if optimum == 0:
        return 0.0 if value == 0 else float("inf")
    return float((value - optimum) / abs(optimum))


def interpolate_row(values, valid, alpha0, step, angles):
    """Cost and validity at real angles on rows, linear between columns.

    values, valid : shape (m, n_a); angles : shape (m,) → (cost (m,), ok (m,)).
    """
    n_a = values.shape[1]
    u = (np.asarray(angles, dtype=float) - alpha0) / step
    inside = (u >= -GRID_SNAP) & (u <= n_a - 1 + GRID_SNAP)
    u = np.clip(u, 0.0, n_a - 1)
    j0 = np.clip(np.floor(u + GRID_SNAP).astype(np.int64), 0, n_a - 1)
    fr = u - j0
    on = np.abs(fr) <= GRID_SNAP
    j1 = np.minimum(j0 + 1, n_a - 1)
    rows = np.arange(values.shape[0])
    c = np.where(on, values[rows, j0], (1 - fr) * values[rows, j0] + fr * values[rows, j1])
    ok = inside & valid[rows, j0] & (on | valid[rows, j1])
    return np.where(inside, c, np.nan), ok


def _sweep_samples(cm: CostMap, jj: int, a: float, swept: float):
    """Costs, validity and angles of the corner samples swept from ``a`` by ``swept`` degrees:
    the start, the samples strictly inside the turn, the end; each shape (m,)."""
    c_alpha = np.asarray(cm.corner_alpha_deg, dtype=float)
    step = 360.0 / c_alpha.shape[0]
    ua = (a - c_alpha[0]) / step
    ub = ua + swept / step
    tol = GRID_SNAP
    if abs(swept) <= tol * step:
        pos = np.array([ua])
    elif swept > 0:
        inner = np.arange(np.floor(ua + tol) + 1, np.ceil(ub - tol))
        pos = np.concatenate([[ua], inner, [ub]])
    else:
        inner = np.arange(np.ceil(ua - tol) - 1, np.floor(ub + tol), -1)
        pos = np.concatenate([[ua], inner, [ub]])
    cc = np.asarray(cm.corner_cost_mm, dtype=float)[jj]
    cv = np.asarray(cm.corner_valid, dtype=bool)[jj]
    c, ok = on_corner_circle(cc, cv, pos, tol)
    return c, ok, pos * step


def _bands(idx: np.ndarray) -> list[tuple[int, int]]:
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    ends = np.concatenate([idx[breaks], [idx[-1]]])
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def _band_text(cm: CostMap, a: int, b: int) -> str:
    k = np.asarray(cm.k, dtype=float)
    where = f"k {k[a]:g}" if a == b else f"k {k[a]:g}-{k[b]:g}"
    return f"{where} ({edge_label(cm, a)})"


def _checked_path(cm: CostMap, dalpha_deg, corners) -> tuple[np.ndarray, tuple]:
    """The rotations (n_k,) and corner turns of a path, checked against the map's shape."""
    a = np.asarray(dalpha_deg, dtype=float)
    if a.shape != (cm.n_k,):
        raise InputError(f"path needs one tool rotation per row ({cm.n_k}), got shape {a.shape}")
    jr = np.asarray(cm.junction_rows, dtype=np.int64)
    corners = tuple(corners)
    if len(corners) != jr.shape[0] or any(
        c.junction != n or c.row != jr[n] for n, c in enumerate(corners)
    ):
        raise InputError("path needs exactly one corner turn per junction, in order")
    return a, corners


def _turn_consistent(turn: CornerTurn, a_row: float, shift: float) -> bool:
    """The turn starts at the row's rotation, sweeps its angle and leaves at its exit."""
    return (
        abs(turn.from_deg - a_row) <= PATH_CHECK_DEG
        and abs(turn.to_deg - turn.from_deg - turn.swept_deg) <= PATH_CHECK_DEG
        and abs(wrap_deg(turn.to_deg - shift - turn.exit_deg)) <= PATH_CHECK_DEG
    )


@dataclass
class _Walk:
    """The state sequence of a path (rows, swept corner samples, rows): its costs (m,), its
    (k, δα°) length, the moves between rows (n_k - 1,) (from the corner exit at a junction),
    the rotation increments (n_k - 1,) and per corner its validity and swept angle (n_j,)."""

    seq_cost: np.ndarray
    length: float
    move: np.ndarray
    increments: np.ndarray
    corner_ok: np.ndarray
    corner_swept: np.ndarray


def _walk(cm: CostMap, a: np.ndarray, row_cost: np.ndarray, corners: tuple) -> _Walk:
    """Walk the path row by row and through every corner turn (the sequence of Eq. 12), all
    corners at once: the sequence is the rows with each corner's swept samples after its row."""
    k = np.asarray(cm.k, dtype=float)
    n_j = len(corners)
    move = np.diff(a)
    increments = move.copy()
    if n_j == 0:
        seq_len = np.concatenate([[0.0], np.hypot(np.diff(k), move)])
        return _Walk(row_cost.copy(), float(seq_len.sum()), move, increments, np.ones(0, bool),
                     np.zeros(0))  # fmt: skip
    rows = np.asarray([t.row for t in corners], dtype=np.int64)
    from_deg = np.asarray([t.from_deg for t in corners], dtype=float)
    to_deg = np.asarray([t.to_deg for t in corners], dtype=float)
    exit_deg = np.asarray([t.exit_deg for t in corners], dtype=float)
    swept = np.asarray([t.swept_deg for t in corners], dtype=float)
    c, ok, ang, first = _all_sweep_samples(cm, from_deg, swept)
    shifts = np.asarray(cm.corner_shift_deg, dtype=float)
    consistent = (
        (np.abs(from_deg - a[rows]) <= PATH_CHECK_DEG)
        & (np.abs(to_deg - from_deg - swept) <= PATH_CHECK_DEG)
        & (np.abs(wrap_deg(to_deg - shifts - exit_deg)) <= PATH_CHECK_DEG)
    )
    corner_ok = consistent & np.logical_and.reduceat(ok, first)
    move[rows] = a[rows + 1] - exit_deg
    increments[rows] = swept + move[rows]
    row_len = np.concatenate([[0.0], np.hypot(np.diff(k), move)])  # the move into each row
    corner_len = np.concatenate([[0.0], np.abs(np.diff(ang))])
    corner_len[first] = 0.0  # each corner's walk starts at its row's state
    # the samples of corner n follow row rows[n]: every later state moves by their count
    n_samples = np.diff(np.append(first, c.shape[0]))
    before = np.concatenate([[0], np.cumsum(n_samples)])
    row_at = np.arange(cm.n_k) + before[np.searchsorted(rows, np.arange(cm.n_k), side="left")]
    corner_of = np.repeat(np.arange(n_j), n_samples)
    corner_at = np.arange(c.shape[0]) + (rows + 1)[corner_of]
    seq_cost = np.empty(cm.n_k + c.shape[0])
    seq_len = np.empty_like(seq_cost)
    seq_cost[row_at], seq_cost[corner_at] = row_cost, c
    seq_len[row_at], seq_len[corner_at] = row_len, corner_len
    return _Walk(seq_cost, float(seq_len.sum()), move, increments, corner_ok, swept)


def _all_sweep_samples(cm: CostMap, from_deg: np.ndarray, swept: np.ndarray):
    """``_sweep_samples`` of every corner (n_j,) in one sequence: costs, validity and angles
    of all corners' samples (m,) and the index of each corner's first sample (n_j,)."""
    c_alpha = np.asarray(cm.corner_alpha_deg, dtype=float)
    step = 360.0 / c_alpha.shape[0]
    tol = GRID_SNAP
    ua = (from_deg - c_alpha[0]) / step
    ub = ua + swept / step
    still = np.abs(swept) <= tol * step
    fwd = swept > 0
    lo = np.where(fwd, np.floor(ua + tol) + 1, np.ceil(ua - tol) - 1)  # the inner samples
    hi = np.where(fwd, np.ceil(ub - tol), np.floor(ub + tol))
    inner = np.maximum(np.where(fwd, hi - lo, lo - hi), 0.0).astype(np.int64)
    size = np.where(still, 1, inner + 2)
    first = np.concatenate([[0], np.cumsum(size)[:-1]])
    corner = np.repeat(np.arange(size.shape[0]), size)
    local = np.arange(corner.shape[0]) - first[corner]
    sense = np.where(fwd, 1.0, -1.0)[corner]
    pos = np.where(local == 0, ua[corner], lo[corner] + sense * (local - 1))
    pos = np.where((local == size[corner] - 1) & ~still[corner], ub[corner], pos)
    cc = np.asarray(cm.corner_cost_mm, dtype=float)
    cv = np.asarray(cm.corner_valid, dtype=bool)
    c, ok = on_corner_circle(cc, cv, pos, tol, circle=corner)
    return c, ok, pos * step, first


def _violations(cm, row_ok, rate_ok, corner_ok, rot_all, rotation_limit_deg) -> list[str]:
    """One message per invalid band of rows, band above the rate limit and invalid corner, and
    one for the rotation limit."""
    k = np.asarray(cm.k, dtype=float)
    jr = np.asarray(cm.junction_rows, dtype=np.int64)
    out = [
        f"invalid states at {_band_text(cm, b0, b1)}" for b0, b1 in _bands(np.flatnonzero(~row_ok))
    ]
    for b0, b1 in _bands(np.flatnonzero(~rate_ok)):
        out.append(f"rotation rate above the limit at {_band_text(cm, b0, b1 + 1)}")
    for n in np.flatnonzero(~corner_ok):
        out.append(
            f"invalid corner turn between {edge_label(cm, int(jr[n]))} "
            f"and {edge_label(cm, int(jr[n]) + 1)} (k {k[jr[n]]:g})"
        )
    if not _rotation_within(rot_all, rotation_limit_deg):
        out.append(
            f"accumulated tool rotation {np.abs(rot_all).max():.1f} deg exceeds "
            f"±{rotation_limit_deg:g} deg"
        )
    return out


def _rotation_within(rot_all: np.ndarray, rotation_limit_deg: float | None) -> bool:
    return rotation_limit_deg is None or bool(
        np.all(np.abs(rot_all) <= rotation_limit_deg + PATH_CHECK_DEG)
    )


def _finite_mean_max(row_cost: np.ndarray, seq: np.ndarray) -> tuple[float, float, int]:
    """Mean of the finite row costs, max of the finite sequence costs, count of finite rows."""
    with np.errstate(invalid="ignore"):
        finite = row_cost[np.isfinite(row_cost)]
        mean = float(finite.mean()) if finite.size else float("nan")
        seq_f = seq[np.isfinite(seq)]
        mx = float(seq_f.max()) if seq_f.size else float("nan")
    return mean, mx, int(finite.size)


def path_metrics(
    costmap: CostMap,
    dalpha_deg,
    corners,
    epsilon: float | None = None,
    rate_deg_per_mm: float = 2.0,
    rotation_limit_deg: float | None = None,
) -> PathMetrics:
    """Objectives and validity of a path.

    dalpha_deg : shape (n_k,), rotation at each row in its edge's frame;
    corners : sequence of CornerTurn, one per junction in order.
    """
    cm = costmap
    eps = default_epsilon(cm) if epsilon is None else float(epsilon)
    a, corners = _checked_path(cm, dalpha_deg, corners)
    cost = np.asarray(cm.cost_mm, dtype=float)
    valid = np.asarray(cm.valid, dtype=bool)
    row_cost, row_ok = interpolate_row(cost, valid, float(cm.dalpha_deg[0]), cm.dalpha_step_deg, a)
    walk = _walk(cm, a, row_cost, corners)
    rises = np.diff(walk.seq_cost)
    work = float(np.nansum(np.maximum(rises, 0.0))) + eps * walk.length
    limit = cm.rate_limit_deg(rate_deg_per_mm)
    rate_ok = np.abs(walk.move) <= limit + PATH_CHECK_DEG
    rotation = prefix_sum(walk.increments)
    jr = np.asarray(cm.junction_rows, dtype=np.int64)
    corner_rotation = rotation[jr] + walk.corner_swept if jr.size else np.zeros(0)
    rot_all = np.concatenate([rotation, corner_rotation])
    violations = _violations(cm, row_ok, rate_ok, walk.corner_ok, rot_all, rotation_limit_deg)
    mean, mx, n_finite = _finite_mean_max(row_cost, walk.seq_cost)
    if n_finite < cm.n_k:
        violations.append(f"{cm.n_k - n_finite} rows have no state cost")
    return PathMetrics(
        work=work,
        mean_mm=mean,
        max_mm=mx,
        cost_mm=row_cost,
        row_valid=row_ok,
        rate_ok=rate_ok,
        corner_ok=walk.corner_ok,
        rotation_deg=rotation,
        corner_rotation_deg=corner_rotation,
        rotation_ok=_rotation_within(rot_all, rotation_limit_deg),
        violations=tuple(violations),
    )


def evaluate_path(costmap: CostMap, path, objective: str = "work", epsilon: float | None = None):
    """Value of ``objective`` for ``path`` (anything with ``dalpha_deg`` and ``corners``).

    ``epsilon`` defaults to ``default_epsilon(costmap)``. Validity is not part of the value; see
    ``path_metrics``.
    """
    check_objective(objective)
    m = path_metrics(costmap, path.dalpha_deg, path.corners, epsilon)
    return m.value(objective)


def best_turn(
    costmap: CostMap,
    junction: int,
    from_deg: float,
    exit_deg: float,
    objective: str = "work",
    epsilon: float | None = None,
) -> CornerTurn:
    """The corner turn from ``from_deg`` to ``exit_deg`` (next edge's frame) in the better sense.

    Valid beats invalid, then the lower cost of the sweep for ``objective`` (sum of positive
    variations plus ε·|angle| for ``work``, highest sample for ``max``), then the shorter turn.
    """
    check_objective(objective)
    eps = default_epsilon(costmap) if epsilon is None else float(epsilon)
    row = int(np.asarray(costmap.junction_rows)[junction])
    shift = float(np.asarray(costmap.corner_shift_deg)[junction])
    delta = wrap_deg(exit_deg + shift - from_deg)
    options = [delta] if abs(delta) <= PATH_CHECK_DEG else [delta, delta - 360.0 * np.sign(delta)]
    best, best_key = None, None
    for swept in options:
        c, ok, _ = _sweep_samples(costmap, junction, from_deg, swept)
        if objective == "work":
            score = float(np.nansum(np.maximum(np.diff(c), 0.0))) + eps * abs(swept)
        elif objective == "max":
            score = float(np.nanmax(c)) if np.isfinite(c).any() else np.inf
        else:
            score = 0.0
        key = (not bool(ok.all()), score, abs(swept))
        if best_key is None or key < best_key:
            best_key = key
            best = CornerTurn.turning(junction, row, from_deg, swept, exit_deg)
    return best
