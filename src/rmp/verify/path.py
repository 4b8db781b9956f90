"""The job's milling path as ``rmp verify`` measures it: edge segments, corner arcs, tool axes.

The path of edge m is the segment ProductModel start → end shifted by the process offset
(Eq. 2); an outside corner with a lateral (tool-radius) offset adds the arc the tool centre goes
round the vertex. :func:`fit_path` measures the TCP frames of a program against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.job.model import Job
from rmp.krl.reader import KrlMotion
from rmp.motion.kinds import CUTTING
from rmp.motion.timing import angle_between
from rmp.tolerances import OFFSET_MIN_MM, SAME_AXIS_RAD


@dataclass(frozen=True)
class PathGeometry:
    """The milling path of a job with E edges.

    Attributes
    ----------
    starts, ends : ndarray, shape (E, 3)
        Edge segments of the tool centre (process offset applied), robot base frame, mm.
    R : ndarray, shape (E, 3, 3)
        Edge frames (columns x, y, z of the product frame) in the robot base frame.
    v0 : ndarray, shape (3,)
        Tool axis at δα = 0 in the edge frame.
    fixed_axis : bool
        δα turns about the tool axis itself (the axis is the same for every δα).
    arcs : list of (int, ndarray (3,), ndarray (3,), float)
        Outside corners: (m, centre, axis, radius) of the arc at junction m → m+1.
    """

    starts: np.ndarray
    ends: np.ndarray
    R: np.ndarray
    v0: np.ndarray
    fixed_axis: bool
    arcs: list

    @property
    def n_edges(self) -> int:
        return self.starts.shape[0]

    @property
    def lengths(self) -> np.ndarray:
        """Length of every edge segment, shape (E,)."""
        return np.linalg.norm(self.ends - self.starts, axis=-1)


def path_geometry(job: Job) -> PathGeometry:
    """Edge segments with the process offset, tool axes and corner arcs of ``job``."""
    product, process = job.product, job.process
    starts = np.asarray(product.starts_mm, float)
    ends = np.asarray(product.ends_mm, float)
    R = np.asarray(product.rotations, float)
    T_proc = np.asarray(process.frames(np.array([0.0, 90.0])), float)  # (2, 4, 4)
    offset = T_proc[0, :3, 3]
    shift = R @ offset  # (E, 3)
    v0, v90 = T_proc[0, :3, 2], T_proc[1, :3, 2]
    fixed_axis = bool(angle_between(v0, v90) < SAME_AXIS_RAD)
    return PathGeometry(starts + shift, ends + shift, R, v0, fixed_axis, _corner_arcs(job))


def _corner_arcs(job: Job) -> list:
    """Arcs of outside corners: the tool centre goes round the vertex at the lateral offset.

    Returns a list of (m, centre (3,), tool axis (3,), radius) for every junction m → m+1
    when the process has a lateral (tool-radius) offset, else an empty list.
    """
    product, process = job.product, job.process
    offset = np.asarray(process.frames(np.array([0.0])), float)[0, :3, 3]
    radius = float(np.hypot(offset[0], offset[1]))
    if radius < OFFSET_MIN_MM:
        return []
    ends = np.asarray(product.ends_mm, float)
    R = np.asarray(product.rotations, float)
    return [(m, ends[m] + R[m][:, 2] * offset[2], R[m][:, 2], radius) for m in range(len(ends) - 1)]


def point_segment_distance(p, a, b) -> tuple[np.ndarray, np.ndarray]:
    """Distance of points from segments and the position along them.

    Parameters
    ----------
    p, a, b : array-like, shape (..., 3)
        Points, segment starts and ends (broadcast).

    Returns
    -------
    distance : ndarray, shape (...)
    s_mm : ndarray, shape (...)
        Distance from ``a`` of the point's projection, clamped to the segment.
    """
    p, a, b = (np.asarray(x, float) for x in (p, a, b))
    d = b - a
    length = np.linalg.norm(d, axis=-1)
    u = d / np.where(length > 0, length, 1.0)[..., None]
    s = np.clip(np.sum((p - a) * u, axis=-1), 0.0, length)
    closest = a + s[..., None] * u
    return np.linalg.norm(p - closest, axis=-1), s


def _arc_distance(points, centre, axis, radius):
    """Distance of points (m, 3) from the circle of ``radius`` about ``axis`` through ``centre``."""
    w = points - centre
    axial = w @ axis
    radial = np.linalg.norm(w - axial[:, None] * axis, axis=-1)
    return np.hypot(radial - radius, axial)


def _with_arcs(dist, points, edge_sets, arcs):
    """Lower ``dist`` where a point of a corner (edges m and m+1) lies on that corner's arc."""
    for m, centre, axis, radius in arcs:
        sel = np.array([m in es and m + 1 in es for es in edge_sets], bool)
        if np.any(sel):
            dist[sel] = np.minimum(dist[sel], _arc_distance(points[sel], centre, axis, radius))
    return dist


