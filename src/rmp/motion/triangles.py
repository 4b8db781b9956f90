"""Triangle soups (F, 3, 3) clipped to a box and subdivided to a largest edge, in numpy.

The gouge check samples the workpiece surface near the swept tool: the triangles that meet the
tool's boxes, clipped to the boxes' common box and halved until no edge is longer than a few
sample spacings. The rules are those of trimesh's ``slice_faces_plane`` and
``subdivide_to_size`` (same triangles, same corners, same order, same bits; tested against
them), on plain triangle arrays: a run does not import trimesh for it. Also the barycentric
sample grid of triangles (:func:`barycentric_grid`), box overlaps (:func:`boxes_meet`) and the
ragged index runs (:func:`ragged`) the gouge check builds on.
"""

from __future__ import annotations

import numpy as np

#: A vertex within this distance (mm) of a clipping plane lies on it.
ON_PLANE_MM = 1e-8
#: A face whose edge cross product is no longer than this has no normal (degenerate).
ZERO_CROSS = np.finfo(np.float64).resolution * 100


def _on_plane_kept(tri: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Of the faces ``tri (n, 3, 3)`` lying in the plane, those kept: non-degenerate and facing
    away from the kept side (normal · plane normal < 0), (n,) bool."""
    c = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 1])
    norm = np.sqrt(np.dot(c * c, [1.0, 1.0, 1.0]))
    valid = norm > ZERO_CROSS
    kept = np.zeros(len(tri), bool)
    kept[valid] = np.dot(c[valid] / norm[valid, None], normal) < 0.0
    return kept


def clip_to_half_space(T: np.ndarray, normal, origin) -> np.ndarray:
    """The part of the triangles ``T (F, 3, 3)`` on the side of the plane (through ``origin``,
    ``normal``, both (3,)) the normal points to, as triangles (G, 3, 3): whole triangles kept
    in order, then the quadrilaterals of cut triangles with one corner outside (split in two:
    all first halves, then all second halves), then the cut triangles with one corner inside."""
    if T.shape[0] == 0:
        return T
    normal, origin = np.asarray(normal, float), np.asarray(origin, float)
    dots = np.dot(T - origin, normal)
    signs = np.zeros(dots.shape, np.int8)
    signs[dots < -ON_PLANE_MM] = 1
    signs[dots > ON_PLANE_MM] = -1
    s_sum, s_abs = signs.sum(axis=1, dtype=np.int8), np.abs(signs).sum(axis=1, dtype=np.int8)
    onedge = (s_abs >= 2) & (np.abs(s_sum) <= 1)
    inside = s_sum == -s_abs
    on_plane = s_abs == 0
    if on_plane.any():
        inside[on_plane] = _on_plane_kept(T[on_plane], normal)
    if not onedge.any():
        return T[inside]
    o = T[onedge]
    d = np.roll(o, -1, axis=1) - o
    num = (origin - o).dot(normal)
    denom = np.dot(d, normal)
    denom[denom == 0.0] = 1e-12
    P = np.divide(num, denom)[:, :, None] * d + o  # P[c, e]: on the edge from corner e to e+1
    quad, sg = (s_sum < 0)[onedge], signs[onedge]
    rows = np.arange(len(o))
    out = np.where(sg[quad] == 1)[1]
    q, Pq = o[quad], P[quad]
    r = rows[: len(q)]
    corners = (q[r, (out + 1) % 3], q[r, (out + 2) % 3], Pq[r, (out + 2) % 3], Pq[r, out])
    first = np.stack(corners[:3], axis=1)
    second = np.stack((corners[2], corners[3], corners[0]), axis=1)
    inn = np.where(sg[~quad] == -1)[1]
    t, Pt = o[~quad], P[~quad]
    r = rows[: len(t)]
    tris = np.stack((t[r, inn], Pt[r, inn], Pt[r, (inn + 2) % 3]), axis=1)
    return np.concatenate([T[inside], first, second, tris])


def clip_to_box(T: np.ndarray, lo, hi) -> np.ndarray:
    """The triangles ``T (F, 3, 3)`` clipped to the box ``lo, hi (3,)``: the half-spaces
    x ≥ lo, x ≤ hi, then y, then z (:func:`clip_to_half_space`)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    for i in range(3):
        for sign, at in ((1.0, lo), (-1.0, hi)):
            if T.shape[0] == 0:
                return T
            normal = np.zeros(3)
            normal[i] = sign
            T = clip_to_half_space(T, normal, at)
    return T


def subdivide_to_size(T: np.ndarray, max_edge: float, max_iter: int = 10) -> np.ndarray:
    """The triangles ``T (F, 3, 3)`` halved until no edge is longer than ``max_edge``: a
    triangle with a longer edge becomes four (corner 0, 1, 2 and the middle one, from the edge
    midpoints), again until short enough. Returns (G, 3, 3): the short triangles of each round
    in order, round after round. Raises ValueError after ``max_iter`` rounds."""
    done = []
    cur = np.asarray(T, float)
    for i in range(max_iter + 1):
        edge = (np.diff(cur[:, [0, 1, 2, 0]], axis=1) ** 2).sum(axis=2) ** 0.5
        too_long = (edge > max_edge).any(axis=1)
        done.append(cur[~too_long])
        if not too_long.any():
            break
        if i >= max_iter:
            raise ValueError("max_iter exceeded!")
        t = cur[too_long]
        m01, m12, m20 = ((t[:, a] + t[:, b]) / 2.0 for a, b in ((0, 1), (1, 2), (2, 0)))
        v0, v1, v2 = t[:, 0], t[:, 1], t[:, 2]
        kids = [(v0, m01, m20), (m01, v1, m12), (m20, m12, v2), (m01, m12, m20)]
        cur = np.stack([np.stack(k, axis=1) for k in kids], axis=1).reshape(-1, 3, 3)
    return np.concatenate(done)


def barycentric_grid(tri: np.ndarray, n: int, which=slice(None)) -> np.ndarray:
    """Points on triangles ``(F, 3, 3)`` at barycentric steps 1/n (edges included): (F, G, 3)
    (only the points ``which`` of the G)."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    u, w = (i[keep] / n)[which], (j[keep] / n)[which]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    return tri[:, None, 0] + u[None, :, None] * e1[:, None] + w[None, :, None] * e2[:, None]


def boxes_meet(lo_a, hi_a, lo_b, hi_b) -> np.ndarray:
    """Closed boxes ``a`` and ``b`` meet (touching counts); all (..., 3) broadcast."""
    out = (lo_a[..., 0] <= hi_b[..., 0]) & (hi_a[..., 0] >= lo_b[..., 0])
    for i in (1, 2):
        out &= (lo_a[..., i] <= hi_b[..., i]) & (hi_a[..., i] >= lo_b[..., i])
    return out


def ragged(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Owner (S,) and index within its owner (S,) of ``n (K,)`` consecutive runs."""
    owner = np.repeat(np.arange(n.size), n)
    return owner, np.arange(owner.size) - np.repeat(np.cumsum(n) - n, n)
