"""The workpiece mesh: plain, validated triangle arrays and the few derived quantities rmp uses.

:class:`Mesh` holds merged vertices (n, 3), faces (m, 3) and unit face normals (m, 3); the edge
adjacency, watertightness, volume and the ray-parity point containment test are computed from
them with numpy alone and cached. :func:`merged_mesh` builds one from a triangle soup (the STL
reader's path): identical vertices (to :data:`MERGE_DIGITS` decimals) become one, numbered in
the order of their first occurrence.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from rmp.tolerances import (
    CONTAINS_DIRECTIONS,
    CONTAINS_EDGE_TOL,
    CONTAINS_MAX_PAIRS,
    MERGE_DIGITS,
    NORMAL_ZERO,
)


def face_normals_of(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit normals ``(v1 - v0) × (v2 - v1)`` of the faces (m, 3); zero where the cross product
    is below :data:`~rmp.tolerances.NORMAL_ZERO` (a degenerate face)."""
    tri = vertices[faces]
    vec = tri[:, 1:, :] - tri[:, :2, :]
    cross = np.cross(vec[:, 0], vec[:, 1])
    norm = np.sqrt(np.dot(cross * cross, [1.0, 1.0, 1.0]))
    valid = norm > NORMAL_ZERO
    norm[valid] **= -1
    unit = cross * norm.reshape((-1, 1))
    unit[~valid] = 0.0
    return unit


