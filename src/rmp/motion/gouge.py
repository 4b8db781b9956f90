"""Gouge check: the cutter and its shank against the workpiece mesh along the whole motion.

The tool solid (:class:`ToolSolid`) runs from the tip (the TCP) back along the tool axis (TCP
−z): the fluted cutter of radius r over its flute length, then the shank. The planned
engagement (:class:`Strip`) is the a_p × a_e strip in the feed frame of a cutting pose (x the
feed, z the tool axis into the work, y = z × x): height above the tip h ∈ [0, a_p] and lateral
position v in the engaged band — the whole diameter for a slot, [r − a_e, r] in climb milling
(the material on +y, :mod:`rmp.process.force`), [−r, −r + a_e] in conventional milling. Material
inside the tool but outside that strip is a gouge: the shank anywhere, the cutter above or
beside the strip, the tool during the approach. A plunge is judged against the strip of the
path point it plunges to, a retract against the one it leaves.

The test runs from the mesh's side (:func:`find_gouge`): the motion is sampled so that no point
of the tool moves more than ``GOUGE_SAMPLE_MM`` between two poses (:func:`sweep`), the workpiece
surface near the swept tool is sampled at that spacing (:class:`SurfaceSamples`), and a surface
point inside a pose's tool but outside its strip is a gouge. Material inside the tool crosses
the surface there, unless the tool starts buried whole: the top of the shank at the first pose
inside the part (the mesh's containment test).

The poses are judged in chunks of ``CHUNK_POSES``, in order, and the first gouging chunk names
the gouge; most chunks are left out before that, all at once (:func:`_gouging_chunks`): in a run
of poses whose tool and strip frames barely move (:func:`_group_starts`), a point's coordinates
in them stay within a bound of their values at the run's first pose (:func:`_pose_bounds`), so
a small triangle of the surface whose corners bound it away from every gouge of that pose
(:func:`_triangle_may_gouge`) holds none at any pose of the run; only the sample points that
survive are tested exactly. The verdict and the gouge are those of testing every chunk (the
chunk-by-chunk oracle of the tests). From the workpiece mesh only ``vertices``, ``faces``,
``bounds`` and ``contains`` are used; the surface near the tool is clipped and subdivided in
numpy (:mod:`rmp.motion.triangles`), so a check does not import trimesh.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rmp.errors import InputError
from rmp.job.model import Cutter, Job
from rmp.motion.build import RmpStates, feed_frames_of, lift
from rmp.motion.kinds import CUTTING, KIND_DTYPE, MotionKind, is_kind
from rmp.motion.triangles import clip_to_box, subdivide_to_size
from rmp.process import feed_frame
from rmp.rmpspace import RmpSpace
from rmp.tolerances import GOUGE_PRUNE_SLACK_MM, GOUGE_SAMPLE_MM, GOUGE_TOL_MM

#: Poses tested together against the surface points in their common bounding box.
CHUNK_POSES = 8
#: The poses that cannot gouge are left out in groups of consecutive poses (at most this many)
#: whose tool axis and strip frame turn by at most GROUP_TURN_MM at the tool's length, whose
#: tip and strip drift at most GROUP_DRIFT_MM along the axis or across the strip, and whose tip
#: travels at most GROUP_TRAVEL tool radii.
GROUP_POSES = 256
GROUP_TURN_MM = 0.01
GROUP_DRIFT_MM = 0.01
GROUP_TRAVEL = 4.0
#: The surface near the tool is found run by run of this many chunks' boxes, then box by box.
CULL_RUN = 16
#: Groups of poses pruned in one batch of numpy calls (bounds the memory of a long motion).
PRUNE_BATCH_GROUPS = 64
#: The surface near the tool is cut into triangles of at most this many sample spacings.
COARSE_STEPS = 8
#: At most this many checked poses and surface samples: a longer motion or a larger surface
#: near it (a part drawn in metres read as mm, say) is checked at a coarser spacing.
MAX_POSES = 50_000
MAX_SAMPLES = 3_000_000


class GougeCheckTooLarge(Exception):
    """The motion or the surface near it is too large to check at a spacing finer than the
    cutter radius; ``spacing_mm`` is the spacing it would need."""

    def __init__(self, spacing_mm: float):
        super().__init__(f"{spacing_mm:.3g} mm")
        self.spacing_mm = spacing_mm


@dataclass(frozen=True)
class ToolSolid:
    """The cutter as a solid: radius and flute length, then shank radius and stick-out (mm)."""

    radius_mm: float
    flute_mm: float
    shank_radius_mm: float
    shank_mm: float

    @classmethod
    def of_job(cls, job: Job) -> ToolSolid:
        """The cell's cutter (a cutter of the process's diameter when the cell names none)."""
        c = job.cell.cutter or Cutter("cutter", job.process.tool_diameter_mm)
        return cls(
            0.5 * float(c.diameter_mm),
            c.flute_length_mm,
            0.5 * c.shank_diameter_mm_or_default,
            c.shank_length_mm_or_default,
        )

    @property
    def length_mm(self) -> float:
        return self.flute_mm + self.shank_mm

    @property
    def reach_mm(self) -> float:
        """The largest radius of the solid."""
        return max(self.radius_mm, self.shank_radius_mm)

    def radius_at(self, h_mm: np.ndarray) -> np.ndarray:
        """Radius at heights ``h_mm (...)`` above the tip."""
        return np.where(h_mm <= self.flute_mm, self.radius_mm, self.shank_radius_mm)


@dataclass(frozen=True)
class Strip:
    """The planned engagement in the feed frame: h ∈ [0, depth], v ∈ [v_lo, v_hi] (mm)."""

    depth_mm: float
    v_lo_mm: float
    v_hi_mm: float

    @classmethod
    def of_job(cls, job: Job) -> Strip:
        """a_p and the engaged band of the process (slot, climb or conventional)."""
        proc = job.process
        r, a_e = 0.5 * proc.tool_diameter_mm, proc.radial_engagement_mm
        if proc.mode == "climb":
            return cls(proc.depth_mm, r - a_e, r)
        if proc.mode == "conventional":
            return cls(proc.depth_mm, -r, -r + a_e)
        return cls(proc.depth_mm, -r, r)


@dataclass(frozen=True)
class Swept:
    """M poses of the tool sampled along a motion of N points, in the part frame.

    ``tip (M, 3)`` and unit ``axis (M, 3)`` (into the work) place the solid; ``ref_tip (M, 3)``
    and ``ref_R (M, 3, 3)`` (the feed frame) the strip, which holds only where ``cutting (M,)``;
    the pose lies on the move from motion point ``seg (M,)`` to ``seg + 1`` at fraction ``t``;
    no point of the tool moves more than ``step_mm`` from one pose to the next.
    """

    tip: np.ndarray
    axis: np.ndarray
    ref_tip: np.ndarray
    ref_R: np.ndarray
    cutting: np.ndarray
    seg: np.ndarray
    t: np.ndarray
    step_mm: float = GOUGE_SAMPLE_MM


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


def _segments(tip: np.ndarray, axis: np.ndarray, length_mm: float, step_mm: float):
    """Sample index and fraction of every move so that no tool point moves more than a step."""
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", axis[:-1], axis[1:]), -1.0, 1.0))
    move = np.linalg.norm(np.diff(tip, axis=0), axis=1) + length_mm * turn
    n = np.maximum(1, np.ceil(move / step_mm - 1e-9)).astype(int)
    seg = np.repeat(np.arange(n.size), n)
    first = np.repeat(np.cumsum(n) - n, n)
    t = (np.arange(seg.size) - first) / np.repeat(n, n)
    return np.append(seg, n.size - 1), np.append(t, 1.0)


def sweep(T_part_tcp, kind, R_part_feed, solid: ToolSolid, step_mm: float = GOUGE_SAMPLE_MM):
    """The tool poses along a motion (:class:`Swept`): TCP frames ``T_part_tcp (N, 4, 4)``,
    kinds ``(N,)`` and feed frames ``R_part_feed (N, 3, 3)``; the moves are straight (LIN),
    the tool axis turning linearly between its ends (at most ``MAX_POSES``)."""
    T, R_feed = np.asarray(T_part_tcp, float), np.asarray(R_part_feed, float)
    kind = np.asarray(kind)
    tip, axis = T[:, :3, 3], T[:, :3, 2]
    seg, t = _segments(tip, axis, solid.length_mm, step_mm)
    if seg.size > MAX_POSES:
        step_mm *= seg.size / MAX_POSES
        seg, t = _segments(tip, axis, solid.length_mm, step_mm)
    a, b = seg, seg + 1
    pos = tip[a] + t[:, None] * (tip[b] - tip[a])
    ax = axis[a] + t[:, None] * (axis[b] - axis[a])
    ax /= np.linalg.norm(ax, axis=1, keepdims=True)
    plunge, retract = kind[b] == MotionKind.plunge.value, kind[b] == MotionKind.retract.value
    cut = is_kind(kind, CUTTING)
    ref = np.where(plunge, b, np.where(retract, a, np.where(t < 0.5, a, b)))
    ref_tip = np.where((plunge | retract)[:, None], tip[ref], pos)
    cutting = plunge | retract | (cut[a] & cut[b])
    return Swept(pos, ax, ref_tip, R_feed[ref], cutting, seg, t, step_mm)


def _tool_boxes(sw: Swept, solid: ToolSolid, tol_mm: float):
    """Bounding boxes (lo, hi), each (M, 3), of the tool at every pose from ``tol_mm`` above
    its tip to its top."""
    low = sw.tip - tol_mm * sw.axis
    top = sw.tip - solid.length_mm * sw.axis
    rim = solid.reach_mm * np.sqrt(np.maximum(1.0 - sw.axis**2, 0.0))
    return np.minimum(low, top) - rim, np.maximum(low, top) + rim


def _boxes(sw: Swept, solid: ToolSolid, tol_mm: float):
    """Bounding boxes (lo, hi), each (n_chunks, 3), of the tool (its tip end raised by
    ``tol_mm``) over chunks of ``CHUNK_POSES`` poses."""
    lo, hi = _tool_boxes(sw, solid, tol_mm)
    starts = np.arange(0, sw.tip.shape[0], CHUNK_POSES)
    return np.minimum.reduceat(lo, starts), np.maximum.reduceat(hi, starts)


def _grid(tri: np.ndarray, n: int, which=slice(None)) -> np.ndarray:
    """Points on triangles ``(F, 3, 3)`` at barycentric steps 1/n (edges included): (F, G, 3)
    (only the points ``which`` of the G)."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    u, w = (i[keep] / n)[which], (j[keep] / n)[which]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    return tri[:, None, 0] + u[None, :, None] * e1[:, None] + w[None, :, None] * e2[:, None]


