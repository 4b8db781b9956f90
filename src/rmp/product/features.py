"""Feature (sharp) edges of a workpiece mesh, merged into straight edges with stable ids.

A mesh edge is a *feature segment* when its two adjacent face normals differ by more than the
feature angle (default 30°), or when it has one adjacent face (boundary) or more than two
(non-manifold). CAD exporters split one straight model edge into several triangle edges, so
consecutive feature segments are merged into one straight edge where exactly two of them meet
at a vertex, they are collinear (within :data:`COLLINEAR_TOL_DEG`, measured against the first
segment of the merged edge, so a finely tessellated curve is not merged into a chord) and they
border the same faces (normals within :data:`NORMAL_TOL_DEG`).

Stable ids: each merged edge is written with its lexicographically smaller endpoint first
(coordinates rounded to 0.001 mm), the edges are sorted by (start, end) of those rounded
coordinates and numbered ``E1 … En``. The ids depend only on the geometry, not on the vertex or
triangle order of the file — re-exporting the same part gives the same ids (for the same
feature angle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rmp.product.mesh import Mesh

#: default threshold between adjacent face normals for a sharp edge
DEFAULT_FEATURE_ANGLE_DEG = 30.0
#: segments whose directions differ by less than this are merged
COLLINEAR_TOL_DEG = 0.05
#: face normals that differ by less than this count as the same face plane
NORMAL_TOL_DEG = 0.5
#: rounding of coordinates for the id order, mm
ID_DECIMALS = 3


@dataclass(frozen=True, eq=False)
class FeatureEdge:
    """One straight feature edge of the mesh (coordinates of the STL, mm).

    Attributes
    ----------
    id : str
        ``E1 … En`` in the order described in the module docstring.
    start, end : np.ndarray, shape (3,)
        Endpoints; ``start`` is the lexicographically smaller one.
    normals : np.ndarray, shape (k, 3)
        Outward unit normals of the adjacent faces (k = 2; 1 on a boundary, more if
        non-manifold), the most upward-facing first.
    kind : str
        ``convex``, ``concave``, ``boundary`` or ``non-manifold``.
    faces : tuple of int
        Indices of all mesh triangles along the edge (both sides).
    """

    id: str
    start: np.ndarray
    end: np.ndarray
    normals: np.ndarray
    kind: str
    faces: tuple[int, ...] = field(default=(), repr=False)

    @property
    def length_mm(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    @property
    def direction(self) -> np.ndarray:
        """Unit vector start -> end, shape (3,)."""
        d = self.end - self.start
        return d / np.linalg.norm(d)

    @property
    def dihedral_deg(self) -> float | None:
        """Angle between the two face normals (None unless exactly two faces)."""
        if len(self.normals) != 2:
            return None
        return float(np.degrees(np.arccos(np.clip(self.normals[0] @ self.normals[1], -1, 1))))


def _sort_normals(n: np.ndarray) -> np.ndarray:
    r = np.round(n, 6) + 0.0
    order = np.lexsort((-r[:, 0], -r[:, 1], -r[:, 2]))
    return n[order]


def _same_normals(a: np.ndarray, b: np.ndarray, cos_tol: float) -> bool:
    if len(a) != len(b):
        return False
    d = a @ b.T  # (ka, kb)
    return bool(np.all(d.max(axis=1) > cos_tol) and np.all(d.max(axis=0) > cos_tol))


def _segments(mesh: Mesh, angle_deg: float):
    """Feature segments: (vertex pairs (s, 2), face lists, kinds)."""
    edges_face = mesh.edges_face  # (3F,) face of each directed edge
    inverse = mesh.edges_unique_inverse  # (3F,) unique-edge index
    unique = mesh.edges_unique  # (U, 2)
    counts = np.bincount(inverse, minlength=len(unique))
    order = np.argsort(inverse, kind="stable")
    faces_sorted = edges_face[order]
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    normals = mesh.face_normals
    idx2 = np.flatnonzero(counts == 2)
    sharp = np.zeros(len(unique), bool)
    if len(idx2):
        f1 = faces_sorted[starts[idx2]]
        f2 = faces_sorted[starts[idx2] + 1]
        cosang = np.einsum("ij,ij->i", normals[f1], normals[f2])
        sharp[idx2] = cosang < np.cos(np.radians(angle_deg))
    feature = sharp | (counts != 2)
    seg_idx = np.flatnonzero(feature)
    seg = unique[seg_idx]
    faces = [faces_sorted[a : a + c] for a, c in zip(starts[seg_idx], counts[seg_idx], strict=True)]
    c = counts[seg_idx]
    kinds = np.where(c == 1, "boundary", "non-manifold").astype(object)
    two = np.flatnonzero(c == 2)
    if two.size:  # the other face's centroid below the first face's plane: convex
        f0, f1 = faces_sorted[starts[seg_idx[two]]], faces_sorted[starts[seg_idx[two]] + 1]
        rel = mesh.triangles_center[f1] - mesh.vertices[seg[two, 0]]
        below = _dots(rel, normals[f0])
        kinds[two] = np.where(below < 0, "convex", "concave")
    return seg, faces, kinds.tolist()


def _dots(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a[i] @ b[i]`` of vectors (n, 3) → (n,), computed as each product alone is (a stack of
    vector products: the same bits)."""
    return (a[:, None, :] @ b[:, :, None])[:, 0, 0]


