"""The tool along a motion: its solid, the planned engagement strip, and the poses sampled so
that no point of the tool moves more than a spacing (:func:`sweep`), with the exact test of a
surface point inside a pose's tool beyond its strip (:func:`_penetration`, :func:`_gouges`).

The tool solid (:class:`ToolSolid`) runs from the tip (the TCP) back along the tool axis (TCP
−z): the fluted cutter of radius r over its flute length, then the shank. The planned
engagement (:class:`Strip`) is the a_p × a_e strip in the feed frame of a cutting pose (x the
feed, z the tool axis into the work, y = z × x): height above the tip h ∈ [0, a_p] and lateral
position v in the engaged band — the whole diameter for a slot, [r − a_e, r] in climb milling
(the material on +y, :mod:`rmp.process.force`), [−r, −r + a_e] in conventional milling. Material
inside the tool but outside that strip is a gouge (:mod:`rmp.motion.gouge`): the shank anywhere,
the cutter above or beside the strip, the tool during the approach. A plunge is judged against
the strip of the path point it plunges to, a retract against the one it leaves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.job.model import Cutter, Job
from rmp.motion.kinds import CUTTING, MotionKind, is_kind
from rmp.tolerances import GOUGE_SAMPLE_MM

#: Poses tested together against the surface points in their common bounding box.
CHUNK_POSES = 8

#: At most this many checked poses and surface samples: a longer motion or a larger surface
#: near it (a part drawn in metres read as mm, say) is checked at a coarser spacing.
MAX_POSES = 50_000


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


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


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
