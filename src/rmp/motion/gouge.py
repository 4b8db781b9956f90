"""Gouge check: the cutter and its shank against the workpiece mesh along the whole motion.

The tool, its planned engagement strip and its poses along the motion are
:mod:`rmp.motion.tool_sweep`'s. Material inside the tool but outside the strip is a gouge.

The test runs from the mesh's side (:func:`find_gouge`): the motion is sampled so that no point
of the tool moves more than ``GOUGE_SAMPLE_MM`` between two poses
(:func:`~rmp.motion.tool_sweep.sweep`), the workpiece surface near the swept tool is sampled at
that spacing (:class:`SurfaceSamples`), and a surface point inside a pose's tool but outside its
strip is a gouge. Material inside the tool crosses the surface there, unless the tool starts
buried whole: the top of the shank at the first pose inside the part (the mesh's containment
test).

The poses are judged in chunks of ``CHUNK_POSES``, in order, and the first gouging chunk names
the gouge; most chunks are left out before that, all at once
(:mod:`rmp.motion.gouge_pruning`). The verdict and the gouge are those of testing every chunk
(the chunk-by-chunk oracle of the tests). From the workpiece mesh only ``vertices``, ``faces``,
``bounds`` and ``contains`` are used; the surface near the tool is clipped and subdivided in
numpy (:mod:`rmp.motion.triangles`), so a check does not import trimesh.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rmp.errors import InputError
from rmp.job.model import Job
from rmp.motion.build import RmpStates, feed_frames_of, lift
from rmp.motion.gouge_pruning import _gouging_chunks
from rmp.motion.kinds import KIND_DTYPE, MotionKind
from rmp.motion.tool_sweep import (
    CHUNK_POSES,
    MAX_POSES,
    Strip,
    Swept,
    ToolSolid,
    _boxes,
    _penetration,
    sweep,
)
from rmp.motion.triangles import (
    barycentric_grid,
    boxes_meet,
    clip_to_box,
    ragged,
    subdivide_to_size,
)
from rmp.process import feed_frame
from rmp.rmpspace import RmpSpace
from rmp.tolerances import GOUGE_SAMPLE_MM, GOUGE_TOL_MM

__all__ = [
    "CHUNK_POSES",
    "MAX_POSES",
    "MAX_SAMPLES",
    "Gouge",
    "GougeCheckTooLarge",
    "Strip",
    "Swept",
    "SurfaceSamples",
    "ToolSolid",
    "check_gouges",
    "feed_frames_along",
    "find_gouge",
    "gouge_message",
    "motion_gouge",
    "nominal_gouge_warning",
    "nominal_motion",
    "sweep",
]

#: The surface near the tool is found run by run of this many chunks' boxes, then box by box.
CULL_RUN = 16

#: The surface near the tool is cut into triangles of at most this many sample spacings.
COARSE_STEPS = 8

MAX_SAMPLES = 3_000_000


class GougeCheckTooLarge(Exception):
    """The motion or the surface near it is too large to check at a spacing finer than the
    cutter radius; ``spacing_mm`` is the spacing it would need."""

    def __init__(self, spacing_mm: float):
        super().__init__(f"{spacing_mm:.3g} mm")
        self.spacing_mm = spacing_mm


@dataclass(frozen=True)
class Gouge:
    """The first gouge of a motion: the move (``seg`` → ``seg + 1`` at ``t``), which part of the
    tool, how deep the material reaches into it beyond the strip (NaN: the tool is buried), and
    the surface point (part frame, mm)."""

    seg: int
    t: float
    part: str
    depth_mm: float
    point_mm: np.ndarray


def _overlapping(lo_t: np.ndarray, hi_t: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Indices (sorted) of the boxes ``lo_t, hi_t (F, 3)`` that meet any of the boxes
    ``lo, hi (B, 3)``: tested against the bounding boxes of runs of ``CULL_RUN`` consecutive
    boxes first, then against the boxes of the runs they meet."""
    near = np.flatnonzero(boxes_meet(lo_t, hi_t, lo.min(axis=0), hi.max(axis=0)))
    if near.size == 0:
        return near
    starts = np.arange(0, lo.shape[0], CULL_RUN)
    rlo, rhi = np.minimum.reduceat(lo, starts), np.maximum.reduceat(hi, starts)
    t, run = np.nonzero(boxes_meet(lo_t[near, None], hi_t[near, None], rlo[None], rhi[None]))
    owner, i = ragged(np.minimum(CULL_RUN, lo.shape[0] - starts[run]))
    t, box = t[owner], starts[run[owner]] + i
    return near[np.unique(t[boxes_meet(lo_t[near[t]], hi_t[near[t]], lo[box], hi[box])])]