def _grid_corners(n: int) -> np.ndarray:
    """Indices (3,) of the triangle's corners among the points of :func:`_grid`."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    i, j = i[keep], j[keep]
    return np.array([np.flatnonzero((i == 0) & (j == 0))[0], np.flatnonzero(i == n)[0],
                     np.flatnonzero(j == n)[0]])  # fmt: skip


_CORNERS = _grid_corners(COARSE_STEPS)


def _meet(lo_a, hi_a, lo_b, hi_b) -> np.ndarray:
    """Closed boxes ``a`` and ``b`` meet (touching counts); all (..., 3) broadcast."""
    out = (lo_a[..., 0] <= hi_b[..., 0]) & (hi_a[..., 0] >= lo_b[..., 0])
    for i in (1, 2):
        out &= (lo_a[..., i] <= hi_b[..., i]) & (hi_a[..., i] >= lo_b[..., i])
    return out


def _overlapping(lo_t: np.ndarray, hi_t: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Indices (sorted) of the boxes ``lo_t, hi_t (F, 3)`` that meet any of the boxes
    ``lo, hi (B, 3)``: tested against the bounding boxes of runs of ``CULL_RUN`` consecutive
    boxes first, then against the boxes of the runs they meet."""
    near = np.flatnonzero(_meet(lo_t, hi_t, lo.min(axis=0), hi.max(axis=0)))
    if near.size == 0:
        return near
    starts = np.arange(0, lo.shape[0], CULL_RUN)
    rlo, rhi = np.minimum.reduceat(lo, starts), np.maximum.reduceat(hi, starts)
    t, run = np.nonzero(_meet(lo_t[near, None], hi_t[near, None], rlo[None], rhi[None]))
    owner, i = _ragged(np.minimum(CULL_RUN, lo.shape[0] - starts[run]))
    t, box = t[owner], starts[run[owner]] + i
    return near[np.unique(t[_meet(lo_t[near[t]], hi_t[near[t]], lo[box], hi[box])])]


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
            self._points = _grid(self.small, COARSE_STEPS)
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
        box, i = _ragged(np.prod(d, axis=1))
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