def _length(v: np.ndarray) -> float:
    """``np.linalg.norm(v)`` of a vector (3,): the root of ``v · v``, as it computes it."""
    return math.sqrt(v.dot(v))


def _sorted_normals(fn: np.ndarray, seg_faces) -> list[np.ndarray]:
    """The normals of every segment's faces, sorted as :func:`_sort_normals` sorts them (the
    segments of two faces at once)."""
    out: list = [None] * len(seg_faces)
    two = [i for i, f in enumerate(seg_faces) if len(f) == 2]
    for i in set(range(len(seg_faces))) - set(two):
        out[i] = _sort_normals(fn[np.asarray(seg_faces[i])])
    if two:
        n = fn[np.array([seg_faces[i] for i in two])]  # (s, 2, 3)
        key = -(np.round(n, 6) + 0.0)  # lexsort keys: z first, then y, then x
        a, b = key[:, 0], key[:, 1]
        swap = b[:, 0] < a[:, 0]
        for j in (1, 2):  # decided by the last key where they differ
            swap = (b[:, j] < a[:, j]) | ((b[:, j] == a[:, j]) & swap)
        n[swap] = n[swap][:, ::-1]
        for i, m in zip(two, n, strict=True):
            out[i] = m
    return out


def _interior_vertices(verts, seg, kinds, seg_normals, incident, cos_col, cos_nrm) -> dict:
    """Whether each vertex joins exactly two segments of one kind, collinear and bordering
    the same faces (merged into one edge there)."""
    interior = dict.fromkeys(incident, False)
    pairs = [(v, ss) for v, ss in incident.items() if len(ss) == 2 and kinds[ss[0]] == kinds[ss[1]]]
    if not pairs:
        return interior
    v = np.array([p[0] for p in pairs])
    s = np.array([p[1] for p in pairs])  # (P, 2)
    ends = seg[s]  # (P, 2, 2)
    far = np.where(ends[..., 0] == v[:, None], ends[..., 1], ends[..., 0])
    u0, u1 = verts[far[:, 0]] - verts[v], verts[far[:, 1]] - verts[v]
    c = _dots(u0, u1) / (np.sqrt(_dots(u0, u0)) * np.sqrt(_dots(u1, u1)))
    straight = np.flatnonzero(c < -cos_col)
    two = [i for i in straight if len(seg_normals[s[i, 0]]) == len(seg_normals[s[i, 1]]) == 2]
    for i in set(straight.tolist()) - set(two):
        interior[int(v[i])] = _same_normals(seg_normals[s[i, 0]], seg_normals[s[i, 1]], cos_nrm)
    if two:  # _same_normals of two faces each, at once
        na = np.array([seg_normals[a] for a in s[two, 0]])
        nb = np.array([seg_normals[b] for b in s[two, 1]])
        d = na @ nb.transpose(0, 2, 1)  # (P', 2, 2), each as a @ b.T
        same = np.all(d.max(axis=2) > cos_nrm, axis=1) & np.all(d.max(axis=1) > cos_nrm, axis=1)
        interior.update(zip(v[two].tolist(), same.tolist(), strict=True))
    return interior