def _near_triangles(mesh, lo, hi, step_mm: float):
    """The surface near the boxes ``lo, hi (B, 3)`` as small triangles (F, 3, 3) and the
    sample spacing (``step_mm``, or coarser so that at most ``MAX_SAMPLES`` are taken).

    The triangles whose bounding box meets a box, clipped to the boxes' common bounding box
    (:func:`~rmp.motion.triangles.clip_to_box`) and subdivided
    (:func:`~rmp.motion.triangles.subdivide_to_size`) to edges of at most ``COARSE_STEPS``
    spacings. Uses only the mesh's ``vertices`` and ``faces``.
    """
    vertices, faces = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, int)
    tri = vertices[faces]
    near = _overlapping(tri.min(axis=1), tri.max(axis=1), lo, hi)
    if near.size == 0:
        return np.zeros((0, 3, 3)), step_mm
    tri = clip_to_box(tri[near], lo.min(axis=0), hi.max(axis=0))
    if tri.shape[0] == 0:
        return np.zeros((0, 3, 3)), step_mm
    # halving the edges down to c = COARSE_STEPS·step makes at most 4·(ℓ/c)² triangles of a
    # triangle of longest edge ℓ, each with a grid of (n + 1)(n + 2)/2 samples (n = COARSE_STEPS)
    longest2 = (np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2) ** 2).max(axis=1).sum()
    grid = (COARSE_STEPS + 1) * (COARSE_STEPS + 2) / 2
    bound = np.sqrt(4.0 * grid * longest2 / (COARSE_STEPS**2 * MAX_SAMPLES))
    step_mm = max(step_mm, float(bound))
    return subdivide_to_size(tri, COARSE_STEPS * step_mm, max_iter=60), step_mm