def _penetration(sw: Swept, j, P, solid: ToolSolid, strip: Strip, tol: float):
    """Where the points ``P (n, 3)`` lie inside the tool of the poses ``j (C,)`` beyond the
    strip: pose index, point index, depth (mm) and height above the tip of the pose and of
    the strip's pose, of each such pair.

    The depth is how far the point lies inside the tool surface or outside the strip, the
    smaller (for a pose that cuts nothing, inside the tool).
    """
    tip, axis, R = sw.tip[j], sw.axis[j], sw.ref_R[j]
    ref = sw.ref_tip[j]
    h = np.einsum("ck,ck->c", tip, axis)[:, None] - axis @ P.T
    d2 = (P * P).sum(axis=1)[None] - 2.0 * tip @ P.T + (tip * tip).sum(axis=1)[:, None]
    inside = solid.radius_at(h) - np.sqrt(np.maximum(d2 - h * h, 0.0))
    h_ref = np.einsum("ck,ck->c", ref, R[:, :, 2])[:, None] - R[:, :, 2] @ P.T
    v = R[:, :, 1] @ P.T - np.einsum("ck,ck->c", ref, R[:, :, 1])[:, None]
    above = np.maximum(h_ref - strip.depth_mm, 0.0)
    beside = np.maximum(np.maximum(strip.v_lo_mm - v, v - strip.v_hi_mm), 0.0)
    outside = np.where(sw.cutting[j][:, None], np.hypot(above, beside), np.inf)
    c, n = np.nonzero((h > tol) & (h < solid.length_mm) & (inside > tol) & (outside > tol))
    depth = np.minimum(inside[c, n], outside[c, n])
    return j[c], n, depth, h[c, n], h_ref[c, n]


