"""Selecting milling edges on the mesh: by id or by start/end coordinates, with direction and face.

A request names a feature edge either by its id (``E7``, from ``rmp edges``) — machining then
runs from the edge's listed start to its end — or by a start and an end point (STL coordinates,
mm): both points must lie within the snap tolerance of one feature edge; they are projected onto
it and snapped to its endpoints when within the tolerance, and machining runs from the given
start to the given end (a part of an edge may be selected this way). ``reverse`` swaps the
direction in both cases.

The machined face is one of the faces adjacent to the edge: the one whose outward normal is
closest to the direction the request names (``+z``/``top``, ``-x`` ... or three numbers
``nx ny nz``); it must be within 60° of that direction. An edge on the mesh boundary has one
face and needs no name. The tool axis z points *into* the machined face: z = −(outward normal).

A selected edge no longer than the snap tolerance is a sliver and is merged into its neighbours
(:mod:`rmp.product.contour`). Consecutive selected edges must join (end of edge m = start of
edge m+1 within the tolerance; they meet at the midpoint of the two) and share the tool axis
(within :data:`TOOL_AXIS_TOL_DEG`): the planner turns about that common axis at each corner.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from os import PathLike

import numpy as np

from rmp.errors import InputError
from rmp.product.contour import Sliver, merge_slivers
from rmp.product.features import FeatureEdge
from rmp.product.stl import MAX_COORD_MM

#: default snap tolerance between requested points and mesh edges, mm
DEFAULT_SNAP_TOL_MM = 0.1
#: consecutive edges must share the tool axis within this angle
TOOL_AXIS_TOL_DEG = 0.5
#: the named face direction must be within this angle of the chosen face normal
FACE_MATCH_MAX_DEG = 60.0
#: most edges one machining path may select (docs/limits.md)
MAX_PATH_EDGES = 10_000

FACE_WORDS = {
    "+x": (1, 0, 0),
    "-x": (-1, 0, 0),
    "+y": (0, 1, 0),
    "-y": (0, -1, 0),
    "+z": (0, 0, 1),
    "-z": (0, 0, -1),
    "top": (0, 0, 1),
    "bottom": (0, 0, -1),
}
_NUM = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_VEC = re.compile(rf"^\s*({_NUM})[\s,]+({_NUM})[\s,]+({_NUM})\s*$")


@dataclass(frozen=True, eq=False)
class EdgeRequest:
    """One entry of the job's machining path, as written (STL coordinates, mm)."""

    label: str
    edge_id: str | None = None
    start: np.ndarray | None = None
    end: np.ndarray | None = None
    reverse: bool = False
    face: str | None = None


@dataclass(frozen=True, eq=False)
class SelectedEdge:
    """A resolved milling edge in machining order (STL coordinates, mm)."""

    label: str
    edge_id: str
    start: np.ndarray  # (3,)
    end: np.ndarray  # (3,)
    face_normal: np.ndarray  # (3,) outward unit normal of the machined face

    @property
    def tool_axis(self) -> np.ndarray:
        """Unit tool axis, pointing into the machined face, shape (3,)."""
        return -self.face_normal

    @property
    def direction(self) -> np.ndarray:
        d = self.end - self.start
        return d / np.linalg.norm(d)

    @property
    def length_mm(self) -> float:
        return float(np.linalg.norm(self.end - self.start))


def parse_face(text: str, what: str, path: str | PathLike | None) -> np.ndarray:
    """Face direction word (``+z``, ``top``, ...) or ``nx ny nz`` -> unit vector (3,)."""
    key = text.strip().lower()
    if key in FACE_WORDS:
        return np.array(FACE_WORDS[key], float)
    m = _VEC.match(text)
    if not m:
        raise InputError(
            f"{what}: machined face '{text}' is neither one of {', '.join(FACE_WORDS)} "
            "nor a vector 'nx ny nz'",
            path,
        )
    v = np.array([float(g) for g in m.groups()])
    if not np.all(np.isfinite(v)):
        raise InputError(f"{what}: machined face vector '{text}' is not finite", path)
    scale = float(np.abs(v).max())
    if scale == 0.0:
        raise InputError(f"{what}: machined face vector '{text}' has zero length", path)
    v = v / scale  # no overflow or underflow in the norm
    return v / np.linalg.norm(v)


def _fmt(p: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in np.asarray(p) + 0.0) + ")"


