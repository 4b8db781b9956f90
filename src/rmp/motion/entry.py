"""Entry and exit of one pass: approach, plunge, lead-in arc or ramp, overlap, lead-out, retract.

The planned path gives the TCP frames of the cutting points; around them come, in program
order (docs/job-format.md "Entry, exit, passes"):

* ``approach`` — the first entry point backed out along the tool axis by the safe height;
* ``plunge`` — straight down the tool axis at the entering feed: onto the first path point
  (lead-in ``none``), onto the start of the lead arc (``arc``), or onto the surface of the pass
  above the first path point (``ramp``);
* ``leadin`` — a tangential quarter arc of radius r in the face plane on the side without
  material (the side of the lateral tool offset), ending tangent to the feed at the first path
  point; ``ramp`` — a straight descent at the ramp angle θ along the first edge over
  L = a_p / tan θ to the pass depth, then back to the first path point at the pass depth
  (re-cutting the wedge the ramp left);
* ``overlap`` — on a closed contour, past its start by the overlap distance (round the closing
  vertex on an arc when there is a lateral offset);
* ``leadout`` — the mirrored quarter arc (``arc``) or a rise at the ramp angle back along the
  last edge (``ramp``); ``retract`` — straight up by the safe height.

Every entry and exit frame keeps the tool orientation of the first (entry) or last (exit) path
point; arcs are programmed as LINs with a chord error of at most ``ENTRY_CHORD_MM``. The process
force at an entry or exit point acts in the feed frame of the move arriving there (the plunge:
the first path point's, the tool moving along the tool axis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.errors import InputError
from rmp.motion.kinds import KIND_DTYPE, MotionKind
from rmp.process import feed_frame
from rmp.tolerances import CLOSED_CONTOUR_MM, CORNER_ARC_MIN_RAD, ENTRY_CHORD_MM


@dataclass(frozen=True)
class PassMotion:
    """The TCP frames of one pass with entry and exit, N points (fields as in ``Motion``)."""

    T_base_tcp: np.ndarray  # (N, 4, 4)
    R_base_feed: np.ndarray  # (N, 3, 3)
    kind: np.ndarray  # (N,)
    edge: np.ndarray  # (N,)
    k: np.ndarray  # (N,)
    dalpha_deg: np.ndarray  # (N,)


def arc_steps(angle_rad: float, radius_mm: float, chord_mm: float = ENTRY_CHORD_MM) -> int:
    """LIN steps of an arc of ``angle_rad`` and ``radius_mm`` with chord error ≤ ``chord_mm``."""
    half = np.arccos(max(-1.0, 1.0 - chord_mm / radius_mm))
    return max(1, int(np.ceil(abs(angle_rad) / (2.0 * half) - 1e-9)))


def frames_at(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Copies of frame ``T (4, 4)`` moved to ``points (n, 3)`` → (n, 4, 4)."""
    out = np.repeat(np.asarray(T, float)[None], len(points), axis=0)
    out[:, :3, 3] = points
    return out


def lead_arc(p: np.ndarray, f: np.ndarray, s: np.ndarray, r: float, out: bool) -> np.ndarray:
    """Points (n + 1, 3) of the tangential quarter arc into (``out`` False) or out of ``p``.

    Centre ``c = p + r·s`` (s the free side, unit, ⟂ the feed f); in: ``c + r(−s cos θ + f sin θ)``
    for θ from −90° to 0 (ends at p tangent to f); out: θ from 0 to 90° (starts at p along f).
    """
    theta0, theta1 = (0.0, np.pi / 2) if out else (-np.pi / 2, 0.0)
    theta = np.linspace(theta0, theta1, arc_steps(np.pi / 2, r) + 1)
    c = p + r * s
    return c + r * (-np.cos(theta)[:, None] * s + np.sin(theta)[:, None] * f)


