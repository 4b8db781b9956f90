"""Synthetic cost maps for testing and benchmarking the planners without a robot model.

``costmap_from_arrays`` wraps raw arrays into a ``CostMap`` with Algorithm 1's edge convention;
``synthetic_costmap`` builds a smooth landscape with drifting valleys, invalid blobs and corner
circles that agree with the rows they meet (the ending edge's landscape at the corner);
``two_edge_map`` and ``short_edge_map`` are the two shapes the planning tests use most;
``narrow_band_map`` confines the path to a narrow valid band after a corner;
``random_costmap`` is a small map of random costs for brute-force comparisons.

Benchmarks import this module with ``tests/`` on ``sys.path``.
"""

from __future__ import annotations

import numpy as np

from rmp.planning.angles import wrap_deg
from rmp.rmpspace.costmap import CostMap


def edges_of_rows(k: np.ndarray, l: float) -> np.ndarray:
    """0-based edge of each k, Algorithm 1: ``k ∈ ((m-1)l, ml]`` is edge m, k = 0 is edge 1."""
    k = np.asarray(k, dtype=float)
    return np.maximum(np.ceil(k / l - 1e-9) - 1, 0).astype(np.int64)


def corner_circle(dalpha_deg) -> np.ndarray:
    """The corner samples aligned with the δα columns, full circle in [-180, 180), unsorted.

    Sample ``n`` is ``dalpha_deg[0] + n · step`` wrapped; ``costmap_from_arrays`` expects corner
    arrays in this order and sorts them.
    """
    dalpha_deg = np.asarray(dalpha_deg, dtype=float)
    step = float(dalpha_deg[1] - dalpha_deg[0]) if dalpha_deg.size > 1 else 1.0
    n_c = int(round(360.0 / step))
    return wrap_deg(dalpha_deg[0] + step * np.arange(n_c))


def costmap_from_arrays(
    cost_mm,
    valid,
    k,
    dalpha_deg,
    edge,
    mm_per_k,
    corner_shift_deg=(),
    corner_cost_mm=None,
    corner_valid=None,
) -> CostMap:
    """A ``CostMap`` from arrays; corner arrays shape (n_j, n_c) in ``corner_circle`` order."""
    cost_mm = np.asarray(cost_mm, dtype=float)
    valid = np.asarray(valid, dtype=bool)
    k = np.asarray(k, dtype=float)
    dalpha_deg = np.asarray(dalpha_deg, dtype=float)
    edge = np.asarray(edge, dtype=np.int64)
    junction_rows = np.flatnonzero(edge[:-1] != edge[1:])
    corner_alpha = corner_circle(dalpha_deg)
    order = np.argsort(corner_alpha)
    n_c = corner_alpha.shape[0]
    n_j = junction_rows.shape[0]
    if corner_cost_mm is None:
        corner_cost_mm = np.zeros((n_j, n_c))
        corner_valid = np.ones((n_j, n_c), dtype=bool)
    corner_cost_mm = np.asarray(corner_cost_mm, dtype=float).reshape(n_j, n_c)
    corner_valid = np.asarray(corner_valid, dtype=bool).reshape(n_j, n_c)
    return CostMap(
        k=k,
        dalpha_deg=dalpha_deg,
        cost_mm=cost_mm,
        valid=valid,
        dx_mm=np.zeros(cost_mm.shape + (3,)),
        edge=edge,
        mm_per_k=np.broadcast_to(np.asarray(mm_per_k, dtype=float), k.shape).copy(),
        junction_rows=junction_rows,
        corner_shift_deg=np.asarray(corner_shift_deg, dtype=float).reshape(n_j),
        corner_alpha_deg=corner_alpha[order],
        corner_cost_mm=corner_cost_mm[:, order],
        corner_valid=corner_valid[:, order],
    )


def _landscape(rng, k, phi_deg, k_span):
    """Smooth cost over (k, physical angle φ): two drifting valleys on a 0.3-0.9 mm plateau."""
    phi = np.deg2rad(phi_deg)
    kk = np.asarray(k, dtype=float) / k_span
    c = np.full(np.broadcast(kk, phi).shape, 0.6)
    for _ in range(2):
        centre = rng.uniform(-np.pi, np.pi) + rng.uniform(-2, 2) * np.sin(
            2 * np.pi * (rng.uniform(0.5, 3) * kk + rng.uniform())
        )
        depth = rng.uniform(0.15, 0.3)
        c = c - depth * np.exp(2.0 * (np.cos(phi - centre) - 1.0))
    c = c + 0.05 * np.sin(3 * phi + 5 * kk) + 0.03 * np.cos(7 * np.pi * kk)
    return c