def _point_segment_distance(p: np.ndarray, S: np.ndarray, E: np.ndarray):
    """Distances from p (3,) to segments S->E (n, 3) and the projections (n, 3)."""
    d = E - S
    L2 = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - S, d) / L2, 0.0, 1.0)
    proj = S + t[:, None] * d
    return np.linalg.norm(p - proj, axis=1), proj


def _check_request(req: EdgeRequest, path) -> None:
    """The request's id is a string and its points are finite (3,) vectors."""
    if req.edge_id is not None and not isinstance(req.edge_id, str):
        raise InputError(f"edge '{req.label}': the edge id must be text", path)
    for name, pt in (("start", req.start), ("end", req.end)):
        if pt is None:
            continue
        try:
            a = np.asarray(pt, dtype=float)
        except (TypeError, ValueError):
            a = np.full(1, np.nan)
        if a.shape != (3,) or not np.all(np.isfinite(a)) or np.abs(a).max() > MAX_COORD_MM:
            raise InputError(
                f"edge '{req.label}': {name} must be three finite coordinates within "
                f"±{MAX_COORD_MM:g} mm",
                path,
            )


class _EdgeIndex:
    """The mesh's feature edges by id and as endpoint arrays S, E (n, 3), built once."""

    def __init__(self, edges):
        self.edges = edges
        self.by_id = {e.id: e for e in edges}
        self.S = np.array([e.start for e in edges])
        self.E = np.array([e.end for e in edges])


def _locate(
    req: EdgeRequest, index: _EdgeIndex, tol: float, path
) -> tuple[FeatureEdge, np.ndarray, np.ndarray]:
    edges = index.edges
    if req.edge_id is not None:
        edge = index.by_id.get(req.edge_id.strip().upper())
        if edge is None:
            span = f"E1..E{len(edges)}" if edges else "none"
            raise InputError(
                f"edge '{req.label}': id '{req.edge_id}' is not a feature edge of the STL "
                f"(its ids: {span}; see rmp edges)",
                path,
            )
        return edge, edge.start.copy(), edge.end.copy()
    if req.start is None or req.end is None:
        raise InputError(f"edge '{req.label}': give an Edge id or both Start and End", path)
    S, E = index.S, index.E
    ds, ps = _point_segment_distance(np.asarray(req.start, float), S, E)
    de, pe = _point_segment_distance(np.asarray(req.end, float), S, E)
    worst = np.maximum(ds, de)
    best = int(np.argmin(worst))
    if worst[best] > tol:
        raise InputError(
            f"edge '{req.label}': no feature edge of the STL runs through start "
            f"{_fmt(req.start)} and end {_fmt(req.end)} within {tol:g} mm (nearest is "
            f"{edges[best].id} at {worst[best]:.3f} mm; see rmp edges)",
            path,
        )
    edge = edges[best]
    start, end = ps[best], pe[best]
    for pt in (start, end):
        for v in (edge.start, edge.end):
            if np.linalg.norm(pt - v) <= tol:
                pt[:] = v
    return edge, start, end


def _face_normal(req: EdgeRequest, edge: FeatureEdge, path) -> np.ndarray:
    normals = edge.normals
    if req.face is None:
        if len(normals) == 1:
            return normals[0].copy()
        raise InputError(
            f"edge '{req.label}' ({edge.id}) borders {len(normals)} faces with normals "
            + " and ".join(_fmt(n) for n in normals)
            + "; name the machined face (MachinedFace)",
            path,
        )
    want = parse_face(req.face, f"edge '{req.label}'", path)
    dots = normals @ want
    order = np.argsort(-dots)
    best = int(order[0])
    if dots[best] < np.cos(np.radians(FACE_MATCH_MAX_DEG)):
        raise InputError(
            f"edge '{req.label}' ({edge.id}): no adjacent face faces '{req.face}' (normals "
            + " and ".join(_fmt(n) for n in normals)
            + ")",
            path,
        )
    if len(order) > 1 and dots[best] - dots[int(order[1])] < 1e-6:
        raise InputError(
            f"edge '{req.label}' ({edge.id}): machined face '{req.face}' is ambiguous between "
            + " and ".join(_fmt(n) for n in normals),
            path,
        )
    return normals[best].copy()


