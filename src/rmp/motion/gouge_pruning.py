"""Which chunks of a swept tool may gouge: most are left out before any exact test.

In a run of poses whose tool and strip frames barely move (:func:`_group_starts`), a point's
coordinates in them stay within a bound of their values at the run's first pose
(:func:`_pose_bounds`), so a small triangle of the surface whose corners bound it away from
every gouge of that pose (:func:`_triangle_may_gouge`) holds none at any pose of the run; only
the sample points that survive (:func:`_may_gouge`) are tested exactly
(:func:`rmp.motion.tool_sweep._gouges`). :func:`_gouging_chunks` yields the chunks, in order,
that have a gouge; the verdict is that of testing every chunk (the chunk-by-chunk oracle of the
tests).
"""

from __future__ import annotations

import numpy as np

from rmp.motion.tool_sweep import CHUNK_POSES, Strip, Swept, ToolSolid, _dot, _gouges, _tool_boxes
from rmp.motion.triangles import barycentric_grid, boxes_meet, ragged
from rmp.tolerances import GOUGE_PRUNE_SLACK_MM

#: The poses that cannot gouge are left out in groups of consecutive poses (at most this many)
#: whose tool axis and strip frame turn by at most GROUP_TURN_MM at the tool's length, whose
#: tip and strip drift at most GROUP_DRIFT_MM along the axis or across the strip, and whose tip
#: travels at most GROUP_TRAVEL tool radii.
GROUP_POSES = 256
GROUP_TURN_MM = 0.01
GROUP_DRIFT_MM = 0.01
GROUP_TRAVEL = 4.0

#: Groups of poses pruned in one batch of numpy calls (bounds the memory of a long motion).
PRUNE_BATCH_GROUPS = 64