class SurfaceSamples:
    """The workpiece surface near the boxes ``lo, hi (B, 3)`` of a swept tool: the small
    triangles ``(F, 3, 3)`` of :func:`_near_triangles` (edges ≤ ``COARSE_STEPS`` × ``step_mm``)
    sampled on a barycentric grid every ``step_mm``, hashed by their centroid's cell so that
    :meth:`points_in` finds the samples in a box.
    """

    def __init__(self, small: np.ndarray, step_mm: float, lo, hi):
        self.step_mm, self.coarse_mm = step_mm, COARSE_STEPS * step_mm
        self.small, self._points, self.order = np.zeros((0, 3, 3)), np.zeros((0, 1, 3)), None
        if small.shape[0] == 0:
            return
        self.origin = small.reshape(-1, 3).min(axis=0)
        self.shape = np.floor((small.reshape(-1, 3).max(axis=0) - self.origin) / self.cell) + 1
        keys = self._key(np.floor((small.mean(axis=1) - self.origin) / self.cell))
        used = np.isin(keys, self._cells_of_boxes(lo, hi))
        self.small, keys = small[used], keys[used]
        self._points = None
        self.order = np.argsort(keys, kind="stable")
        self.keys = keys[self.order]

    @property
    def cell(self) -> float:
        return 2.0 * self.coarse_mm

    @property
    def points(self) -> np.ndarray:
        """The samples (F, G, 3) of the small triangles (edges ≤ COARSE_STEPS spacings)."""
        if self._points is None:
            self._points = barycentric_grid(self.small, COARSE_STEPS)
        return self._points

    def _key(self, cells: np.ndarray) -> np.ndarray:
        nx, ny, _ = self.shape.astype(np.int64)
        c = cells.astype(np.int64)
        return (c[..., 2] * ny + c[..., 1]) * nx + c[..., 0]

    def _cells(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Keys of the cells holding the centroids of triangles that may overlap a box."""
        a = np.clip(np.floor((lo - self.coarse_mm - self.origin) / self.cell), 0, self.shape - 1)
        b = np.clip(np.floor((hi + self.coarse_mm - self.origin) / self.cell), 0, self.shape - 1)
        axes = [np.arange(a[i], b[i] + 1) for i in range(3)]
        return self._key(np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3))

    def _cells_of_boxes(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """:meth:`_cells` of many boxes ``lo, hi (B, 3)`` at once (keys, repeats included)."""
        top = self.shape - 1
        a = np.clip(np.floor((lo - self.coarse_mm - self.origin) / self.cell), 0, top)
        b = np.clip(np.floor((hi + self.coarse_mm - self.origin) / self.cell), 0, top)
        d = (b - a + 1).astype(np.int64)
        box, i = ragged(np.prod(d, axis=1))
        d = d[box]
        c = a[box] + np.stack([i // (d[:, 1] * d[:, 2]), i // d[:, 2] % d[:, 1], i % d[:, 2]], 1)
        return self._key(c)

    def points_in(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The sample points in the box ``lo, hi (3,)``: (n, 3)."""
        if self.order is None:
            return np.zeros((0, 3))
        keys = self._cells(lo, hi)
        left = np.searchsorted(self.keys, keys, "left")
        right = np.searchsorted(self.keys, keys, "right")
        tri = [self.order[i:j] for i, j in zip(left, right, strict=True) if j > i]
        if not tri:
            return np.zeros((0, 3))
        P = self.points[np.concatenate(tri)].reshape(-1, 3)
        x, y, z = P.T
        keep = (x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1])
        return P[keep & (z >= lo[2]) & (z <= hi[2])]


def _buried(mesh, sw: Swept, solid: ToolSolid) -> bool:
    """The tool starts inside the workpiece: the top of its shank at the first pose (the mesh's
    containment test). Later poses cannot get there unnoticed: the surface they cross on the
    way lies inside the shank of a pose, sampled no more than a spacing apart."""
    top = sw.tip[:1] - solid.length_mm * sw.axis[:1]
    lo, hi = mesh.bounds
    return bool(np.all((top >= lo) & (top <= hi)) and mesh.contains(top)[0])


def _chunk_gouge(sw, b, box, surface, solid, strip, a_p, tol) -> Gouge | None:
    """The first gouge of chunk ``b`` (its box ``lo, hi (3,)``): the deepest surface sample at
    its first gouging pose."""
    P = surface.points_in(*box)
    if P.size == 0:
        return None
    j = np.arange(b * CHUNK_POSES, min((b + 1) * CHUNK_POSES, sw.tip.shape[0]))
    pose, n, depth, h, h_ref = _penetration(sw, j, P, solid, strip, tol)
    if pose.size == 0:
        return None
    at = pose == pose.min()
    w = int(np.argmax(np.where(at, depth, -np.inf)))
    short = sw.cutting[pose[w]] and solid.flute_mm < h_ref[w] <= a_p + tol
    part = "shank" if h[w] > solid.flute_mm or short else "cutter"
    at = int(pose[w])
    return Gouge(int(sw.seg[at]), float(sw.t[at]), part, float(depth[w]), P[n[w]])