def rotate_about(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """``v (3,)`` turned about the unit ``axis (3,)`` by each of ``angle (n,)`` rad → (n, 3)."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + np.cross(axis, v) * s + np.outer(1.0 - c[:, 0], axis) * (axis @ v)


def free_side(space, T0: np.ndarray, f: np.ndarray) -> np.ndarray | None:
    """Unit direction (3,) in the face plane away from the material: the lateral tool offset's
    side at the first edge, or None without a lateral offset."""
    lateral = np.array(space.process.offset_mm, float)
    lateral[2] = 0.0
    if np.linalg.norm(lateral) < 1e-9:
        return None
    s = np.asarray(space.product.rotations, float)[0] @ lateral
    z = T0[:3, 2]
    s = s - (s @ f) * f - (s @ z) * z
    return s / np.linalg.norm(s)


def _rows(T, R, kind, n) -> tuple:
    return (T, R, np.full(n, kind, KIND_DTYPE))


def _feed_rows(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Feed frames (n, 3, 3) of moves along ``x (n, 3)`` with tool axis ``z (3,)``."""
    return feed_frame(x, np.broadcast_to(z, x.shape))


def _entry(job, space, T_path, R_feed) -> tuple[list, str]:
    """The entry rows before the path and the kind of the first path point."""
    entry, h = job.process.entry, job.cell.approach_mm
    T0, R0 = T_path[0], R_feed[0]
    p0, f, z = T0[:3, 3], R0[:, 0], T0[:3, 2]
    if entry.lead_in == "arc":
        s = free_side(space, T0, f)
        pts = lead_arc(p0, f, s, entry.lead_radius_mm, out=False)
        tangents = np.diff(pts, axis=0)
        Ts = frames_at(T0, pts[:-1])
        lift = frames_at(T0, pts[:1] - h * z)
        rows = [
            _rows(lift, R0[None], MotionKind.approach, 1),
            _rows(Ts[:1], R0[None], MotionKind.plunge, 1),
            _rows(Ts[1:], _feed_rows(tangents[:-1], z), MotionKind.leadin, len(pts) - 2),
        ]
        return rows, MotionKind.leadin
    if entry.lead_in == "ramp":
        a_p = entry.step_mm
        length = ramp_length_mm(entry)
        top, end = p0 - a_p * z, p0 + length * f
        down = (end - top) / np.linalg.norm(end - top)
        rows = [
            _rows(frames_at(T0, [top - h * z]), R0[None], MotionKind.approach, 1),
            _rows(frames_at(T0, [top]), R0[None], MotionKind.plunge, 1),
            _rows(frames_at(T0, [end]), _feed_rows(down[None], z), MotionKind.ramp, 1),
        ]
        return rows, MotionKind.ramp
    return [_rows(frames_at(T0, [p0 - h * z]), R0[None], MotionKind.approach, 1)], \
        MotionKind.plunge  # fmt: skip


def ramp_length_mm(entry) -> float:
    """Length along the path of a ramp of the pass depth a_p at the ramp angle: a_p / tan θ."""
    return float(entry.step_mm / np.tan(np.radians(entry.ramp_angle_deg)))


def has_free_side(job) -> bool:
    """The process has a lateral tool offset (the side without material) and is no slot."""
    lateral = np.array(job.process.offset_mm, float)[:2]
    return bool(np.linalg.norm(lateral) > 1e-9 and job.process.mode != "slot")


def entry_refusals(job) -> list[str]:
    """Why ``rmp plan`` refuses the job's entry/exit (empty: it does not): an arc without a
    side free of material, a ramp or overlap longer than the edge it runs on."""
    e, out = job.process.entry, []
    lengths = np.asarray(job.product.lengths_mm, float)
    for which, mode in (("LeadIn", e.lead_in), ("LeadOut", e.lead_out)):
        if mode == "arc" and not has_free_side(job):
            out.append(f"{which} arc needs a lateral tool offset and no slot (the side without "
                       "material); use ramp or none")  # fmt: skip
    ramp = ramp_length_mm(e)
    for which, mode, edge in (("lead-in", e.lead_in, 0), ("lead-out", e.lead_out, -1)):
        if mode == "ramp" and ramp > lengths[edge] + 1e-9:
            out.append(
                f"the {which} ramp of {ramp:.4g} mm ({e.step_mm:.4g} mm at "
                f"{e.ramp_angle_deg:g} deg) is longer than edge {edge % len(lengths) + 1} "
                f"({lengths[edge]:.4g} mm): set a steeper RampAngle or a smaller DeepCut"
            )
    if e.overlap_mm > 0 and is_closed(job) and e.overlap_mm > lengths[0] + 1e-9:
        out.append(f"the overlap of {e.overlap_mm:g} mm is longer than edge 1 "
                   f"({lengths[0]:.4g} mm)")  # fmt: skip
    return out


def is_closed(job) -> bool:
    """The contour ends where it starts (within ``CLOSED_CONTOUR_MM``)."""
    product = job.product
    gap = np.asarray(product.ends_mm, float)[-1] - np.asarray(product.starts_mm, float)[0]
    return product.n_edges > 1 and float(np.linalg.norm(gap)) < CLOSED_CONTOUR_MM


def overlap_points(job, space, T_path, R_feed) -> np.ndarray:
    """Positions (n, 3) past the end of a closed contour: round the closing vertex (lateral
    offset) and on along the first edge by the overlap distance; (0, 3) when there is none."""
    ov = job.process.entry.overlap_mm
    if ov <= 0.0 or not is_closed(job):
        return np.zeros((0, 3))
    p_end, p0, z = T_path[-1][:3, 3], T_path[0][:3, 3], T_path[0][:3, 2]
    offset = np.asarray(space.process.offset_mm, float)
    R0 = np.asarray(space.product.rotations, float)[0]
    # the closing vertex at the depth of the tool centre
    c = np.asarray(space.product.starts_mm, float)[0] + R0[:, 2] * offset[2]
    u1, u2 = p_end - c, p0 - c
    phi = float(np.arctan2(np.cross(u1, u2) @ z, u1 @ u2))
    pts = []
    if np.linalg.norm(u1) > 1e-9 and abs(phi) > CORNER_ARC_MIN_RAD:
        n = arc_steps(phi, float(np.linalg.norm(u1)))
        pts.append(c + rotate_about(u1, z, phi * np.arange(1, n + 1) / n))
    pts.append((p0 + ov * R_feed[0][:, 0])[None])
    return np.vstack(pts)


def _exit(job, space, T_path, R_feed) -> list:
    """The exit rows after the path: overlap, lead-out, retract."""
    entry, h = job.process.entry, job.cell.approach_mm
    T1 = T_path[-1]
    z = T1[:3, 2]
    rows = []
    over = overlap_points(job, space, T_path, R_feed)
    f = R_feed[-1][:, 0]
    p = T1[:3, 3]
    if len(over):
        moves = np.diff(np.vstack([p[None], over]), axis=0)
        rows.append(_rows(frames_at(T1, over), _feed_rows(moves, z), MotionKind.overlap,
                          len(over)))  # fmt: skip
        f, p = R_feed[0][:, 0], over[-1]
    if entry.lead_out == "arc":
        s = free_side(space, T_path[0], R_feed[0][:, 0]) if len(over) else None
        s = s if s is not None else free_side(space, T1, f)
        s = s - (s @ f) * f
        pts = lead_arc(p, f, s / np.linalg.norm(s), entry.lead_radius_mm, out=True)[1:]
        moves = np.diff(np.vstack([p[None], pts]), axis=0)
        rows.append(_rows(frames_at(T1, pts), _feed_rows(moves, z), MotionKind.leadout, len(pts)))
        p = pts[-1]
    elif entry.lead_out == "ramp":
        a_p = entry.step_mm
        q = p - ramp_length_mm(entry) * f - a_p * z
        rows.append(_rows(frames_at(T1, [q]), _feed_rows((q - p)[None], z), MotionKind.leadout, 1))
        p = q
    rows.append(_rows(frames_at(T1, [p - h * z]), R_feed[-1][None], MotionKind.retract, 1))
    return rows


def pass_motion(job, space, T_path, R_feed, st) -> PassMotion:
    """Entry, the path states ``st`` (``RmpStates``, frames ``T_path (M, 4, 4)``, feed frames
    ``R_feed (M, 3, 3)``) and exit of one pass, in program order.

    Raises InputError when the entry cannot be made (:func:`entry_refusals`).
    """
    refusals = entry_refusals(job)
    if refusals:
        raise InputError(refusals[0], job.process.path or job.path)
    before, first_kind = _entry(job, space, T_path, R_feed)
    after = _exit(job, space, T_path, R_feed)
    n_b, n_a = sum(len(r[2]) for r in before), sum(len(r[2]) for r in after)
    kinds = np.concatenate([*(r[2] for r in before), st.kind, *(r[2] for r in after)])
    kinds = kinds.astype(KIND_DTYPE)
    kinds[n_b] = first_kind  # the first path point is reached by the plunge, arc or ramp
    T = np.concatenate([*(r[0] for r in before), T_path, *(r[0] for r in after)])
    R = np.concatenate([*(r[1] for r in before), R_feed, *(r[1] for r in after)])

    def pad(values, fill):
        return np.concatenate([np.full(n_b, fill), values, np.full(n_a, fill)])

    return PassMotion(T, R, kinds, pad(st.edge, -1).astype(int), pad(st.k, np.nan),
                      pad(st.dalpha_deg, np.nan))  # fmt: skip