def _grid_corners(n: int) -> np.ndarray:
    """Indices (3,) of the triangle's corners among the points of
    :func:`~rmp.motion.triangles.barycentric_grid`."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    i, j = i[keep], j[keep]
    return np.array([np.flatnonzero((i == 0) & (j == 0))[0], np.flatnonzero(i == n)[0],
                     np.flatnonzero(j == n)[0]])  # fmt: skip


class _BoxGrid:
    """Boxes ``lo, hi (N, 3)`` (N > 0) hashed by their centres in cubes of ``cell`` mm:
    :meth:`pairs` lists the boxes that meet many query boxes at once."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray, cell: float):
        self.lo, self.hi = lo, hi
        centre = 0.5 * (lo + hi)
        self.pad = 0.5 * float((hi - lo).max())
        self.cell = max(cell, 2.0 * self.pad, 1e-9)
        self.origin = centre.min(axis=0)
        self.shape = np.floor((centre.max(axis=0) - self.origin) / self.cell) + 1
        keys = self._key(np.floor((centre - self.origin) / self.cell))
        self.order = np.argsort(keys, kind="stable")
        self.keys, self.first, self.count = np.unique(keys[self.order], True, return_counts=True)

    def _key(self, cells: np.ndarray) -> np.ndarray:
        nx, ny, _ = self.shape.astype(np.int64)
        c = cells.astype(np.int64)
        return (c[..., 2] * ny + c[..., 1]) * nx + c[..., 0]

    def pairs(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(query, box) index pairs, (S,) and (S,), of the boxes that meet the query boxes
        ``lo, hi (Q, 3)`` (closed boxes)."""
        top = self.shape - 1
        a = np.floor((lo - self.pad - self.origin) / self.cell)
        b = np.floor((hi + self.pad - self.origin) / self.cell)
        meets = np.all((b >= 0) & (a <= top), axis=1)
        a, b = np.clip(a, 0, top).astype(np.int64), np.clip(b, 0, top).astype(np.int64)
        dims = np.where(meets[:, None], b - a + 1, 0)
        query, i = ragged(np.prod(dims, axis=1))
        d = dims[query]
        cell = a[query] + np.stack(
            [i % d[:, 0], i // d[:, 0] % d[:, 1], i // (d[:, 0] * d[:, 1])], 1
        )
        key = self._key(cell)
        at = np.minimum(np.searchsorted(self.keys, key), self.keys.size - 1)
        owner, k = ragged(np.where(self.keys[at] == key, self.count[at], 0))
        query, box = query[owner], self.order[self.first[at[owner]] + k]
        meet = boxes_meet(self.lo[box], self.hi[box], lo[query], hi[query])
        return query[meet], box[meet]


def _group_starts(sw: Swept, solid: ToolSolid) -> np.ndarray:
    """First poses (G,) of runs of consecutive poses that move a point's coordinates in the
    tool's and the strip's frames little (the pruning groups of :func:`_pose_bounds`): a run
    ends where the cutting flag changes, where the tool axis or the strip frame has turned by
    ``GROUP_TURN_MM`` at the tool's length, where the tip, the strip's depth or its side have
    drifted ``GROUP_DRIFT_MM`` along the axis or across the strip, where the tip has travelled
    ``GROUP_TRAVEL`` tool radii, and after ``GROUP_POSES`` poses. Where the groups end changes
    only how much is pruned, never the verdict."""
    n = sw.tip.shape[0]
    if n < 2:
        return np.zeros(min(n, 1), np.int64)
    z, y = sw.ref_R[:, :, 2], sw.ref_R[:, :, 1]

    def step(u):
        return np.linalg.norm(np.diff(u, axis=0), axis=1)

    def level(u):
        return np.abs(np.diff(u))

    turn = (step(sw.axis) + step(z) + step(y)) * solid.length_mm
    drift = level(_dot(sw.axis, sw.tip)) + level(_dot(z, sw.ref_tip)) + level(_dot(y, sw.ref_tip))
    travel = step(sw.tip)
    brk = sw.cutting[1:] != sw.cutting[:-1]
    for u, unit in ((turn, GROUP_TURN_MM), (drift, GROUP_DRIFT_MM)):
        brk |= u > unit
        brk |= np.diff(np.floor(np.cumsum(np.append(0.0, u)) / unit)) > 0
    brk |= (
        np.diff(np.floor(np.cumsum(np.append(0.0, travel)) / (GROUP_TRAVEL * solid.reach_mm))) > 0
    )
    brk |= (np.arange(1, n) % GROUP_POSES) == 0
    return np.concatenate([[0], np.flatnonzero(brk) + 1])


def _pose_bounds(sw: Swept, plo, phi, first: np.ndarray):
    """Pruning bounds of the groups of consecutive poses starting at ``first (G,)``
    (``plo, phi (M, 3)`` the tools' boxes, :func:`_tool_boxes`): the group's box (lo, hi
    (G, 3)), its first pose (G,), units ``w, x (G, 3)`` across the axis of that pose (x along the
    group's travel, w across it) with the travel's span along x (G,) and (G,), the slack (G,)
    of h, of w (also of x), of the strip's h and of its v (how far any pose of the group moves these
    coordinates of a point of the box from their values at the first pose; a linear form
    n_j · (o_j − P) changes by at most |n_j·(o_j − c) − n_0·(o_0 − c)| + |n_j − n_0| ρ, c and ρ
    the box's centre and half diagonal) and whether every pose of the group cuts."""
    glo, ghi = np.minimum.reduceat(plo, first), np.maximum.reduceat(phi, first)
    n_poses = sw.tip.shape[0]
    g = np.repeat(np.arange(first.size), np.diff(np.append(first, n_poses)))
    j0 = first[g]
    centre, rho = 0.5 * (glo + ghi), 0.5 * np.linalg.norm(ghi - glo, axis=1)

    def slack(n, o):
        k = _dot(n, o - centre[g])
        dk = np.abs(k - k[j0]) + np.linalg.norm(n - n[j0], axis=1) * rho[g]
        return np.maximum.reduceat(dk, first) + GOUGE_PRUNE_SLACK_MM

    a0 = sw.axis[first]
    last = np.append(first[1:], n_poses) - 1
    d = sw.tip[last] - sw.tip[first]
    d = np.where((np.linalg.norm(d, axis=1) > 1e-9)[:, None], d, sw.ref_R[first, :, 0])
    w = np.cross(a0, d)
    for other in ([[1.0, 0, 0]], [[0, 1.0, 0]]):
        w = np.where((np.linalg.norm(w, axis=1) > 1e-9)[:, None], w, np.cross(a0, other))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    x = np.cross(w, a0)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    along = _dot(sw.tip - sw.tip[j0], x[g])
    travel = np.minimum.reduceat(along, first), np.maximum.reduceat(along, first)
    reach = rho[g] + np.linalg.norm(centre[g] - sw.tip, axis=1)
    turn = np.linalg.norm(sw.axis - sw.axis[j0], axis=1)
    ew = np.abs(_dot(sw.tip - sw.tip[j0], w[g])) + reach * turn
    slacks = (
        slack(sw.axis, sw.tip),
        np.maximum.reduceat(ew, first) + GOUGE_PRUNE_SLACK_MM,
        slack(sw.ref_R[:, :, 2], sw.ref_tip),
        slack(sw.ref_R[:, :, 1], sw.ref_tip),
    )
    frame = (w, x, travel)
    return glo, ghi, first, frame, slacks, np.logical_and.reduceat(sw.cutting, first)


def _span(n: np.ndarray, o: np.ndarray, V: np.ndarray):
    """Least and largest value of n · (o − P) over the triangles P ∈ conv ``V (S, 3, 3)``
    (at their corners); ``n, o (S, 3)``."""
    no = _dot(n, o)
    f0, f1, f2 = (no - _dot(n, V[:, c]) for c in range(3))
    return np.minimum(np.minimum(f0, f1), f2), np.maximum(np.maximum(f0, f1), f2)


def _triangle_may_gouge(sw, bounds, grp, V, solid: ToolSolid, strip: Strip, tol: float):
    """Whether the triangle ``V (S, 3, 3)`` may hold a point that :func:`_may_gouge` keeps
    for group ``grp (S,)``: False only where none, (S,) bool.

    Each coordinate is bounded over the triangle by its corners. Beyond the strip means above
    it or beside it by more than tol/√2; beside it and inside the tool is one interval test
    where the group's ``w`` is the strip's y (a straight cut): v = w + (tip − strip)·y there,
    up to |y − w| times the distance from the tip."""
    _, _, first, (w, x, (s_lo, s_hi)), (e_h, e_w, e_hr, e_v), cutting = bounds
    j = first[grp]
    wg, y, e_w = w[grp], sw.ref_R[j, :, 1], e_w[grp]
    h_lo, h_hi = _span(sw.axis[j], sw.tip[j], V)
    keep = (h_hi > tol - e_h[grp]) & (h_lo < solid.length_mm + e_h[grp])
    radius = np.where(h_hi + e_h[grp] <= solid.flute_mm, solid.radius_mm, solid.reach_mm)
    nw_lo, nw_hi = _span(wg, sw.tip[j], V)  # −w of the point
    r = radius - tol + e_w
    w_lo, w_hi = np.maximum(-nw_hi, -r), np.minimum(-nw_lo, r)  # w within the tool's reach
    keep &= w_lo < w_hi
    # the distance from the axis is at least (|u| + |w|)/√2, u along x from the nearest pose
    nu_lo, nu_hi = _span(x[grp], sw.tip[j], V)
    u = np.maximum(np.maximum(-nu_hi - s_hi[grp], s_lo[grp] + nu_lo), 0.0)
    w_min = np.maximum(np.maximum(-nw_hi, nw_lo), 0.0)
    keep &= (u + w_min - 2.0 * e_w) / np.sqrt(2.0) < radius - tol
    _, hr_hi = _span(sw.ref_R[j, :, 2], sw.ref_tip[j], V)
    t = tol / np.sqrt(2.0)
    above = hr_hi + e_hr[grp] - strip.depth_mm > t
    nv_lo, nv_hi = _span(y, sw.ref_tip[j], V)  # −v of the point
    v_lo, v_hi = -nv_hi, -nv_lo
    far = np.sqrt(
        np.maximum.reduce([_dot(V[:, c] - sw.tip[j], V[:, c] - sw.tip[j]) for c in range(3)])
    )
    off = np.linalg.norm(y - wg, axis=1) * far + e_v[grp]
    straight = off < t
    shift = _dot(sw.tip[j] - sw.ref_tip[j], y)
    v_lo = np.where(straight, np.maximum(v_lo - e_v[grp], w_lo + shift - off), v_lo - e_v[grp])
    v_hi = np.where(straight, np.minimum(v_hi + e_v[grp], w_hi + shift + off), v_hi + e_v[grp])
    beside = (v_hi > strip.v_hi_mm + t) | (v_lo < strip.v_lo_mm - t)
    return keep & (~cutting[grp] | above | beside)


def _may_gouge(sw, bounds, grp, P, solid: ToolSolid, strip: Strip, tol: float) -> np.ndarray:
    """Whether the point ``P (S, 3)`` may lie inside the tool of a pose of group ``grp (S,)``
    beyond the strip (:func:`_penetration`), judged from the group's first pose and slack
    (:func:`_pose_bounds`): False only where no pose of the group can have it, (S,) bool."""
    glo, ghi, first, (w, x, (s_lo, s_hi)), (e_h, e_w, e_hr, e_v), cutting = bounds
    j = first[grp]
    d = P - sw.tip[j]
    h = -_dot(d, sw.axis[j])
    e_h, e_w = e_h[grp], e_w[grp]
    keep = np.all((P >= glo[grp]) & (P <= ghi[grp]), axis=1)
    keep &= (h > tol - e_h) & (h < solid.length_mm + e_h)
    radius = np.where(h + e_h <= solid.flute_mm, solid.radius_mm, solid.reach_mm)
    w_abs = np.abs(_dot(d, w[grp]))
    keep &= w_abs < radius - tol + e_w
    u = _dot(d, x[grp])
    u = np.maximum(np.maximum(u - s_hi[grp], s_lo[grp] - u), 0.0)
    keep &= (u + w_abs - 2.0 * e_w) / np.sqrt(2.0) < radius - tol
    e = P - sw.ref_tip[j]
    h_ref, v = -_dot(e, sw.ref_R[j, :, 2]), _dot(e, sw.ref_R[j, :, 1])
    above = np.maximum(h_ref + e_hr[grp] - strip.depth_mm, 0.0)
    beside = np.maximum(np.maximum(strip.v_lo_mm - v, v - strip.v_hi_mm) + e_v[grp], 0.0)
    return keep & (~cutting[grp] | (np.hypot(above, beside) > tol))


def _gouging_chunks(sw: Swept, solid: ToolSolid, strip: Strip, small: np.ndarray, tol, steps: int):
    """The chunks of ``CHUNK_POSES`` poses, in order, that have a surface point inside a
    pose's tool beyond its strip, found coarse to fine: for each group of poses
    (:func:`_group_starts`), the small triangles ``small (F, 3, 3)`` of the surface (sampled
    at barycentric steps 1/``steps``) that :func:`_triangle_may_gouge` keeps, their points
    that :func:`_may_gouge` keeps, and the exact test (:func:`_gouges`) of those at every pose
    of the group. Yields chunk indices."""
    plo, phi = _tool_boxes(sw, solid, tol)
    first = _group_starts(sw, solid)
    bounds = _pose_bounds(sw, plo, phi, first)
    size = np.diff(np.append(first, sw.tip.shape[0]))
    corners = barycentric_grid(small, steps, _grid_corners(steps))
    grid = _BoxGrid(corners.min(axis=1), corners.max(axis=1), solid.reach_mm)
    per = barycentric_grid(small[:0], steps).shape[1]
    for s in range(0, first.size, PRUNE_BATCH_GROUPS):
        grp, tri = grid.pairs(
            bounds[0][s : s + PRUNE_BATCH_GROUPS], bounds[1][s : s + PRUNE_BATCH_GROUPS]
        )
        grp = grp + s
        keep = _triangle_may_gouge(sw, bounds, grp, corners[tri], solid, strip, tol)
        grp, tri = grp[keep], tri[keep]
        P = barycentric_grid(small[tri], steps).reshape(-1, 3)
        grp = np.repeat(grp, per)
        keep = _may_gouge(sw, bounds, grp, P, solid, strip, tol)
        grp, P = grp[keep], P[keep]
        owner, i = ragged(size[grp])
        pose = first[grp[owner]] + i
        hit = _gouges(sw, pose, P[owner], solid, strip, tol)
        yield from (int(b) for b in np.unique(pose[hit] // CHUNK_POSES))
