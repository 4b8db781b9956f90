"""The product model ``T_W^p(k)`` of Algorithm 1 / Eq. 1 (paper section 4.1).

n selected edges, edge m (1-based) from ``V_S_m`` to ``V_E_m``, each parameterised by ``l``
path units: ``k ∈ [0, l]`` on edge 1 and ``k ∈ ((m−1)·l, m·l]`` on edge m, so ``k = m·l``
belongs to edge m (its end) and ``k_max = n·l``. On edge m the position is
``V_S_m + ((k − (m−1)·l)/l)·(V_E_m − V_S_m)`` — Algorithm 1 writes ``k/l`` with k counted
from the edge's own start — and the rotation is constant: columns x (machining direction),
y = z × x, z (tool axis, into the machined face). The paper builds that rotation from a
quaternion ``q_m``; rmp stores the matrix ``R_q(q_m)`` directly. In code edges are 0-based:
edge m is index m−1.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover - types only
    from rmp.product.selection import SelectedEdge


def edge_rotation(direction, tool_axis) -> np.ndarray:
    """Algorithm 1's ``R_q(q_m)``: columns x = direction, y = z × x, z = tool axis.

    ``direction``, ``tool_axis`` : array-like, shape (..., 3) -> shape (..., 3, 3). The tool axis
    is made exactly orthogonal to the direction (Gram–Schmidt).
    """
    x = np.asarray(direction, float)
    x = x / np.linalg.norm(x, axis=-1, keepdims=True)
    z = np.asarray(tool_axis, float)
    z = z - np.sum(z * x, axis=-1, keepdims=True) * x
    z = z / np.linalg.norm(z, axis=-1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-1)


@dataclass(frozen=True, eq=False)
class ProductModel:
    """Algorithm 1 for n continuous edges, everything in the robot base frame (mm).

    Attributes
    ----------
    starts_mm, ends_mm : np.ndarray, shape (n, 3)
        ``V_S_m`` and ``V_E_m``; ``ends_mm[m] == starts_mm[m + 1]`` (continuous path).
    rotations : np.ndarray, shape (n, 3, 3)
        ``R_q(q_m)``, columns x (machining direction), y = z × x, z (tool axis, into the face).
    edge_ids : tuple of str
        Mesh edge id of each selected edge (``rmp edges``).
    l : int
        Path units per edge (the paper's l = 100).
    labels : tuple of str
        The job's name of each selected edge (e.g. ``AB``).
    """

    starts_mm: np.ndarray
    ends_mm: np.ndarray
    rotations: np.ndarray
    edge_ids: tuple[str, ...] = ()
    l: int = 100
    labels: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        S = np.array(self.starts_mm, float)
        E = np.array(self.ends_mm, float)
        R = np.array(self.rotations, float)
        n = len(S)
        if n == 0 or S.shape != (n, 3) or E.shape != (n, 3) or R.shape != (n, 3, 3):
            raise ValueError("ProductModel needs starts (n, 3), ends (n, 3), rotations (n, 3, 3)")
        if not isinstance(self.l, int | np.integer) or self.l < 1:
            raise ValueError("l must be a positive whole number")
        if np.any(np.linalg.norm(E - S, axis=1) <= 0):
            raise ValueError("zero-length edge")
        if not np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-9):
            raise ValueError("rotations must be orthonormal")
        for a in (S, E, R):
            a.setflags(write=False)
        object.__setattr__(self, "starts_mm", S)
        object.__setattr__(self, "ends_mm", E)
        object.__setattr__(self, "rotations", R)
        object.__setattr__(self, "l", int(self.l))
        ids = tuple(self.edge_ids) or tuple(f"edge{i + 1}" for i in range(n))
        object.__setattr__(self, "edge_ids", ids)
        object.__setattr__(self, "labels", tuple(self.labels) or ids)

    @property
    def n_edges(self) -> int:
        return len(self.starts_mm)

    @property
    def k_max(self) -> int:
        """``k_max = k_goal = n·l`` (Eq. 14)."""
        return self.n_edges * self.l

    @property
    def lengths_mm(self) -> np.ndarray:
        """Edge lengths, shape (n,)."""
        return np.linalg.norm(self.ends_mm - self.starts_mm, axis=1)

    @property
    def directions(self) -> np.ndarray:
        """Machining directions (x columns), shape (n, 3)."""
        return self.rotations[:, :, 0]

    @property
    def tool_axes(self) -> np.ndarray:
        """Tool axes (z columns, into the face), shape (n, 3)."""
        return self.rotations[:, :, 2]

    def _check_k(self, k) -> np.ndarray:
        k = np.asarray(k, float)
        tol = 1e-9 * max(1, self.k_max)
        if np.any(~np.isfinite(k)) or np.any(k < -tol) or np.any(k > self.k_max + tol):
            raise ValueError(f"k outside [0, {self.k_max}]")
        return np.clip(k, 0.0, float(self.k_max))

    def edge_of(self, k) -> np.ndarray:
        """0-based edge index of path parameter ``k`` (array-like, shape (...,)) -> int (...,).

        ``k ∈ ((m−1)·l, m·l]`` -> m−1; ``k = 0`` -> 0.
        """
        k = self._check_k(k)
        m = np.ceil(k / self.l).astype(int) - 1
        return np.clip(m, 0, self.n_edges - 1)

    def frames(self, k) -> np.ndarray:
        """``T_W^p(k)`` of Eq. 1: ``k`` array-like shape (...,) -> homogeneous (..., 4, 4), mm."""
        k = self._check_k(k)
        m = self.edge_of(k)
        t = (k - m * self.l) / self.l
        S, E = self.starts_mm[m], self.ends_mm[m]
        T = np.zeros(k.shape + (4, 4))
        T[..., :3, :3] = self.rotations[m]
        T[..., :3, 3] = S + t[..., None] * (E - S)
        T[..., 3, 3] = 1.0
        return T


def build_product_model(
    selected: Sequence[SelectedEdge], T_base_part: np.ndarray, l: int = 100
) -> ProductModel:
    """Algorithm 1 from selected edges (STL frame, :class:`~rmp.product.SelectedEdge`) placed in
    the robot base by ``T_base_part`` (4, 4): positions, directions and tool axes transformed."""
    T = np.asarray(T_base_part, float)
    R, t = T[:3, :3], T[:3, 3]
    S = np.array([s.start for s in selected]) @ R.T + t
    E = np.array([s.end for s in selected]) @ R.T + t
    E[:-1] = S[1:]  # keep junctions exact after the transform
    axes = np.array([s.tool_axis for s in selected]) @ R.T
    return ProductModel(
        S,
        E,
        edge_rotation(E - S, axes),
        edge_ids=tuple(s.edge_id for s in selected),
        l=l,
        labels=tuple(s.label for s in selected),
    )
