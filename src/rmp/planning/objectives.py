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
from rmp.planning.path import CornerTurn
from rmp.planning.problem import OBJECTIVES, default_epsilon, edge_label
from rmp.rmpspace.costmap import CostMap

_TOL = 1e-6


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
    inside = (u >= -_TOL) & (u <= n_a - 1 + _TOL)
    u = np.clip(u, 0.0, n_a - 1)
    j0 = np.clip(np.floor(u + _TOL).astype(np.int64), 0, n_a - 1)
    fr = u - j0
    on = np.abs(fr) <= _TOL
    j1 = np.minimum(j0 + 1, n_a - 1)
    rows = np.arange(values.shape[0])
    c = np.where(on, values[rows, j0], (1 - fr) * values[rows, j0] + fr * values[rows, j1])
    ok = inside & valid[rows, j0] & (on | valid[rows, j1])
    return np.where(inside, c, np.nan), ok


def _sweep_samples(cm: CostMap, jj: int, a: float, swept: float):
    """Costs, validity and angles of the corner samples swept from ``a`` by ``swept`` degrees."""
    c_alpha = np.asarray(cm.corner_alpha_deg, dtype=float)
    n_c = c_alpha.shape[0]
    step = 360.0 / n_c
    cc = np.asarray(cm.corner_cost_mm, dtype=float)[jj]
    cv = np.asarray(cm.corner_valid, dtype=bool)[jj]
    ua = (a - c_alpha[0]) / step
    ub = ua + swept / step
    if abs(swept) <= _TOL * step:
        pos = np.array([ua])
    elif swept > 0:
        inner = np.arange(np.floor(ua + _TOL) + 1, np.ceil(ub - _TOL))
        pos = np.concatenate([[ua], inner, [ub]])
    else:
        inner = np.arange(np.ceil(ua - _TOL) - 1, np.floor(ub + _TOL), -1)
        pos = np.concatenate([[ua], inner, [ub]])
    q0f = np.floor(pos + _TOL)
    fr = pos - q0f
    q0 = q0f.astype(np.int64) % n_c
    q1 = (q0 + 1) % n_c
    on = np.abs(fr) <= _TOL
    c = np.where(on, cc[q0], (1 - fr) * cc[q0] + fr * cc[q1])
    ok = cv[q0] & (on | cv[q1])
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
    a = np.asarray(dalpha_deg, dtype=float)
    n_k = cm.n_k
    if a.shape != (n_k,):
        raise InputError(f"path needs one tool rotation per row ({n_k}), got shape {a.shape}")
    k = np.asarray(cm.k, dtype=float)
    jr = np.asarray(cm.junction_rows, dtype=np.int64)
    corners = tuple(corners)
    if len(corners) != jr.shape[0] or any(
        c.junction != n or c.row != jr[n] for n, c in enumerate(corners)
    ):
        raise InputError("path needs exactly one corner turn per junction, in order")
    cost = np.asarray(cm.cost_mm, dtype=float)
    valid = np.asarray(cm.valid, dtype=bool)
    row_cost, row_ok = interpolate_row(cost, valid, float(cm.dalpha_deg[0]), cm.dalpha_step_deg, a)
    mm = np.asarray(cm.mm_per_k, dtype=float)
    limit = rate_deg_per_mm * np.diff(k) * mm[1:]
    move = np.diff(a)
    shifts = np.asarray(cm.corner_shift_deg, dtype=float)
    increments = move.copy()
    corner_ok = np.ones(len(corners), dtype=bool)
    corner_rot_rel = np.zeros(len(corners))
    seq_cost, seq_len = [], []
    start = 0
    for n, turn in enumerate(corners):
        i = turn.row
        if start == 0:
            lead = 0.0
        else:
            prev = corners[n - 1]
            lead = np.hypot(k[start] - k[start - 1], a[start] - prev.exit_deg)
        seq_cost.append(row_cost[start : i + 1])
        seq_len.append(np.concatenate([[lead], np.hypot(np.diff(k[start : i + 1]), move[start:i])]))
        c, ok, ang = _sweep_samples(cm, n, turn.from_deg, turn.swept_deg)
        seq_cost.append(c)
        seq_len.append(np.concatenate([[0.0], np.abs(np.diff(ang))]))
        consistent = (
            abs(turn.from_deg - a[i]) <= _TOL
            and abs(turn.to_deg - turn.from_deg - turn.swept_deg) <= _TOL
            and abs(((turn.to_deg - shifts[n] - turn.exit_deg + 180.0) % 360.0) - 180.0) <= _TOL
        )
        corner_ok[n] = consistent and bool(ok.all())
        move[i] = a[i + 1] - turn.exit_deg
        increments[i] = turn.swept_deg + move[i]
        corner_rot_rel[n] = turn.swept_deg
        start = i + 1
    lead = 0.0 if start == 0 else np.hypot(k[start] - k[start - 1], move[start - 1])
    seq_cost.append(row_cost[start:])
    seq_len.append(np.concatenate([[lead], np.hypot(np.diff(k[start:]), move[start:])]))
    seq = np.concatenate(seq_cost)
    length = float(np.concatenate(seq_len).sum())
    rises = np.diff(seq)
    work = float(np.nansum(np.maximum(rises, 0.0))) + eps * length
    rate_ok = np.abs(move) <= limit + _TOL
    rotation = np.concatenate([[0.0], np.cumsum(increments)])
    corner_rotation = rotation[jr] + corner_rot_rel if jr.size else np.zeros(0)
    rot_all = np.concatenate([rotation, corner_rotation])
    rotation_ok = rotation_limit_deg is None or bool(
        np.all(np.abs(rot_all) <= rotation_limit_deg + _TOL)
    )
    violations = []
    for b0, b1 in _bands(np.flatnonzero(~row_ok)):
        violations.append(f"invalid states at {_band_text(cm, b0, b1)}")
    for b0, b1 in _bands(np.flatnonzero(~rate_ok)):
        violations.append(f"rotation rate above the limit at {_band_text(cm, b0, b1 + 1)}")
    for n in np.flatnonzero(~corner_ok):
        violations.append(
            f"invalid corner turn between {edge_label(cm, int(jr[n]))} "
            f"and {edge_label(cm, int(jr[n]) + 1)} (k {k[jr[n]]:g})"
        )
    if not rotation_ok:
        violations.append(
            f"accumulated tool rotation {np.abs(rot_all).max():.1f} deg exceeds "
            f"±{rotation_limit_deg:g} deg"
        )
    with np.errstate(invalid="ignore"):
        finite = row_cost[np.isfinite(row_cost)]
        mean = float(finite.mean()) if finite.size else float("nan")
        seq_f = seq[np.isfinite(seq)]
        mx = float(seq_f.max()) if seq_f.size else float("nan")
    if finite.size < n_k:
        violations.append(f"{n_k - finite.size} rows have no state cost")
    return PathMetrics(
        work=work,
        mean_mm=mean,
        max_mm=mx,
        cost_mm=row_cost,
        row_valid=row_ok,
        rate_ok=rate_ok,
        corner_ok=corner_ok,
        rotation_deg=rotation,
        corner_rotation_deg=corner_rotation,
        rotation_ok=rotation_ok,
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
    delta = (exit_deg + shift - from_deg + 180.0) % 360.0 - 180.0
    options = [delta] if abs(delta) <= _TOL else [delta, delta - 360.0 * np.sign(delta)]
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
            best = CornerTurn(junction, row, from_deg, from_deg + swept, exit_deg, swept)
    return best