def _buried(mesh, sw: Swept, solid: ToolSolid) -> bool:
    """The tool starts inside the workpiece: the top of its shank at the first pose (the mesh's
    containment test). Later poses cannot get there unnoticed: the surface they cross on the
    way lies inside the shank of a pose, sampled no more than a spacing apart."""
    top = sw.tip[:1] - solid.length_mm * sw.axis[:1]
    lo, hi = mesh.bounds
    return bool(np.all((top >= lo) & (top <= hi)) and mesh.contains(top)[0])


def _ragged(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Owner (S,) and index within its owner (S,) of ``n (K,)`` consecutive runs."""
    owner = np.repeat(np.arange(n.size), n)
    return owner, np.arange(owner.size) - np.repeat(np.cumsum(n) - n, n)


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
        query, i = _ragged(np.prod(dims, axis=1))
        d = dims[query]
        cell = a[query] + np.stack(
            [i % d[:, 0], i // d[:, 0] % d[:, 1], i // (d[:, 0] * d[:, 1])], 1
        )
        key = self._key(cell)
        at = np.minimum(np.searchsorted(self.keys, key), self.keys.size - 1)
        owner, k = _ragged(np.where(self.keys[at] == key, self.count[at], 0))
        query, box = query[owner], self.order[self.first[at[owner]] + k]
        meet = _meet(self.lo[box], self.hi[box], lo[query], hi[query])
        return query[meet], box[meet]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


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


def _gouges(sw: Swept, j, P, solid: ToolSolid, strip: Strip, tol: float) -> np.ndarray:
    """:func:`_penetration`'s test of pairs: the point ``P (S, 3)`` lies inside the tool of
    pose ``j (S,)`` beyond the strip, (S,) bool."""
    tip, axis, ref, R = sw.tip[j], sw.axis[j], sw.ref_tip[j], sw.ref_R[j]
    h = _dot(tip, axis) - _dot(axis, P)
    d2 = _dot(P, P) - 2.0 * _dot(tip, P) + _dot(tip, tip)
    inside = solid.radius_at(h) - np.sqrt(np.maximum(d2 - h * h, 0.0))
    h_ref = _dot(ref, R[:, :, 2]) - _dot(R[:, :, 2], P)
    v = _dot(R[:, :, 1], P) - _dot(ref, R[:, :, 1])
    above = np.maximum(h_ref - strip.depth_mm, 0.0)
    beside = np.maximum(np.maximum(strip.v_lo_mm - v, v - strip.v_hi_mm), 0.0)
    outside = np.where(sw.cutting[j], np.hypot(above, beside), np.inf)
    return (h > tol) & (h < solid.length_mm) & (inside > tol) & (outside > tol)


def _gouging_chunks(sw, solid, strip, small: np.ndarray, tol):
    """The chunks of ``CHUNK_POSES`` poses, in order, that have a surface point inside a
    pose's tool beyond its strip, found coarse to fine: for each group of poses
    (:func:`_group_starts`), the small triangles ``small (F, 3, 3)`` of the surface
    that :func:`_triangle_may_gouge` keeps, their points that :func:`_may_gouge` keeps, and the
    exact test (:func:`_gouges`) of those at every pose of the group. Yields chunk indices."""
    plo, phi = _tool_boxes(sw, solid, tol)
    first = _group_starts(sw, solid)
    bounds = _pose_bounds(sw, plo, phi, first)
    size = np.diff(np.append(first, sw.tip.shape[0]))
    corners = _grid(small, COARSE_STEPS, _CORNERS)
    grid = _BoxGrid(corners.min(axis=1), corners.max(axis=1), solid.reach_mm)
    per = _grid(small[:0], COARSE_STEPS).shape[1]
    for s in range(0, first.size, PRUNE_BATCH_GROUPS):
        grp, tri = grid.pairs(
            bounds[0][s : s + PRUNE_BATCH_GROUPS], bounds[1][s : s + PRUNE_BATCH_GROUPS]
        )
        grp = grp + s
        keep = _triangle_may_gouge(sw, bounds, grp, corners[tri], solid, strip, tol)
        grp, tri = grp[keep], tri[keep]
        P = _grid(small[tri], COARSE_STEPS).reshape(-1, 3)
        grp = np.repeat(grp, per)
        keep = _may_gouge(sw, bounds, grp, P, solid, strip, tol)
        grp, P = grp[keep], P[keep]
        owner, i = _ragged(size[grp])
        pose = first[grp[owner]] + i
        hit = _gouges(sw, pose, P[owner], solid, strip, tol)
        yield from (int(b) for b in np.unique(pose[hit] // CHUNK_POSES))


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
    for b in _gouging_chunks(sw, solid, strip, surface.small, tol_mm):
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