def find_gouge(
    mesh,
    sw: Swept,
    solid: ToolSolid,
    strip: Strip,
    step_mm: float = GOUGE_SAMPLE_MM,
    tol_mm: float = GOUGE_TOL_MM,
) -> Gouge | None:
    """The first gouge of the swept tool ``sw`` in the workpiece ``mesh`` (None: no gouge).

    Raises GougeCheckTooLarge when the motion or the surface near it needs a spacing coarser
    than the cutter radius (``MAX_POSES``, ``MAX_SAMPLES``).

    Only the flutes cut: the strip ends at the flute length when a_p is deeper, and material
    of the strip above the flutes is the shank's gouge. The poses are tested in chunks of
    ``CHUNK_POSES`` against the surface samples in the chunk's box; the chunks that cannot
    gouge are left out first (:func:`_gouging_chunks`), so the first gouging chunk and its
    gouge are those of testing every chunk in order.
    """
    a_p = strip.depth_mm
    strip = replace(strip, depth_mm=min(a_p, solid.flute_mm))
    lo, hi = _boxes(sw, solid, tol_mm)
    small, surface_step = _near_triangles(mesh, lo, hi, step_mm)
    if max(surface_step, sw.step_mm) > solid.radius_mm:
        raise GougeCheckTooLarge(max(surface_step, sw.step_mm))
    surface = SurfaceSamples(small, surface_step, lo, hi)
    if _buried(mesh, sw, solid):
        top = sw.tip[0] - solid.length_mm * sw.axis[0]
        return Gouge(int(sw.seg[0]), float(sw.t[0]), "shank", np.nan, top)
    if surface.order is None:
        return None
    for b in _gouging_chunks(sw, solid, strip, surface.small, tol_mm, COARSE_STEPS):
        g = _chunk_gouge(sw, b, (lo[b], hi[b]), surface, solid, strip, a_p, tol_mm)
        if g is not None:
            return g
    return None


def motion_gouge(job: Job, T_base_tcp, kind, R_base_feed) -> Gouge | None:
    """The first gouge of a motion of the job (frames in the robot base, (N, 4, 4) and
    (N, 3, 3); kinds (N,)) in the job's workpiece mesh; None without a mesh or a gouge."""
    if job.mesh is None:
        return None
    T_part_base = np.linalg.inv(job.T_base_part)
    T = T_part_base @ np.asarray(T_base_tcp, float)
    R = T_part_base[:3, :3] @ np.asarray(R_base_feed, float)
    solid = ToolSolid.of_job(job)
    return find_gouge(job.mesh, sweep(T, kind, R, solid), solid, Strip.of_job(job))


def _where(job: Job, g: Gouge, kind, edge, k) -> str:
    """``during the plunge to edge 1 ('AB'), k 0`` for the move of a gouge."""
    a, b = g.seg, g.seg + 1
    near = b if (g.t >= 0.5 or edge[a] < 0) and edge[b] >= 0 else a
    what = str(kind[b])
    if edge[near] < 0:
        return f"during the {what}"
    m = int(edge[near])
    ids = job.product.labels or job.product.edge_ids
    label = f" ({ids[m]!r})" if m < len(ids) else ""
    k_at = float(k[a] + g.t * (k[b] - k[a])) if np.isfinite(k[a] + k[b]) else float(k[near])
    return f"at edge {m + 1}{label}, k {round(k_at, 1):g} ({what})"


def gouge_message(job: Job, g: Gouge, where: str) -> str:
    """The one-line report of a gouge with what to do about it."""
    solid, strip = ToolSolid.of_job(job), Strip.of_job(job)
    deep = "buried in it" if not np.isfinite(g.depth_mm) else f"{g.depth_mm:.2g} mm deep"
    text = f"gouge: the {g.part} enters the workpiece {where} ({deep}); "
    if g.part == "shank":
        return text + (
            f"the shank (diameter {2 * solid.shank_radius_mm:g} mm above the {solid.flute_mm:g} "
            "mm of flutes) reaches the part: use a cutter with longer flutes or a slimmer shank "
            "(tool file [cutter] length_mm, shank_diameter_mm; cell Cutter Length, ShankDiameter)"
        )
    return text + (
        f"the cutter meets material outside the planned strip (a_p {strip.depth_mm:g} mm, band "
        f"{strip.v_lo_mm:g} … {strip.v_hi_mm:g} mm beside the tool centre): check the process "
        "frame's X/Y/Z offsets against the part, DeepCut and RadialEngagement"
    )


