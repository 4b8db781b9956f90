"""The deviation cost map over the RMP space (k, δα), Eq. 8-11 on a grid, with validity layers."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class CostMap:
    """State cost and validity of the RMP space sampled on a regular grid.

    Row ``i`` is the path parameter ``k[i]`` (path units, Algorithm 1), column ``j`` the tool
    rotation ``dalpha_deg[j]`` in the product frame of edge ``edge[i]``. Row ``k = m·l`` belongs to
    edge ``m`` (1-based, Algorithm 1). Between a junction row ``i`` and row ``i + 1`` lies a corner:
    the tool turns in place about its own axis. A tool rotation ``b`` in the frame of the next edge
    is the rotation ``b + corner_shift_deg[j]`` in the frame of the edge that ends there.

    Attributes
    ----------
    k : ndarray, shape (n_k,)
        Path parameter of each row, ``0 .. k_max`` in steps of ``dk``.
    dalpha_deg : ndarray, shape (n_a,)
        Tool rotation of each column, degrees, ascending.
    cost_mm : ndarray, shape (n_k, n_a)
        Euclidean TCP deviation, Eq. 10, in mm.
    valid : ndarray of bool, shape (n_k, n_a)
        All validity layers combined.
    dx_mm : ndarray, shape (n_k, n_a, 3)
        TCP deviation vector in the robot base frame, Eq. 9.
    edge : ndarray of int, shape (n_k,)
        0-based edge index of each row.
    mm_per_k : ndarray, shape (n_k,)
        Path length in mm of one path unit on the edge of each row.
    junction_rows : ndarray of int, shape (n_j,)
        Rows ``i`` with ``edge[i] != edge[i + 1]``.
    corner_shift_deg : ndarray, shape (n_j,)
        Rotation about the tool axis from the frame of the ending edge to the next edge's frame.
    corner_alpha_deg : ndarray, shape (n_c,)
        Tool rotations at which the corner turns are sampled (a full circle, frame of the ending
        edge, same step as ``dalpha_deg``).
    corner_cost_mm, corner_valid : ndarray, shape (n_j, n_c)
        State cost and validity of the in-place turn at each corner.
    layers : dict of str to ndarray of bool, shape (n_k, n_a)
        The individual validity layers (``reachable``, ``joint_limits``, ``wrist``, ...).
    status : int
        The KUKA Status (arm configuration) the map was computed for.
    collision_pair : ndarray of int, shape (n_k, n_a), optional
        The first colliding pair of every state (-1: none); ``collision_labels[pair]`` names it
        (``'spindle body vs fixture 'clamp_2''``). None when no collision layer was computed.
    corner_collision_pair : ndarray of int, shape (n_j, n_c), optional
        The same for the corner turns.
    turn_deg_per_k : ndarray, shape (n_k,), optional
        Signed turn (the sense of ``corner_shift_deg``) of the product frame about the tool
        axis per path unit from row ``i - 1`` to row
        ``i`` (0 on straight pieces; on an arc or a smooth chain of the tool-centre path the
        frame turns with the tangent). A row step may change δα by this much more than the
        rate limit allows, so the tool can hold its orientation through a tight arc.
    """

    k: np.ndarray
    dalpha_deg: np.ndarray
    cost_mm: np.ndarray
    valid: np.ndarray
    dx_mm: np.ndarray
    edge: np.ndarray
    mm_per_k: np.ndarray
    junction_rows: np.ndarray
    corner_shift_deg: np.ndarray
    corner_alpha_deg: np.ndarray
    corner_cost_mm: np.ndarray
    corner_valid: np.ndarray
    layers: dict[str, np.ndarray] = field(default_factory=dict)
    status: int = 2
    collision_pair: np.ndarray | None = None
    corner_collision_pair: np.ndarray | None = None
    collision_labels: tuple[str, ...] = ()

    def collision_label(self, pair: int) -> str:
        """The name of a colliding pair of :attr:`collision_pair`."""
        return self.collision_labels[int(pair)]

    turn_deg_per_k: np.ndarray | None = None

    def rate_limit_deg(self, rate_deg_per_mm: float) -> np.ndarray:
        """Largest ``|Δδα|`` of every row step (n_k - 1,): ``rate · Δk · mm_per_k`` plus the
        frame's turn ``Δk · turn_deg_per_k`` (row ``i + 1``'s piece)."""
        dk = np.diff(np.asarray(self.k, dtype=float))
        limit = rate_deg_per_mm * dk * np.asarray(self.mm_per_k, dtype=float)[1:]
        if self.turn_deg_per_k is not None:
            limit = limit + dk * np.abs(np.asarray(self.turn_deg_per_k, dtype=float))[1:]
        return limit

    def frame_turn_deg(self) -> np.ndarray:
        """Turn of the product frame from row 0 to every row (n_k,), degrees: the corner shifts
        of the junctions passed plus the turns along arcs and smooth chains."""
        jr = np.asarray(self.junction_rows, dtype=np.int64)
        before = np.searchsorted(jr, np.arange(self.n_k), side="left")
        corners = np.concatenate([[0.0], np.cumsum(np.asarray(self.corner_shift_deg, float))])
        total = corners[before]
        if self.turn_deg_per_k is not None:
            dk = np.diff(np.asarray(self.k, dtype=float))
            along = np.asarray(self.turn_deg_per_k, dtype=float)[1:] * dk
            total = total + np.concatenate([[0.0], np.cumsum(along)])
        return total

    def rate_per_k(self, rate_deg_per_mm: float) -> np.ndarray:
        """``rate_limit_deg / Δk`` (n_k - 1,): the limit per path unit of every row step."""
        r = rate_deg_per_mm * np.asarray(self.mm_per_k, dtype=float)[1:]
        if self.turn_deg_per_k is not None:
            r = r + np.abs(np.asarray(self.turn_deg_per_k, dtype=float))[1:]
        return r

    @property
    def n_k(self) -> int:
        return int(self.k.shape[0])

    @property
    def n_alpha(self) -> int:
        return int(self.dalpha_deg.shape[0])

    @property
    def dk(self) -> float:
        return float(self.k[1] - self.k[0]) if self.n_k > 1 else 1.0

    @property
    def dalpha_step_deg(self) -> float:
        return float(self.dalpha_deg[1] - self.dalpha_deg[0]) if self.n_alpha > 1 else 1.0