def select_edges(
    edges: tuple[FeatureEdge, ...],
    requests: list[EdgeRequest],
    tol_mm: float = DEFAULT_SNAP_TOL_MM,
    path: str | PathLike | None = None,
    warnings: list[str] | None = None,
) -> tuple[SelectedEdge, ...]:
    """Resolve ``requests`` against the mesh's feature ``edges`` (rules in the module docstring).

    Raises
    ------
    InputError
        No or unknown edge, more than :data:`MAX_PATH_EDGES` edges, a tolerance that is not a
        positive number, a point that is not three finite coordinates or lies off the mesh
        edges, a sliver that cannot be merged (:func:`~rmp.product.contour.merge_slivers`), a
        duplicate, edges that do not join, or a change of tool axis between consecutive edges
        (``path`` = the job file).

    Selected edges no longer than ``tol_mm`` (slivers) are merged into their neighbours; each
    merge appends a line to ``warnings``.
    """
    if not requests:
        raise InputError("the machining path selects no edges", path)
    if len(requests) > MAX_PATH_EDGES:
        raise InputError(
            f"the machining path has {len(requests)} edges, more than the limit of "
            f"{MAX_PATH_EDGES}",
            path,
        )
    if not edges:
        raise InputError("the STL has no feature edges to machine", path)
    if not (isinstance(tol_mm, int | float) and np.isfinite(tol_mm) and tol_mm > 0):
        raise InputError(f"snap tolerance must be a positive number of mm, got {tol_mm!r}", path)
    for req in requests:
        _check_request(req, path)
    index = _EdgeIndex(edges)
    located: list[SelectedEdge | Sliver] = []
    for req in requests:
        edge, start, end = _locate(req, index, tol_mm, path)
        if req.reverse:
            start, end = end, start
        if np.linalg.norm(end - start) <= tol_mm:
            located.append(Sliver(req.label, edge.id, start, end))
            continue
        normal = _face_normal(req, edge, path)
        located.append(SelectedEdge(req.label, edge.id, start, end, normal))
    out: list[SelectedEdge] = merge_slivers(located, tol_mm, path, warnings)

    starts = np.array([a.start for a in out])  # (n, 3)
    ends = np.array([a.end for a in out])
    for i, a in enumerate(out[1:], start=1):  # against every earlier edge, vectorised
        same = (np.linalg.norm(starts[:i] - a.start, axis=1) <= tol_mm) & (
            np.linalg.norm(ends[:i] - a.end, axis=1) <= tol_mm
        )
        swapped = (np.linalg.norm(ends[:i] - a.start, axis=1) <= tol_mm) & (
            np.linalg.norm(starts[:i] - a.end, axis=1) <= tol_mm
        )
        hit = np.flatnonzero(same | swapped)
        if hit.size:
            b = out[int(hit[0])]
            raise InputError(
                f"edge '{a.label}' selects the same edge as '{b.label}' ({a.edge_id})", path
            )

    joined = [out[0]]
    cos_axis = np.cos(np.radians(TOOL_AXIS_TOL_DEG))
    for prev, cur in zip(out[:-1], out[1:], strict=True):
        gap = float(np.linalg.norm(cur.start - prev.end))
        if gap > tol_mm:
            hint = ""
            if np.linalg.norm(cur.end - prev.end) <= tol_mm:
                hint = f" (reverse '{cur.label}'?)"
            elif np.linalg.norm(cur.start - prev.start) <= tol_mm:
                hint = f" (reverse '{prev.label}'?)"
            raise InputError(
                f"edges '{prev.label}' and '{cur.label}' do not join: '{prev.label}' ends at "
                f"{_fmt(prev.end)}, '{cur.label}' starts at {_fmt(cur.start)} "
                f"({gap:.3f} mm apart){hint}",
                path,
            )
        if float(prev.tool_axis @ cur.tool_axis) < cos_axis:
            ang = np.degrees(np.arccos(np.clip(prev.tool_axis @ cur.tool_axis, -1, 1)))
            raise InputError(
                f"edges '{prev.label}' and '{cur.label}' have different tool axes "
                f"{_fmt(prev.tool_axis)} and {_fmt(cur.tool_axis)} ({ang:.2f} deg apart); "
                "consecutive edges must be machined about one common tool axis",
                path,
            )
        # make the junction exact (Algorithm 1 is continuous in position there): the midpoint
        # of the gap, so an unselected sliver between the edges collapses like a selected one
        mid = 0.5 * (joined[-1].end + cur.start)
        joined[-1] = dataclasses.replace(joined[-1], end=mid)
        joined.append(dataclasses.replace(cur, start=mid.copy()))
    return tuple(joined)