def check_gouges(job: Job, motion) -> None:
    """Raise InputError (exit 2) naming the edge and k of the first gouge of ``motion``
    (a :class:`~rmp.motion.build.Motion`). A motion too large to check (tens of metres of path,
    see :class:`GougeCheckTooLarge`; ``rmp inspect`` warns of it) passes unchecked."""
    try:
        g = motion_gouge(job, motion.T_base_tcp, motion.kind, motion.R_base_feed)
    except GougeCheckTooLarge:
        return
    if g is not None:
        where = _where(job, g, motion.kind, motion.edge, motion.k)
        raise InputError(gouge_message(job, g, where), job.path)


def nominal_motion(job: Job, space: RmpSpace, dk: float = 1.0):
    """The motion at δα = 0 without planning (``rmp inspect``): frames (N, 4, 4), kinds (N,),
    edges (N,), k (N,) and feed frames (N, 3, 3), in the robot base frame.

    The tool-centre path (Eq. 7 on the product model, its arcs and smooth chains included)
    every ``dk`` and at every knot, and the approach, plunge and retract moves; a turn in place
    at a sharp vertex does not move the cutter's solid, so it adds no pose.
    """
    prod = space.product
    k = np.arange(0.0, float(prod.k_max), dk)
    k = np.unique(np.concatenate([k, np.asarray(prod.knot_k, float), [float(prod.k_max)]]))
    edge = np.asarray(prod.edge_of(k), int)
    kinds = np.full(k.size, MotionKind.path.value, KIND_DTYPE)
    st = RmpStates(k, np.zeros(k.size), np.zeros(k.size), kinds, edge)
    T_path = space.transform(st.k, st.dalpha_deg)
    R_feed = feed_frames_of(space, st, T_path)
    up = job.cell.approach_mm
    T = np.concatenate([lift(T_path[0], up)[None], T_path, lift(T_path[-1], up)[None]])
    kind = np.concatenate([[MotionKind.approach.value], st.kind, [MotionKind.retract.value]])
    kind = kind.astype(KIND_DTYPE)
    kind[1] = MotionKind.plunge.value
    R_feed = np.concatenate([R_feed[:1], R_feed, R_feed[-1:]])
    edge = np.concatenate([[-1], st.edge, [-1]])
    return T, kind, edge, np.concatenate([[np.nan], st.k, [np.nan]]), R_feed


def nominal_gouge_warning(job: Job) -> str | None:
    """The gouge of the job's nominal motion (:func:`nominal_motion`) as a warning text, or
    None (``rmp inspect``: a cheap look before planning)."""
    T, kind, edge, k, R_feed = nominal_motion(job, RmpSpace.from_job(job))
    try:
        g = motion_gouge(job, T, kind, R_feed)
    except GougeCheckTooLarge as exc:
        return (
            f"gouge check skipped: the motion or the part near it would need samples "
            f"{exc.spacing_mm:.3g} mm apart, more than the cutter radius (is the unit right?)"
        )
    if g is None:
        return None
    where = _where(job, g, kind, edge, k)
    return gouge_message(job, g, where) + " (δα = 0, before planning)"


def feed_frames_along(T_tcp: np.ndarray) -> np.ndarray:
    """Feed frames (N, 3, 3) of a sequence of TCP frames ``T_tcp (N, 4, 4)`` read from the
    motion itself (``rmp verify``): x the direction to the next point made orthogonal to the
    tool axis; a point that moves along the axis only or not at all (a plunge, a turn in place)
    keeps the feed of the move before it (the first ones take the first real feed)."""
    T = np.asarray(T_tcp, float)
    z = T[:, :3, 2]
    d = np.diff(T[:, :3, 3], axis=0)
    d = np.concatenate([d, d[-1:]]) if d.size else np.zeros_like(z)
    x = d - np.einsum("ij,ij->i", d, z)[:, None] * z
    moves = np.linalg.norm(x, axis=1) > 1e-6
    if not moves.any():
        x = np.cross(z, np.where(np.abs(z[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
        return feed_frame(x, z)
    last = np.maximum.accumulate(np.where(moves, np.arange(moves.size), -1))
    last = np.where(last < 0, np.flatnonzero(moves)[0], last)
    return feed_frame(x[last], z)
