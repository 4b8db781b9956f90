"""Oracle of :func:`rmp.product.features.feature_edges`: the same feature edges found segment
by segment and vertex by vertex in Python (the sorting of each segment's normals, its kind and
the merge test at each vertex one at a time), where the module does them for all segments and
vertices at once. The straight chains through the merged vertices and their numbering are the
module's own (:func:`~rmp.product.features.straight_chains`, ``numbered_edges``)."""

from __future__ import annotations

import numpy as np

from rmp.product.features import (
    COLLINEAR_TOL_DEG,
    DEFAULT_FEATURE_ANGLE_DEG,
    NORMAL_TOL_DEG,
    FeatureEdge,
    _same_normals,
    _sort_normals,
    numbered_edges,
    straight_chains,
)
from rmp.product.mesh import Mesh


def _segments(mesh: Mesh, angle_deg: float):
    """Feature segments: (vertex pairs (s, 2), face lists, kinds)."""
    edges_face = mesh.edges_face  # (3F,) face of each directed edge
    inverse = mesh.edges_unique_inverse  # (3F,) unique-edge index
    unique = mesh.edges_unique  # (U, 2)
    counts = np.bincount(inverse, minlength=len(unique))
    order = np.argsort(inverse, kind="stable")
    groups = np.split(edges_face[order], np.cumsum(counts)[:-1])
    normals = mesh.face_normals
    two = counts == 2
    idx2 = np.flatnonzero(two)
    sharp = np.zeros(len(unique), bool)
    if len(idx2):
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])[idx2]
        f1 = edges_face[order][starts]
        f2 = edges_face[order][starts + 1]
        cosang = np.einsum("ij,ij->i", normals[f1], normals[f2])
        sharp[idx2] = cosang < np.cos(np.radians(angle_deg))
    feature = sharp | (counts != 2)
    seg_idx = np.flatnonzero(feature)
    seg = unique[seg_idx]
    faces = [groups[i] for i in seg_idx]
    kinds = []
    centroids = mesh.triangles_center
    verts = mesh.vertices
    for (a, _b), fs, c in zip(seg, faces, counts[seg_idx], strict=True):
        if c == 1:
            kinds.append("boundary")
        elif c > 2:
            kinds.append("non-manifold")
        else:
            below = (centroids[fs[1]] - verts[a]) @ normals[fs[0]]
            kinds.append("convex" if below < 0 else "concave")
    return seg, faces, kinds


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
    seg_normals = [_sort_normals(fn[np.asarray(f)]) for f in seg_faces]
    cos_col = np.cos(np.radians(COLLINEAR_TOL_DEG))
    cos_nrm = np.cos(np.radians(NORMAL_TOL_DEG))

    incident: dict[int, list[int]] = {}
    for s, (a, b) in enumerate(seg):
        incident.setdefault(int(a), []).append(s)
        incident.setdefault(int(b), []).append(s)

    def other(s: int, v: int) -> int:
        a, b = seg[s]
        return int(b) if a == v else int(a)

    interior = {}
    for v, ss in incident.items():
        ok = False
        if len(ss) == 2 and kinds[ss[0]] == kinds[ss[1]]:
            u0 = verts[other(ss[0], v)] - verts[v]
            u1 = verts[other(ss[1], v)] - verts[v]
            c = (u0 @ u1) / (np.linalg.norm(u0) * np.linalg.norm(u1))
            ok = c < -cos_col and _same_normals(seg_normals[ss[0]], seg_normals[ss[1]], cos_nrm)
        interior[v] = ok

    return numbered_edges(straight_chains(verts, seg, seg_faces, seg_normals, kinds, incident,
                                          interior))  # fmt: skip