def synthetic_costmap(
    n_edges: int = 4,
    rows_per_edge: int = 100,
    n_alpha: int = 361,
    dalpha_min_deg: float = -180.0,
    dalpha_max_deg: float = 180.0,
    edge_length_mm: float = 86.0,
    shift_deg: float = 90.0,
    n_blobs: int = 6,
    seed: int = 0,
) -> CostMap:
    """A realistic-looking map: smooth valleys, invalid blobs, ``n_edges - 1`` corner turns.

    Shape (n_edges·rows_per_edge + 1, n_alpha); l = 100 path units per edge; the landscape of
    each edge is a function of the physical tool angle (δα plus the shifts before the edge), so
    costs are continuous through the corners; invalid regions are elliptic blobs in (k, φ) and
    keep the start and goal rows partly valid. Costs are finite everywhere (as for a pose that
    exists but breaks a limit).
    """
    rng = np.random.default_rng(seed + 1)
    l = 100.0
    k = np.linspace(0.0, l * n_edges, n_edges * rows_per_edge + 1)
    alpha = np.linspace(dalpha_min_deg, dalpha_max_deg, n_alpha)
    edge = edges_of_rows(k, l)
    shifts = np.full(n_edges - 1, float(shift_deg))
    cum = np.concatenate([[0.0], np.cumsum(shifts)])
    phi = alpha[None, :] + cum[edge][:, None]
    cost = _landscape(np.random.default_rng(seed), k[:, None], phi, l * n_edges)
    blobs = []
    for _ in range(n_blobs):
        blobs.append(
            (
                rng.uniform(0.05, 0.95) * l * n_edges,
                rng.uniform(-180, 180),
                rng.uniform(3, 12) * max(1.0, n_edges / 4),
                rng.uniform(10, 40),
            )
        )

    def invalid(kq, phiq):
        bad = np.zeros(np.broadcast(kq, phiq).shape, dtype=bool)
        for kc, pc, rk, rp in blobs:
            dp = wrap_deg(phiq - pc)
            bad |= ((kq - kc) / rk) ** 2 + (dp / rp) ** 2 < 1.0
        return bad

    valid = ~invalid(k[:, None], phi)
    valid[[0, -1]] |= ~valid[[0, -1]].any(axis=1, keepdims=True)  # never an empty end row
    jr = np.flatnonzero(edge[:-1] != edge[1:])
    theta = corner_circle(alpha)
    cphi = theta[None, :] + cum[edge[jr]][:, None]
    ccost = _landscape(np.random.default_rng(seed), k[jr][:, None], cphi, l * n_edges)
    cvalid = ~invalid(k[jr][:, None], cphi)
    return costmap_from_arrays(
        cost, valid, k, alpha, edge, edge_length_mm / l, shifts, ccost, cvalid
    )


def two_edge_map(seed: int, n_blobs: int = 3) -> CostMap:
    """Two edges of 50 rows (2 path units per row), 61 columns δα ∈ [-30, 30]° and one 90°
    corner at k = 100: small enough for many planner runs."""
    return synthetic_costmap(
        n_edges=2,
        rows_per_edge=50,
        n_alpha=61,
        dalpha_min_deg=-30.0,
        dalpha_max_deg=30.0,
        n_blobs=n_blobs,
        seed=seed,
    )


def narrow_band_map(seed: int = 0, width: int = 1, first: int = 30) -> CostMap:
    """``two_edge_map(seed, n_blobs=0)`` whose second edge is valid only in the ``width``
    columns from ``first`` on (δα = -30 + first ... degrees): after the corner the path must
    enter a band as narrow as one column and keep to it up to the goal."""
    cm = two_edge_map(seed, n_blobs=0)
    band = np.zeros(cm.n_alpha, dtype=bool)
    band[first : first + width] = True
    cm.valid[int(cm.junction_rows[0]) + 1 :, ~band] = False
    return cm


def short_edge_map(n_edges: int = 8) -> CostMap:
    """Edges of 18.8 mm at l = 100: 0.376° per row at 2 deg/mm (< the 1° column step) and corner
    shifts of -3.6°, off the δα grid (the polygonal pocket with 100 edges of radius 300 mm)."""
    return synthetic_costmap(
        n_edges=n_edges, rows_per_edge=100, edge_length_mm=18.8, shift_deg=-3.6, n_blobs=4, seed=5
    )


def random_costmap(seed, edges=(0, 0, 0, 1, 1), n_a=7, step=30.0, p_invalid=0.2, mm_per_k=None):
    """Small map of random costs and validity; a corner per edge change, random shifts.

    Shifts are multiples of ``step``; ``mm_per_k`` defaults to a random choice of ``step / 2``
    and ``step`` per row (with 2 deg/mm, rate windows of one or two columns).
    """
    rng = np.random.default_rng(seed)
    edge = np.asarray(edges)
    n_k = edge.shape[0]
    alpha = -step * (n_a // 2) + step * np.arange(n_a)
    cost = rng.uniform(0.1, 1.0, (n_k, n_a))
    valid = rng.uniform(size=(n_k, n_a)) > p_invalid
    n_j = int(np.count_nonzero(edge[:-1] != edge[1:]))
    n_c = corner_circle(alpha).shape[0]
    shifts = step * rng.integers(-6, 7, n_j)
    ccost = rng.uniform(0.1, 1.0, (n_j, n_c))
    cvalid = rng.uniform(size=(n_j, n_c)) > p_invalid / 2
    if mm_per_k is None:
        mm_per_k = rng.choice([step / 2.0, step], size=n_k)
    return costmap_from_arrays(
        cost, valid, np.arange(n_k, dtype=float), alpha, edge, mm_per_k, shifts, ccost, cvalid
    )
