"""The baselines without optimisation.

``baseline_path``: δα = 0 on every edge (the paper's product convention). At each corner the tool
turns with the product frame, by the corner's shift, in the valid and cheaper sense. It never
raises for an invalid path: ``valid`` and ``violations`` say where it fails, so it can be reported
beside every plan.

``constant_orientation_path``: the program a robot programmer writes by hand, one tool orientation
kept constant in the workpiece frame over the whole contour (``docs/method.md``): the physical
angle about the tool axis ``φ = δα + S_m`` (``S_m`` the sum of the corner shifts before edge m)
is the same on every row, so δα = φ - S_m on edge m and every corner turn sweeps 0°. Among the
start columns φ = δα_j of the map, the executable one closest to δα = 0 (then the lower one).
"""

from __future__ import annotations

import numpy as np

from rmp.planning.corner_interpolation import on_corner_circle
from rmp.planning.objectives import best_turn
from rmp.planning.path import CornerTurn
from rmp.planning.prefix_sums import prefix_sum
from rmp.rmpspace.costmap import CostMap
from rmp.tolerances import GRID_SNAP


def baseline_path(
    costmap: CostMap, objective: str = "work", epsilon: float | None = None, dalpha_deg: float = 0.0
):
    """Rows (n_k,) at ``dalpha_deg`` and one corner turn per junction, shape-compatible with
    ``path_metrics``; returns ``(dalpha (n_k,), corners)``."""
    a = np.full(costmap.n_k, float(dalpha_deg))
    corners = tuple(
        best_turn(costmap, n, float(dalpha_deg), float(dalpha_deg), objective, epsilon)
        for n in range(np.asarray(costmap.junction_rows).shape[0])
    )
    return a, corners


def _constant_rows(cm: CostMap, phi: np.ndarray) -> np.ndarray:
    """δα = φ - S_m of every row for every candidate φ (n_c,), the representative mod 360° in
    ``[δα_min, δα_min + 360)``; shape (n_c, n_k)."""
    alpha0 = float(cm.dalpha_deg[0])
    edge_of_row = np.searchsorted(np.asarray(cm.junction_rows), np.arange(cm.n_k), side="left")
    if cm.turn_deg_per_k is not None:
        return _constant_rows_turning(cm, phi, edge_of_row)
    shift = prefix_sum(np.asarray(cm.corner_shift_deg, dtype=float))[edge_of_row]
    a = phi[:, None] - shift[None, :]
    return (
        alpha0
        + np.mod(a - alpha0 + GRID_SNAP * cm.dalpha_step_deg, 360.0)
        - (GRID_SNAP * cm.dalpha_step_deg)
    )


def _constant_rows_turning(cm: CostMap, phi: np.ndarray, edge_of_row: np.ndarray) -> np.ndarray:
    """As :func:`_constant_rows` when the frame also turns along arcs and smooth chains
    (``CostMap.frame_turn_deg``): δα is continuous within a segment (its rotations cannot wrap
    there), the representative mod 360° chosen per segment so its lowest row is in
    ``[δα_min, δα_min + 360)``; a segment that then leaves the range is not executable."""
    alpha0 = float(cm.dalpha_deg[0])
    a = phi[:, None] - cm.frame_turn_deg()[None, :]  # (n_c, n_k)
    n_seg = int(edge_of_row[-1]) + 1
    low = np.full((a.shape[0], n_seg), np.inf)
    np.minimum.at(low.T, edge_of_row, a.T)
    snap = GRID_SNAP * cm.dalpha_step_deg
    off = 360.0 * np.ceil((alpha0 - snap - low) / 360.0)  # (n_c, n_seg)
    return a + off[:, edge_of_row]


def _constant_ok(cm: CostMap, a: np.ndarray) -> np.ndarray:
    """Every row valid (off the grid: both neighbouring columns) and every zero turn valid on
    its corner circle, per candidate; ``a`` (n_c, n_k) → (n_c,)."""
    n_a = cm.n_alpha
    valid = np.asarray(cm.valid, dtype=bool)
    u = (a - float(cm.dalpha_deg[0])) / cm.dalpha_step_deg
    inside = (u >= -GRID_SNAP) & (u <= n_a - 1 + GRID_SNAP)
    j0 = np.clip(np.floor(u + GRID_SNAP).astype(np.int64), 0, n_a - 1)
    on = np.abs(u - j0) <= GRID_SNAP
    j1 = np.minimum(j0 + 1, n_a - 1)
    rows = np.arange(cm.n_k)[None, :]
    ok = (inside & valid[rows, j0] & (on | valid[rows, j1])).all(axis=1)
    jr = np.asarray(cm.junction_rows, dtype=np.int64)
    if jr.size:
        circle = np.asarray(cm.corner_alpha_deg, dtype=float)
        c_step = 360.0 / circle.shape[0]
        cc, cv = np.asarray(cm.corner_cost_mm, float), np.asarray(cm.corner_valid, bool)
        for n, row in enumerate(jr):
            pos = np.mod((a[:, row] - circle[0]) / c_step, circle.shape[0])
            ok &= on_corner_circle(cc[n], cv[n], pos, GRID_SNAP)[1]
    return ok


#: Candidate orientations tested at once by ``_first_executable`` (in the order of preference).
CANDIDATES_PER_CHUNK = 16


def _first_executable(cm: CostMap, phi: np.ndarray, order: np.ndarray):
    """The first candidate of ``order`` whose constant orientation is executable and its rows
    (n_k,), or None: candidates are independent, so they are tested a chunk at a time in
    ``order`` and the search stops at the first chunk that has one."""
    for s in range(0, order.shape[0], CANDIDATES_PER_CHUNK):
        chunk = order[s : s + CANDIDATES_PER_CHUNK]
        a = _constant_rows(cm, phi[chunk])
        ok = np.flatnonzero(_constant_ok(cm, a))
        if ok.size:
            return int(chunk[ok[0]]), a[ok[0]]
    return None


def constant_orientation_path(costmap: CostMap):
    """The constant-orientation baseline: ``(φ, dalpha (n_k,), corners)``, or None when no
    start column gives an executable constant orientation (rows and zero turns valid)."""
    cm = costmap
    phi = np.asarray(cm.dalpha_deg, dtype=float)
    order = np.lexsort((np.arange(phi.shape[0]), np.abs(phi)))
    found = _first_executable(cm, phi, order)
    if found is None:
        return None
    c, rows = found
    # the exit of a corner, in the next segment's frame: row + 1 less the frame's turn into it
    turn = np.zeros(cm.n_k) if cm.turn_deg_per_k is None else np.asarray(cm.turn_deg_per_k)
    into = np.concatenate([[0.0], turn[1:] * np.diff(np.asarray(cm.k, dtype=float))])
    corners = tuple(
        CornerTurn(
            junction=n,
            row=int(row),
            from_deg=float(rows[row]),
            to_deg=float(rows[row]),
            exit_deg=float(rows[row + 1] + into[row + 1]),
            swept_deg=0.0,
        )
        for n, row in enumerate(np.asarray(cm.junction_rows, dtype=np.int64))
    )
    return float(phi[c]), rows, corners