def feature_edges(mesh, angle_deg: float = DEFAULT_FEATURE_ANGLE_DEG) -> tuple[FeatureEdge, ...]:
    """Straight feature edges of ``mesh`` (a :class:`~rmp.product.mesh.Mesh`, or anything
    :meth:`Mesh.of` takes) with stable ids (see the module docstring)."""
    if not 0.0 < angle_deg < 180.0:
        raise ValueError("feature angle must be in (0, 180) degrees")
    mesh = Mesh.of(mesh)
    seg, seg_faces, kinds = _segments(mesh, angle_deg)
    if len(seg) == 0:
        return ()
    verts = mesh.vertices
    fn = mesh.face_normals
    seg_normals = _sorted_normals(fn, seg_faces)
    cos_col = np.cos(np.radians(COLLINEAR_TOL_DEG))
    cos_nrm = np.cos(np.radians(NORMAL_TOL_DEG))

    incident: dict[int, list[int]] = {}
    for s, (a, b) in enumerate(seg.tolist()):
        incident.setdefault(a, []).append(s)
        incident.setdefault(b, []).append(s)
    interior = _interior_vertices(verts, seg, kinds, seg_normals, incident, cos_col, cos_nrm)
    chains = straight_chains(verts, seg, seg_faces, seg_normals, kinds, incident, interior)
    return numbered_edges(chains)


def straight_chains(verts, seg, seg_faces, seg_normals, kinds, incident, interior) -> list:
    """The segments ``seg (s, 2)`` joined into straight edges through their ``interior``
    vertices (``incident``: the segments at each vertex), each walked both ways from its first
    segment while it stays within ``COLLINEAR_TOL_DEG`` of that segment's direction:
    ``(p, q, normals, kind, faces)`` per edge."""
    cos_col = np.cos(np.radians(COLLINEAR_TOL_DEG))

    def other(s: int, v: int) -> int:
        a, b = seg[s]
        return int(b) if a == v else int(a)

    visited = np.zeros(len(seg), bool)
    chains = []
    for s0 in range(len(seg)):
        if visited[s0]:
            continue
        visited[s0] = True
        members = [s0]
        ends = []
        a0, b0 = int(seg[s0][0]), int(seg[s0][1])
        d0 = verts[b0] - verts[a0]
        d0 = d0 / _length(d0)
        for v_start, out_dir in ((b0, d0), (a0, -d0)):
            v, s = v_start, s0
            while interior[v]:
                nxt = incident[v][0] if incident[v][1] == s else incident[v][1]
                if visited[nxt]:
                    break  # closed loop of collinear segments (degenerate); stop
                w = other(nxt, v)
                d = verts[w] - verts[v]
                if d @ out_dir < cos_col * _length(d):
                    break  # a slowly curving chain: stay straight w.r.t. the first segment
                visited[nxt] = True
                members.append(nxt)
                v, s = w, nxt
            ends.append(v)
        p, q = verts[ends[0]], verts[ends[1]]
        faces = tuple(sorted({int(f) for m in members for f in seg_faces[m]}))
        chains.append((p, q, seg_normals[s0], kinds[s0], faces))
    return chains


def numbered_edges(chains) -> tuple[FeatureEdge, ...]:
    """The :class:`FeatureEdge` of each chain of :func:`straight_chains`, each running from its
    lexicographically smaller rounded end, numbered ``E1``, ``E2`` ... in the order of their
    rounded end points (stable ids)."""
    out = []
    for p, q, n, kind, faces in chains:
        rp, rq = tuple(np.round(p, ID_DECIMALS) + 0.0), tuple(np.round(q, ID_DECIMALS) + 0.0)
        if rq < rp:
            p, q, rp, rq = q, p, rq, rp
        out.append(((rp, rq), p.copy(), q.copy(), n, kind, faces))
    out.sort(key=lambda t: t[0])
    return tuple(
        FeatureEdge(f"E{i + 1}", p, q, n, kind, faces)
        for i, (_key, p, q, n, kind, faces) in enumerate(out)
    )
