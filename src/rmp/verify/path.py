"""The job's milling path as ``rmp verify`` measures it: the tool-centre path, tool axes.

The path of segment m is the polyline of the product model's knots (the compensated contour
of :mod:`rmp.product.toolpath`: offset edges, arcs round outside corners, trimmed inside
corners, smooth chains) shifted by the translation Eq. 7 still applies (the process's X and Z
offsets). :func:`fit_path` measures the TCP frames of a program against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.job.model import Job
from rmp.krl.reader import KrlMotion
from rmp.motion.kinds import CUTTING
from rmp.motion.timing import angle_between
from rmp.rmpspace import RmpSpace
from rmp.tolerances import SAME_AXIS_RAD

#: Points measured against the pieces of a segment at once (bounds the memory of the distances).
POINT_CHUNK = 4096


@dataclass(frozen=True)
class PathGeometry:
    """The milling path of a job with E segments.

    Attributes
    ----------
    polylines : list of ndarray, shape (Q_m, 3)
        Knots of the tool centre along every segment (process offset applied), robot base, mm.
    R : ndarray, shape (E, 3, 3)
        Frame at the start of every segment (columns x, y, z of the product frame).
    v0 : ndarray, shape (3,)
        Tool axis at δα = 0 in the product frame.
    fixed_axis : bool
        δα turns about the tool axis itself (the axis is the same for every δα).
    """

    polylines: list
    R: np.ndarray
    v0: np.ndarray
    fixed_axis: bool

    @property
    def n_edges(self) -> int:
        return len(self.polylines)

    @property
    def starts(self) -> np.ndarray:
        return np.array([p[0] for p in self.polylines])

    @property
    def ends(self) -> np.ndarray:
        return np.array([p[-1] for p in self.polylines])

    @property
    def lengths(self) -> np.ndarray:
        """Length of every segment, shape (E,)."""
        return np.array([np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in self.polylines])


def path_geometry(job: Job) -> PathGeometry:
    """The tool-centre polylines with the remaining process offset and the tool axes of ``job``."""
    product = job.product
    space = RmpSpace.from_job(job)
    T_proc = np.asarray(space.process_frames(np.array([0.0, 90.0])), float)  # (2, 4, 4)
    offset = T_proc[0, :3, 3]
    P = np.asarray(product.knots_mm, float)
    P = P + np.asarray(product.knot_rotations, float) @ offset
    seg = np.asarray(product.knot_segment)
    lines = [P[seg == m] for m in range(product.n_edges)]
    v0, v90 = T_proc[0, :3, 2], T_proc[1, :3, 2]
    fixed_axis = bool(angle_between(v0, v90) < SAME_AXIS_RAD)
    return PathGeometry(lines, np.asarray(product.rotations, float), v0, fixed_axis)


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


def polyline_distance(points, line) -> tuple[np.ndarray, np.ndarray]:
    """Distance of points (M, 3) from a polyline ``line`` (Q, 3) and the arc length (M,) of the
    nearest point along it."""
    a, b = line[:-1], line[1:]
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(b - a, axis=1))])
    dist = np.empty(len(points))
    along = np.empty(len(points))
    for i in range(0, len(points), POINT_CHUNK):
        d, s = point_segment_distance(points[i : i + POINT_CHUNK, None], a[None], b[None])
        j = np.argmin(d, axis=1)
        r = np.arange(len(j))
        dist[i : i + POINT_CHUNK] = d[r, j]
        along[i : i + POINT_CHUNK] = cum[j] + s[r, j]
    return dist, along


def nearest_on_edges(points, edge_sets, lines):
    """Distance of each point (M, 3) from the nearest of its segments, and its place on each.

    Returns the distance (M,), the distance from every segment e (E, M) and the arc length
    along every segment (E, M) (inf and NaN where e is not one of the point's segments).
    """
    n_edges, m = len(lines), points.shape[0]
    best = np.full(m, np.inf)
    along = np.full((n_edges, m), np.nan)
    dist_e = np.full((n_edges, m), np.inf)
    for e in range(n_edges):
        sel = np.array([e in es for es in edge_sets], bool)
        if not np.any(sel):
            continue
        d, s = polyline_distance(points[sel], lines[e])
        dist_e[e, sel] = d
        along[e, sel] = s
        best[sel] = np.minimum(best[sel], d)
    return best, dist_e, along


def path_distance(geometry: PathGeometry, points, edge_sets) -> np.ndarray:
    """Distance (M,) of points (M, 3) from their segments of the tool-centre path, mm."""
    d, _, _ = nearest_on_edges(points, edge_sets, geometry.polylines)
    return d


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
    """Unmilled length (E,) at either end of every segment: points (M, 3) within ``tol_mm``
    count."""
    every = tuple(range(geometry.n_edges))
    _, dist_e, along = nearest_on_edges(points, [every] * len(points), geometry.polylines)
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
