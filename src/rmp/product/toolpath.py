"""The tool-centre path: the selected edges compensated by the tool radius, split into segments.

In the plane normal to the tool axis z, edge e has the direction x_e and the normal
y_e = z × x_e; the process's Y offset d puts the cutter centre at ``p + d·y_e`` (d > 0: left of
the feed, seen against the tool axis). At a vertex where edge a meets edge b the path turns by
θ (signed about z):

* ``|θ| < SmoothAngle`` — *smooth*: the vertex moves by d along the bisector normal
  ``(y_a + y_b)/|y_a + y_b|`` (the vertices of a tessellated arc land exactly on the offset
  circle) and the product frame's x is the bisector tangent there; the edges stay one segment;
* ``d·θ < 0`` — *outside* corner: an arc of radius |d| about the vertex from ``V + d·y_a`` to
  ``V + d·y_b``, sampled so its chords stay within ``ChordTolerance``; tangent-continuous, so
  the edges stay one segment;
* ``d·θ > 0`` — *inside* corner: both offset edges are trimmed at their intersection
  ``V + d·(y_a + y_b)/(1 + cos θ)`` (the offset polygon); the path has a sharp corner there,
  turned in place (a new segment starts);
* ``d = 0`` (a slot) — a sharp vertex (a new segment) unless smooth.

Open ends keep the plain offset of their edge. A closed path (last point = first) treats its
closing vertex like the others (an outside one gets its arc at the end of the path).

Path units: a piece weighs its length in units of ``L_s / l`` (``L_s`` the longest segment) or its
turn in degrees, whichever is more; a segment of weight W has ``l · max(1, round(W / l))`` units
(a straight edge keeps Algorithm 1's l), its knots at the cumulated weights; the motion
programs every knot between the grid rows as well (:func:`rmp.motion.build.rmp_states`), so the
LIN points stay within the chord tolerance whatever the grid step.

An offset that reverses or vanishes (a fillet tighter than the cutter, an edge too short between
two inside corners) is bad input (:class:`OffsetError`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from rmp.errors import InputError
from rmp.median import median
from rmp.product.model import ProductModel, edge_rotation
from rmp.tolerances import (
    CLOSED_PATH_MM,
    OFFSET_MIN_MM,
    OFFSET_PIECE_MIN_MM,
    SIDE_PROBE_MARGIN_MM,
    UNIT_COUNT_TOL,
)

SMOOTH, SHARP, OUTSIDE, INSIDE = "smooth", "sharp", "outside", "inside"
#: Path units per degree of the frame's turn on an arc or a smooth chain (at least).
TURN_PER_UNIT_DEG = 1.0
#: Default ``SmoothAngle`` (deg): vertices turning less join their edges into one segment.
DEFAULT_SMOOTH_ANGLE_DEG = 10.0
#: Default ``ChordTolerance`` (mm): largest chord error of the programmed arcs.
DEFAULT_CHORD_TOL_MM = 0.01
#: Most turn of the product frame along one segment (a smooth chain is split at the vertex
#: that reaches it): δα is an interval, so a segment's rotations cannot wrap round; the turn in
#: place at a segment start can.
MAX_SEGMENT_TURN_RAD = np.pi


class OffsetError(InputError):
    """The tool-radius offset cannot be followed: too tight a fillet or corner, or the wrong
    side of the material (``rmp inspect`` reports it as a warning)."""


@dataclass
class _Segment:
    """Knots of one segment while it is built: points, frames (x the tangent), and whether each
    piece (from knot i to i + 1) is an arc sample."""

    points: list = field(default_factory=list)
    frames: list = field(default_factory=list)
    arc: list = field(default_factory=list)
    edges: list = field(default_factory=list)

    def add(self, p, R, arc_piece: bool = False) -> None:
        if self.points:
            self.arc.append(arc_piece)
        self.points.append(np.asarray(p, float))
        self.frames.append(np.asarray(R, float))


def turning_angles(R: np.ndarray, closed: bool) -> np.ndarray:
    """Signed turn θ (rad) about the tool axis at every vertex, shape (n - 1,) (+1 if closed):
    vertex j joins edge j to edge j + 1 (the closing vertex joins edge n - 1 to edge 0)."""
    a = R if closed else R[:-1]
    b = np.roll(R, -1, axis=0) if closed else R[1:]
    xa, xb, za = a[:, :, 0], b[:, :, 0], a[:, :, 2]
    return np.arctan2(np.sum(np.cross(xa, xb) * za, axis=-1), np.sum(xa * xb, axis=-1))


def vertex_kinds(theta: np.ndarray, d: float, smooth_rad: float) -> np.ndarray:
    """Kind of every vertex (see the module docstring) from its turn θ (m,) and the offset d."""
    kinds = np.where(d * theta < 0, OUTSIDE, INSIDE).astype(object)
    if abs(d) < OFFSET_MIN_MM:
        kinds[:] = SHARP
    kinds[np.abs(theta) < smooth_rad] = SMOOTH
    return kinds


def _vertex_points(V, Ra, Rb, theta, kinds, d):
    """Offset points (m, 3) at the end of edge a and the start of edge b of every vertex."""
    ya, yb = Ra[:, :, 1], Rb[:, :, 1]
    bis = ya + yb
    bis = bis / np.linalg.norm(bis, axis=-1, keepdims=True)
    trim = (ya + yb) / (1.0 + np.cos(theta))[:, None]
    end_a, start_b = V + d * ya, V + d * yb
    smooth = (kinds == SMOOTH)[:, None]
    inside = (kinds == INSIDE)[:, None]
    end_a = np.where(smooth, V + d * bis, np.where(inside, V + d * trim, end_a))
    start_b = np.where(smooth, V + d * bis, np.where(inside, V + d * trim, start_b))
    if abs(d) < OFFSET_MIN_MM:
        end_a, start_b = V.copy(), V.copy()
    return end_a, start_b


def _arc(V, Ra, theta, d, chord_tol_mm):
    """Knots (points (s, 3), tangents (s, 3)) of the arc round an outside vertex, without its
    first knot; the chords of the ``s`` pieces stay within ``chord_tol_mm`` of the arc."""
    r = abs(d)
    half = np.arccos(max(-1.0, 1.0 - chord_tol_mm / r)) if chord_tol_mm < 2 * r else np.pi / 2
    s = max(1, int(np.ceil(abs(theta) / (2 * half) - UNIT_COUNT_TOL)))
    phi = theta * np.arange(1, s + 1) / s
    x0, y0 = Ra[:, 0], Ra[:, 1]
    x = np.cos(phi)[:, None] * x0 + np.sin(phi)[:, None] * y0
    z = Ra[:, 2]
    return V + d * np.cross(z, x), x


def _names(labels, ids, a: int, b: int) -> tuple[str, str]:
    if a == b:
        return labels[a], ids[a]
    return f"{labels[a]}–{labels[b]}", f"{ids[a]}–{ids[b]}"


def _check_fillets(lengths, theta, kinds, d, labels, path) -> None:
    """A run of smooth vertices turning towards the cutter is a fillet: its radius (chord /
    (2 sin(θ/2)) at its vertices, the median) must be at least the tool radius |d|."""
    r = abs(d)
    if r < OFFSET_MIN_MM:
        return
    n = len(lengths)
    m = len(theta)
    concave = (kinds == SMOOTH) & (d * theta > 0)
    j = 0
    while j < m:
        if not concave[j]:
            j += 1
            continue
        j1 = j
        while j1 + 1 < m and concave[j1 + 1]:
            j1 += 1
        idx = np.arange(j, j1 + 1)
        chord = 0.5 * (lengths[idx % n] + lengths[(idx + 1) % n])
        radius = median(chord / (2 * np.sin(np.abs(theta[idx]) / 2)))
        if radius < r:
            first, last = labels[j % n], labels[(j1 + 1) % n]
            raise OffsetError(
                f"fillet at edges '{first}'–'{last}' has radius {radius:.3g} mm, smaller than "
                f"the tool radius {r:g} mm: use a cutter of at most {2 * radius:.3g} mm diameter "
                "or machine the fillet with a separate path",
                path,
            )
        j = j1 + 1


def _check_pieces(starts, ends, R, lengths, trims, labels, ids, d, path) -> None:
    """Every offset edge must keep a positive length along its direction; ``trims`` (n,) is
    the sum of ``tan(|θ|/2)`` of its inside corners (the offset edge is ``|d|·trims`` shorter)."""
    along = np.sum((ends - starts) * R[:, :, 0], axis=-1)
    bad = np.flatnonzero(along <= OFFSET_PIECE_MIN_MM)
    if bad.size == 0:
        return
    e = int(bad[0])
    dmax = 2 * lengths[e] / trims[e] if trims[e] > 0 else 0.0
    raise OffsetError(
        f"edge '{labels[e]}' ({ids[e]}) is {lengths[e]:.3g} mm long, too short for the tool "
        f"radius {abs(d):g} mm between its inside corners (the offset path reverses there): "
        f"use a cutter of at most {dmax:.3g} mm diameter",
        path,
    )


def tool_centre_path(
    S: np.ndarray,
    E: np.ndarray,
    axes: np.ndarray,
    edge_ids: tuple[str, ...],
    labels: tuple[str, ...],
    l: int = 100,
    offset_mm: float = 0.0,
    smooth_angle_deg: float = DEFAULT_SMOOTH_ANGLE_DEG,
    chord_tol_mm: float = DEFAULT_CHORD_TOL_MM,
    path=None,
) -> ProductModel:
    """The product model on the tool-centre path of edges ``S → E`` (n, 3) with tool axes
    ``axes`` (n, 3), robot base frame, mm (rules in the module docstring).

    Raises
    ------
    OffsetError
        A fillet tighter than the cutter, or an edge too short between two inside corners.
    """
    S, E, axes = (np.asarray(a, float) for a in (S, E, axes))
    n = len(S)
    d = float(offset_mm) if abs(offset_mm) >= OFFSET_MIN_MM else 0.0
    R = edge_rotation(E - S, axes)
    closed = n > 2 and float(np.linalg.norm(E[-1] - S[0])) <= CLOSED_PATH_MM
    theta = turning_angles(R, closed)
    kinds = vertex_kinds(theta, d, np.radians(smooth_angle_deg))
    m = len(theta)
    Rb = np.roll(R, -1, axis=0)[:m]
    V = np.vstack([S[1:], S[:1]])[:m] if closed else S[1:]
    end_a, start_b = _vertex_points(V, R[:m], Rb, theta, kinds, d)
    lengths = np.linalg.norm(E - S, axis=1)
    _check_fillets(lengths, theta, kinds, d, labels, path)

    starts = S + d * R[:, :, 1] if d else S.copy()
    ends = E + d * R[:, :, 1] if d else E.copy()
    starts[1:] = start_b[: n - 1]
    ends[: n - 1] = end_a[: n - 1]
    if closed and kinds[-1] != OUTSIDE:
        ends[-1], starts[0] = end_a[-1], start_b[-1]
    concave = np.flatnonzero(d * theta > 0)  # vertex j ends edge j and starts edge j + 1
    trims = np.zeros(n)
    np.add.at(trims, concave, np.tan(np.abs(theta[concave]) / 2))
    np.add.at(trims, (concave + 1) % n, np.tan(np.abs(theta[concave]) / 2))
    _check_pieces(starts, ends, R, lengths, trims, labels, edge_ids, d, path)

    segments = _assemble(S, R, starts, ends, theta, kinds, d, chord_tol_mm, closed)
    return _product(segments, l, edge_ids, labels)


def _assemble(S, R, starts, ends, theta, kinds, d, chord_tol_mm, closed) -> list[_Segment]:
    """Walk the edges and vertices into segments of knots (straight knots keep the edge's own
    frame ``R[e]``; a smooth vertex gets the bisector tangent)."""
    n, m = len(S), len(theta)
    segs = [_Segment()]

    def bisector(a, b):
        return edge_rotation(R[a, :, 0] + R[b, :, 0], R[b, :, 2])

    turned = 0.0  # |turn| of the frame along the current segment, rad
    for e in range(n):
        seg = segs[-1]
        if not seg.points:
            if e > 0 and kinds[e - 1] == SMOOTH:
                seg.add(starts[e], bisector(e - 1, e))
            elif e == 0 and closed and kinds[-1] == SMOOTH:
                seg.add(starts[e], bisector(n - 1, 0))
            else:
                seg.add(starts[e], R[e])
        seg.edges.append(e)
        if e >= m:  # the open end of the path
            seg.add(ends[e], R[e])
            break
        kind = kinds[e]  # the vertex at the end of edge e
        seg.add(ends[e], bisector(e, (e + 1) % n) if kind == SMOOTH else R[e])
        turned += abs(theta[e]) if kind == SMOOTH else 0.0
        if kind == OUTSIDE:
            # the arc starts a segment: the tool may re-choose its rotation in place there
            segs.append(_Segment(edges=[e]))
            segs[-1].add(ends[e], R[e])
            pts, xs = _arc(S[(e + 1) % n], R[e], theta[e], d, chord_tol_mm)
            for p, Rx in zip(pts, edge_rotation(xs, np.broadcast_to(R[e, :, 2], xs.shape)),
                             strict=True):  # fmt: skip
                segs[-1].add(p, Rx, arc_piece=True)
            if e == n - 1:
                segs[-1].edges = [e]
            else:
                segs[-1].edges = []
            turned = abs(theta[e])
        elif (kind in (SHARP, INSIDE) or turned > MAX_SEGMENT_TURN_RAD) and e < n - 1:
            segs.append(_Segment())
            turned = 0.0
    return segs


def _product(segs: list[_Segment], l: int, edge_ids, labels) -> ProductModel:
    """ProductModel from the segments: knots, their path units and frames.

    Every piece weighs ``w = max(length / s, turn / TURN_PER_UNIT_DEG)`` units (``s = L_s / l``,
    ``L_s`` the longest segment; ``turn`` the frame's turn between its knots); a segment of weight
    W gets ``l · max(1, round(W / l))`` units, its knots at the cumulated weights. So a straight
    edge keeps Algorithm 1's l units, every segment boundary lies on a multiple of l (a row of
    any grid whose dk divides l), an arc gets a row per degree of turn at dk = 1 (the planner
    sees the frame turn there even on a coarse grid) and a chain of tiny facets costs the rows of
    its length and turn, not l per facet.
    """
    pts = [np.array(s.points) for s in segs]
    lens = [np.linalg.norm(np.diff(p, axis=0), axis=1) for p in pts]
    spacing = max(float(x.sum()) for x in lens) / l
    knots, kk, rots, segment, starts, ends, srcs = [], [], [], [], [], [], []
    k0 = 0
    for i, (s, p, ln) in enumerate(zip(segs, pts, lens, strict=True)):
        x = np.array(s.frames)[:, :, 0]
        turn = np.degrees(np.arccos(np.clip(np.sum(x[1:] * x[:-1], axis=1), -1.0, 1.0)))
        w = np.maximum(ln / spacing, turn / TURN_PER_UNIT_DEG)
        units = l * max(1, int(round(float(w.sum()) / l)))
        if len(p) == 2:
            kk.append(np.array([k0, k0 + units], float))
        else:
            c = np.concatenate([[0.0], np.cumsum(w)])
            kk.append(k0 + units * c / c[-1])
            kk[-1][-1] = k0 + units
        k0 += units
        rots.append(np.array(s.frames))
        knots.append(p)
        segment.append(np.full(len(p), i))
        starts.append(p[0])
        ends.append(p[-1])
        srcs.append(tuple(s.edges))
    ids = [_names(labels, edge_ids, s.edges[0], s.edges[-1])[1] for s in segs]
    labs = [_names(labels, edge_ids, s.edges[0], s.edges[-1])[0] for s in segs]
    K = np.concatenate(kk)
    KR = np.concatenate(rots)
    first = np.cumsum([0] + [len(p) for p in pts[:-1]])
    return ProductModel(
        np.array(starts),
        np.array(ends),
        KR[first],
        edge_ids=tuple(ids),
        l=l,
        labels=tuple(labs),
        knots_mm=np.concatenate(knots),
        knot_k=K,
        knot_rotations=KR,
        knot_segment=np.concatenate(segment),
        source_edges=tuple(srcs),
    )


def check_offset_side(mesh, selected, offset_mm: float, depth_mm: float, path=None) -> None:
    """The cutter must run on the side without material (STL frame, mm).

    For every selected edge the point just beyond the cutter centre — ``|d| + margin`` from the
    edge's middle on the offset side, half the cutting depth back along the tool axis (the
    cutter's flank) — must lie outside the workpiece (:meth:`Mesh.contains`). Slots (no
    lateral offset) and meshes that are not closed are not checked.
    """
    d = float(offset_mm)
    if abs(d) < OFFSET_MIN_MM or mesh is None or not mesh.is_watertight:
        return
    a = np.array([s.start for s in selected])
    b = np.array([s.end for s in selected])
    z = np.array([s.tool_axis for s in selected])
    R = edge_rotation(b - a, z)
    reach = np.sign(d) * (abs(d) + SIDE_PROBE_MARGIN_MM)
    probe = 0.5 * (a + b) + reach * R[:, :, 1] - 0.5 * float(depth_mm) * R[:, :, 2]
    inside = np.asarray(mesh.contains(probe), bool)
    if np.any(inside):
        e = int(np.flatnonzero(inside)[0])
        s = selected[e]
        side = "+y" if d > 0 else "-y"
        raise OffsetError(
            f"the tool-radius offset of {d:g} mm puts the cutter centre inside the material "
            f"along edge '{s.label}' ({s.edge_id}): the material is on the {side} side; use "
            f"Y_FrameConstraint {-d:g} or reverse the edge order",
            path,
        )


def build_product_model(
    selected: Sequence,
    T_base_part: np.ndarray,
    l: int = 100,
    offset_mm: float = 0.0,
    smooth_angle_deg: float = DEFAULT_SMOOTH_ANGLE_DEG,
    chord_tol_mm: float = DEFAULT_CHORD_TOL_MM,
    path=None,
) -> ProductModel:
    """Algorithm 1 from selected edges (STL frame, :class:`~rmp.product.SelectedEdge`) placed in
    the robot base by ``T_base_part`` (4, 4), on the tool-centre path of
    :func:`rmp.product.toolpath.tool_centre_path` (``offset_mm`` = the process's Y offset,
    + to the left of the machining direction seen against the tool axis)."""
    T = np.asarray(T_base_part, float)
    R, t = T[:3, :3], T[:3, 3]
    S = np.array([s.start for s in selected]) @ R.T + t
    E = np.array([s.end for s in selected]) @ R.T + t
    E[:-1] = S[1:]  # keep junctions exact after the transform
    axes = np.array([s.tool_axis for s in selected]) @ R.T
    return tool_centre_path(
        S,
        E,
        axes,
        edge_ids=tuple(s.edge_id for s in selected),
        labels=tuple(s.label for s in selected),
        l=l,
        offset_mm=offset_mm,
        smooth_angle_deg=smooth_angle_deg,
        chord_tol_mm=chord_tol_mm,
        path=path,
    )