def nearest_on_edges(points, edge_sets, a, b):
    """Distance of each point (M, 3) from the nearest of its edges, and its place on each edge.

    Returns the distance (M,), the distance from every edge e (E, M) and the position along
    every edge (E, M) (inf and NaN where e is not one of the point's edges).
    """
    n_edges, m = a.shape[0], points.shape[0]
    best = np.full(m, np.inf)
    along = np.full((n_edges, m), np.nan)
    dist_e = np.full((n_edges, m), np.inf)
    for e in range(n_edges):
        sel = np.array([e in es for es in edge_sets], bool)
        if not np.any(sel):
            continue
        d, s = point_segment_distance(points[sel], a[e], b[e])
        dist_e[e, sel] = d
        along[e, sel] = s
        best[sel] = np.minimum(best[sel], d)
    return best, dist_e, along


def path_distance(geometry: PathGeometry, points, edge_sets) -> np.ndarray:
    """Distance (M,) of points (M, 3) from their edges (and corner arcs), mm."""
    d, _, _ = nearest_on_edges(points, edge_sets, geometry.starts, geometry.ends)
    return _with_arcs(d, points, edge_sets, geometry.arcs)


def tool_axis_deviation(geometry: PathGeometry, z, edge_sets) -> np.ndarray:
    """Angle (M,) of tool axes z (M, 3) from the nearest of their edges' tool axes, rad (Eq. 1-2).

    With a fixed axis the whole axis is compared; when δα turns about the product z only the
    polar angle is fixed.
    """
    ang = np.full(len(edge_sets), np.inf)
    ez = np.array([0.0, 0.0, 1.0])
    for e in range(geometry.n_edges):
        sel = np.array([e in es for es in edge_sets], bool)
        if not np.any(sel):
            continue
        z_p = z[sel] @ geometry.R[e]  # tool axis in the edge's product frame
        if geometry.fixed_axis:
            ae = angle_between(z_p, geometry.v0[None])
        else:
            ae = np.abs(angle_between(z_p, ez[None]) - angle_between(geometry.v0, ez))
        ang[sel] = np.minimum(ang[sel], ae)
    return ang


def edge_gaps(geometry: PathGeometry, points, tol_mm: float) -> np.ndarray:
    """Unmilled length (E,) at either end of every edge: points (M, 3) within ``tol_mm`` count."""
    every = tuple(range(geometry.n_edges))
    _, dist_e, along = nearest_on_edges(points, [every] * len(points), geometry.starts,
                                        geometry.ends)  # fmt: skip
    gaps = np.array(geometry.lengths, float)
    for e in range(geometry.n_edges):
        on = dist_e[e] <= tol_mm
        if np.any(on):
            gaps[e] = max(float(along[e, on].min()), float(gaps[e] - along[e, on].max()))
    return gaps


@dataclass(frozen=True)
class PathFit:
    """A program's TCP measured against the milling path.

    Attributes
    ----------
    idx : ndarray of int, shape (M,)
        Motions in an edge or corner section.
    edge_sets : list of tuple of int, length M
        Their 0-based edges.
    bad_edge : list of int
        Motions naming edges the job does not have.
    target_mm : ndarray, shape (M,)
        Distance of their targets from the path.
    seg : ndarray of int, shape (L,)
        LIN motions between two cutting targets.
    middle_mm : ndarray, shape (L,)
        Distance of the middle of each of those LINs from the path.
    axis_deg : ndarray, shape (M,)
        Tool-axis deviation of the targets.
    """

    idx: np.ndarray
    edge_sets: list
    bad_edge: list
    target_mm: np.ndarray
    seg: np.ndarray
    middle_mm: np.ndarray
    axis_deg: np.ndarray


def fit_path(geometry: PathGeometry, motions: list[KrlMotion], T_tcp: np.ndarray) -> PathFit:
    """Measure the path and corner targets and the middle of every cutting LIN into a path or
    corner target (no corner cut; the entry and exit moves are :mod:`rmp.verify.passes`')."""
    every = tuple(range(geometry.n_edges))
    kinds = [m.kind for m in motions]
    idx = np.array([i for i, k in enumerate(kinds) if k in ("path", "corner")], int)
    edge_sets = [motions[i].edges for i in idx]
    bad_edge = [i for i, es in zip(idx, edge_sets, strict=True)
                if any(not 0 <= e < geometry.n_edges for e in es)]  # fmt: skip
    if idx.size == 0:
        none = np.zeros(0)
        return PathFit(idx, edge_sets, bad_edge, none, np.zeros(0, int), none, none)
    d_t = path_distance(geometry, T_tcp[idx, :3, 3], edge_sets)
    seg = np.array(
        [i for i in range(1, len(motions)) if motions[i].command == "LIN"
         and kinds[i] in ("path", "corner") and kinds[i - 1] in CUTTING],
        int,
    )  # fmt: skip
    sets = [tuple(set(motions[i].edges or every) | set(motions[i - 1].edges or every)) for i in seg]
    mid = 0.5 * (T_tcp[seg, :3, 3] + T_tcp[seg - 1, :3, 3])
    d_m = path_distance(geometry, mid, sets) if seg.size else np.zeros(0)
    ang = tool_axis_deviation(geometry, T_tcp[idx, :3, 2], edge_sets)
    return PathFit(idx, edge_sets, bad_edge, d_t, seg, d_m, np.degrees(ang))
