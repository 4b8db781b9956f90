"""The product model ``T_W^p(k)`` of Algorithm 1 / Eq. 1 (paper section 4.1), on the tool-centre
path.

The path is n *segments*, each a polyline of knots (the tool-centre path of
:mod:`rmp.product.toolpath`: the selected edges offset by the tool radius, outside corners as
arcs, smooth chains of edges joined). Segment m covers ``k ∈ (K_m, K_{m+1}]`` (``k = 0`` belongs to
segment 0), so ``k = K_{m+1}`` is the segment's end, as Algorithm 1's ``k = m·l`` belongs to edge
m. Between two knots the position is linear in k, and the rotation has columns x (machining
direction), y = z × x, z (tool axis, into the machined face); x is interpolated between the knot
tangents (constant on a straight piece, so a straight segment is Algorithm 1's edge with its
constant ``R_q(q_m)``). A segment that is one straight edge has Algorithm 1's ``l`` path units;
segment boundaries lie on whole multiples of l. In code segments are 0-based.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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


def _straight_knots(S: np.ndarray, E: np.ndarray, R: np.ndarray, l: int):
    """Knots of n straight edges of ``l`` units each: (2n, 3) points, (2n,) k, (2n, 3, 3) R."""
    n = len(S)
    pts = np.stack([S, E], axis=1).reshape(2 * n, 3)
    k = (np.arange(2 * n) + 1) // 2 * l
    return pts, k.astype(float), np.repeat(R, 2, axis=0), np.repeat(np.arange(n), 2)


@dataclass(frozen=True, eq=False)
class ProductModel:
    """Algorithm 1 for n continuous segments, everything in the robot base frame (mm).

    Attributes
    ----------
    starts_mm, ends_mm : np.ndarray, shape (n, 3)
        First and last point of every segment; ``ends_mm[m] == starts_mm[m + 1]``.
    rotations : np.ndarray, shape (n, 3, 3)
        Frame at the start of every segment (``R_q(q_m)`` of a straight segment).
    edge_ids, labels : tuple of str
        Mesh edge id and job name of every segment (``'E12–E19'`` for a chain of edges).
    l : int
        Path units of a straight edge (the paper's l = 100).
    knots_mm : np.ndarray, shape (Q, 3), optional
        Knots of all segments in order (a junction point is the end knot of one segment and the
        start knot of the next). Default: every segment one straight piece of ``l`` units.
    knot_k : np.ndarray, shape (Q,)
        Path parameter of every knot (non-decreasing, strictly within a segment).
    knot_rotations : np.ndarray, shape (Q, 3, 3)
        Product frame at every knot (x the tangent there).
    knot_segment : np.ndarray of int, shape (Q,)
        Segment of every knot (0, 0, …, 1, 1, …).
    source_edges : tuple of tuple of int
        0-based selected edges each segment comes from.
    """

    starts_mm: np.ndarray
    ends_mm: np.ndarray
    rotations: np.ndarray
    edge_ids: tuple[str, ...] = ()
    l: int = 100
    labels: tuple[str, ...] = field(default=())
    knots_mm: np.ndarray | None = None
    knot_k: np.ndarray | None = None
    knot_rotations: np.ndarray | None = None
    knot_segment: np.ndarray | None = None
    source_edges: tuple[tuple[int, ...], ...] = ()

    def __post_init__(self) -> None:
        S = np.array(self.starts_mm, float)
        E = np.array(self.ends_mm, float)
        R = np.array(self.rotations, float)
        n = len(S)
        if n == 0 or S.shape != (n, 3) or E.shape != (n, 3) or R.shape != (n, 3, 3):
            raise ValueError("ProductModel needs starts (n, 3), ends (n, 3), rotations (n, 3, 3)")
        if not isinstance(self.l, int | np.integer) or self.l < 1:
            raise ValueError("l must be a positive whole number")
        if not np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-9):
            raise ValueError("rotations must be orthonormal")
        if self.knots_mm is None:
            if np.any(np.linalg.norm(E - S, axis=1) <= 0):
                raise ValueError("zero-length edge")
            P, K, KR, seg = _straight_knots(S, E, R, int(self.l))
        else:
            P = np.array(self.knots_mm, float)
            K = np.array(self.knot_k, float)
            KR = np.array(self.knot_rotations, float)
            seg = np.array(self.knot_segment, np.int64)
            self._check_knots(P, K, KR, seg, n)
        for a in (S, E, R, P, K, KR, seg):
            a.setflags(write=False)
        for name, a in (("starts_mm", S), ("ends_mm", E), ("rotations", R), ("knots_mm", P),
                        ("knot_k", K), ("knot_rotations", KR), ("knot_segment", seg)):  # fmt: skip
            object.__setattr__(self, name, a)
        object.__setattr__(self, "l", int(self.l))
        ids = tuple(self.edge_ids) or tuple(f"edge{i + 1}" for i in range(n))
        object.__setattr__(self, "edge_ids", ids)
        object.__setattr__(self, "labels", tuple(self.labels) or ids)
        object.__setattr__(
            self, "source_edges", tuple(self.source_edges) or tuple((i,) for i in range(n))
        )

    @staticmethod
    def _check_knots(P, K, KR, seg, n) -> None:
        q = len(P)
        if P.shape != (q, 3) or K.shape != (q,) or KR.shape != (q, 3, 3) or seg.shape != (q,):
            raise ValueError("knots need points (Q, 3), k (Q,), rotations (Q, 3, 3), segment (Q,)")
        if seg[0] != 0 or seg[-1] != n - 1 or np.any(np.diff(seg) < 0) or np.any(np.diff(seg) > 1):
            raise ValueError("knot segments must run 0 .. n-1 in order")
        same = seg[1:] == seg[:-1]
        dk = np.diff(K)
        if K[0] != 0 or np.any(dk[same] <= 0) or np.any(dk[~same] != 0):
            raise ValueError(
                "knot k must start at 0, rise within a segment and repeat at junctions"
            )
        if np.any(np.linalg.norm(np.diff(P, axis=0)[same], axis=1) <= 0):
            raise ValueError("zero-length piece")
        if not np.allclose(KR @ np.swapaxes(KR, 1, 2), np.eye(3), atol=1e-9):
            raise ValueError("knot rotations must be orthonormal")

    @property
    def n_edges(self) -> int:
        """Number of segments n (Algorithm 1's edges; a smooth chain counts once)."""
        return len(self.starts_mm)

    @property
    def k_max(self) -> int:
        """``k_max = k_goal`` (Eq. 14): ``n·l`` for straight edges."""
        return int(round(self.knot_k[-1]))

    @property
    def segment_k(self) -> np.ndarray:
        """Bounds ``K`` (n + 1,) of the segments: segment m is ``k ∈ (K_m, K_{m+1}]``."""
        first = np.searchsorted(self.knot_segment, np.arange(self.n_edges))
        return np.append(self.knot_k[first], self.knot_k[-1])

    @property
    def lengths_mm(self) -> np.ndarray:
        """Length of every segment along its knots, shape (n,)."""
        piece = np.linalg.norm(np.diff(self.knots_mm, axis=0), axis=1)
        same = self.knot_segment[1:] == self.knot_segment[:-1]
        return np.bincount(self.knot_segment[1:][same], piece[same], minlength=self.n_edges)

    @property
    def directions(self) -> np.ndarray:
        """Machining directions (x columns) at the segment starts, shape (n, 3)."""
        return self.rotations[:, :, 0]

    @property
    def tool_axes(self) -> np.ndarray:
        """Tool axes (z columns, into the face), shape (n, 3)."""
        return self.rotations[:, :, 2]

    @property
    def end_rotations(self) -> np.ndarray:
        """Frame at the end of every segment, shape (n, 3, 3)."""
        last = np.searchsorted(self.knot_segment, np.arange(self.n_edges), side="right") - 1
        return self.knot_rotations[last]

    def _check_k(self, k) -> np.ndarray:
        k = np.asarray(k, float)
        tol = 1e-9 * max(1, self.k_max)
        if np.any(~np.isfinite(k)) or np.any(k < -tol) or np.any(k > self.k_max + tol):
            raise ValueError(f"k outside [0, {self.k_max}]")
        return np.clip(k, 0.0, float(self.k_max))

    def edge_of(self, k) -> np.ndarray:
        """0-based segment of path parameter ``k`` (array-like, shape (...,)) -> int (...,).

        ``k ∈ (K_m, K_{m+1}]`` -> m; ``k = 0`` -> 0.
        """
        k = self._check_k(k)
        m = np.searchsorted(self.segment_k[1:], k, side="left")
        return np.clip(m, 0, self.n_edges - 1)

    def piece_of(self, k) -> np.ndarray:
        """Index p of the knot starting the piece of ``k`` (...,): ``k ∈ (k_p, k_{p+1}]``."""
        k = self._check_k(k)
        p = np.searchsorted(self.knot_k, k, side="left") - 1
        return np.clip(p, 0, len(self.knot_k) - 2)

    def mm_per_k(self, k) -> np.ndarray:
        """Path length per unit of k on the piece of ``k`` (...,), mm."""
        p = self.piece_of(k)
        P, K = self.knots_mm, self.knot_k
        return np.linalg.norm(P[p + 1] - P[p], axis=-1) / (K[p + 1] - K[p])

    def frames(self, k) -> np.ndarray:
        """``T_W^p(k)`` of Eq. 1: ``k`` array-like shape (...,) -> homogeneous (..., 4, 4), mm."""
        k = self._check_k(k)
        p = self.piece_of(k)
        k0, k1 = self.knot_k[p], self.knot_k[p + 1]
        t = (k - k0) / (k1 - k0)
        S, E = self.knots_mm[p], self.knots_mm[p + 1]
        R0, R1 = self.knot_rotations[p], self.knot_rotations[p + 1]
        T = np.zeros(k.shape + (4, 4))
        T[..., :3, :3] = R0
        turning = np.any(R0[..., :, 0] != R1[..., :, 0], axis=-1)
        if np.any(turning):  # x between the knot tangents (a smooth chain or an arc)
            tt = t[turning][..., None]
            x = (1 - tt) * R0[turning][..., :, 0] + tt * R1[turning][..., :, 0]
            T[turning, :3, :3] = edge_rotation(x, R0[turning][..., :, 2])
        T[..., :3, 3] = S + t[..., None] * (E - S)
        T[..., 3, 3] = 1.0
        return T