def merged_vertices(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points (p, 3) merged where equal after rounding to :data:`MERGE_DIGITS` decimals:
    ``(vertices (n, 3), inverse (p,))`` with ``vertices[inverse] ≈ points``; the vertices are the
    first of each group, in the order of first occurrence."""
    key = (points * 10**MERGE_DIGITS).round().astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return points[first[order]], rank[inverse.reshape(-1)]


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh (STL frame, mm).

    Attributes
    ----------
    vertices : np.ndarray, shape (n, 3)
    faces : np.ndarray, shape (m, 3), int
        Vertex indices, counter-clockwise seen from outside (the normal's side).
    face_normals : np.ndarray, shape (m, 3)
        Unit normals of the faces (:func:`face_normals_of`).
    source : str
        The file the mesh was read from ("" if none).
    """

    vertices: np.ndarray
    faces: np.ndarray
    face_normals: np.ndarray
    source: str = ""

    @classmethod
    def of(cls, mesh) -> Mesh:
        """``mesh`` itself, or the mesh of any object with ``vertices``, ``faces`` and
        ``face_normals`` (a ``trimesh.Trimesh``, say)."""
        if isinstance(mesh, cls):
            return mesh
        return cls(
            np.asarray(mesh.vertices, np.float64),
            np.asarray(mesh.faces, np.int64),
            np.asarray(mesh.face_normals, np.float64),
        )

    @classmethod
    def from_faces(cls, vertices, faces, source: str = "") -> Mesh:
        """The mesh of ``vertices (n, 3)`` and ``faces (m, 3)``, normals from the windings."""
        v = np.ascontiguousarray(vertices, dtype=np.float64)
        f = np.ascontiguousarray(faces, dtype=np.int64)
        return cls(v, f, face_normals_of(v, f), source)

    @cached_property
    def triangles(self) -> np.ndarray:
        """Vertex positions of every face, (m, 3, 3)."""
        return self.vertices[self.faces]

    @cached_property
    def triangles_center(self) -> np.ndarray:
        """Centroids of the faces, (m, 3)."""
        return self.triangles.mean(axis=1)

    @cached_property
    def bounds(self) -> np.ndarray:
        """Lower and upper corner of the axis-aligned box of the referenced vertices, (2, 3)."""
        used = self.vertices[np.unique(self.faces)]
        return np.array([used.min(axis=0), used.max(axis=0)])

    @property
    def extents(self) -> np.ndarray:
        """Size of the bounding box, (3,)."""
        return self.bounds[1] - self.bounds[0]

    @cached_property
    def edges(self) -> np.ndarray:
        """Directed edges (0, 1), (1, 2), (2, 0) of every face in face order, (3m, 2)."""
        return self.faces[:, [0, 1, 1, 2, 2, 0]].reshape((-1, 2))

    @cached_property
    def edges_face(self) -> np.ndarray:
        """The face of each directed edge, (3m,)."""
        return np.repeat(np.arange(len(self.faces)), 3)

    @cached_property
    def _unique_edges(self) -> tuple[np.ndarray, np.ndarray]:
        e = np.sort(self.edges, axis=1)
        key = e[:, 1] * max(len(self.vertices), 1) + e[:, 0]  # order (larger, smaller index)
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        return e[first], inverse.reshape(-1)

    @property
    def edges_unique(self) -> np.ndarray:
        """Undirected edges (smaller, larger vertex index), each once, (u, 2)."""
        return self._unique_edges[0]

    @property
    def edges_unique_inverse(self) -> np.ndarray:
        """Index into :attr:`edges_unique` of every directed edge, (3m,)."""
        return self._unique_edges[1]

    @cached_property
    def is_watertight(self) -> bool:
        """Every edge borders exactly two faces."""
        counts = np.bincount(self.edges_unique_inverse, minlength=len(self.edges_unique))
        return bool(len(self.faces) > 0 and np.all(counts == 2))

    @cached_property
    def volume(self) -> float:
        """Signed enclosed volume (mm³; positive when the normals point out), divergence
        theorem: Σ v0 · (v1 × v2) / 6 over the faces."""
        t = self.triangles
        return float(np.einsum("ij,ij->", t[:, 0], np.cross(t[:, 1], t[:, 2])) / 6.0)

    def contains(self, points) -> np.ndarray:
        """Which ``points (p, 3)`` lie inside the closed mesh, (p,) bool (ray parity).

        A ray is cast both ways along a fixed direction; a point is inside when both counts of
        crossed faces are odd. Where a ray grazes an edge, vertex or face plane (within
        :data:`~rmp.tolerances.CONTAINS_EDGE_TOL`) or the two counts disagree, the next of
        :data:`~rmp.tolerances.CONTAINS_DIRECTIONS` decides. Points on the surface: undefined.
        """
        p = np.asarray(points, dtype=np.float64).reshape((-1, 3))
        lo, hi = self.bounds
        out = np.zeros(len(p), bool)
        todo = np.flatnonzero(np.all((p >= lo) & (p <= hi), axis=1))
        for direction in CONTAINS_DIRECTIONS:
            if todo.size == 0:
                break
            forward, backward, clear = self._crossings(p[todo], np.asarray(direction, float))
            odd_f, odd_b = forward % 2 == 1, backward % 2 == 1
            out[todo] = odd_f & odd_b  # the last direction's answer stands if none is clear
            decided = clear & ((odd_f == odd_b) | (forward == 0) | (backward == 0))
            todo = todo[~decided]
        return out

    def _crossings(self, p: np.ndarray, d: np.ndarray):
        """Faces crossed by the rays ``p + t·d`` for t > 0 and t < 0 (Möller–Trumbore), (p,)
        each, and whether no ray came within the tolerance of an edge or ran in a face plane."""
        t0 = self.triangles[:, 0]
        e1 = self.triangles[:, 1] - t0
        e2 = self.triangles[:, 2] - t0
        pvec = np.cross(d, e2)  # (m, 3)
        det = np.einsum("ij,ij->i", e1, pvec)
        scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
        flat = np.abs(det) <= CONTAINS_EDGE_TOL * scale  # ray parallel to the face plane
        inv = np.where(flat, 0.0, 1.0 / np.where(flat, 1.0, det))
        forward = np.zeros(len(p), np.int64)
        backward = np.zeros(len(p), np.int64)
        clear = np.ones(len(p), bool)
        step = max(1, CONTAINS_MAX_PAIRS // max(len(t0), 1))
        eps = CONTAINS_EDGE_TOL
        for s in range(0, len(p), step):
            tvec = p[s : s + step, None, :] - t0[None]  # (c, m, 3)
            u = np.einsum("cmk,mk->cm", tvec, pvec) * inv
            qvec = np.cross(tvec, e1[None])
            v = (qvec @ d) * inv
            t = np.einsum("cmk,mk->cm", qvec, e2) * inv
            w = 1.0 - u - v
            inside = (u > eps) & (v > eps) & (w > eps) & ~flat
            near = (u > -eps) & (v > -eps) & (w > -eps) & ~inside
            length = np.linalg.norm(e1, axis=1) + np.linalg.norm(e2, axis=1)
            on_plane = inside & (np.abs(t) <= eps * length)
            forward[s : s + step] = np.count_nonzero(inside & (t > 0), axis=1)
            backward[s : s + step] = np.count_nonzero(inside & (t < 0), axis=1)
            clear[s : s + step] = ~np.any(near | on_plane, axis=1)
        return forward, backward, clear
