"""From a planned path in the RMP space to the robot motion that executes it.

The planned path gives δα at every k row of the cost map and the in-place corner turns at the
edge junctions. Here it becomes a sequence of TCP frames (Eq. 7, :meth:`RmpSpace.transform`),
joint solutions in the map's arm configuration with A4/A6 unwrapped continuously (and kept
within the robot's limits, ±350° on the KR 270), and the approach, plunge and retract moves
around it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.errors import InfeasibleTaskError
from rmp.job.model import Job
from rmp.motion.entry import pass_motion
from rmp.motion.kinds import KIND_DTYPE, MotionKind
from rmp.motion.timing import check_joint_speeds
from rmp.planning import PlannedPath
from rmp.process import feed_frame
from rmp.resource import Robot, ik_for_status
from rmp.rmpspace import CostMap, RmpSpace
from rmp.settings import Settings
from rmp.tolerances import ANGLE_STEP_TOL_DEG, KNOT_ON_ROW, LIMIT_TOL_RAD, OFFSET_MIN_MM

#: Largest orientation change of one programmed corner step (LIN with #VAR orientation
#: interpolates along the shorter rotation, so steps must stay well below 180°).
CORNER_STEP_DEG = 45.0
#: Largest chord error of the programmed arc around an outside corner (tool-radius offset), mm.
CORNER_CHORD_MM = 0.004


@dataclass(frozen=True)
class Motion:
    """The ordered motion of a job: every commanded TCP frame and its joint solution.

    Attributes
    ----------
    T_base_tcp : ndarray, shape (N, 4, 4)
    q : ndarray, shape (N, 6)
        Joint values in rad, A4/A6 unwrapped along the sequence.
    kind : ndarray of str, shape (N,)
        A :class:`~rmp.motion.kinds.MotionKind` value per point.
    edge : ndarray of int, shape (N,)
        0-based edge of path and corner points, −1 elsewhere.
    k, dalpha_deg : ndarray, shape (N,)
        RMP state of each point (NaN for approach/retract; corner points carry the δα of the turn
        in the frame of the ending edge).
    R_base_feed : ndarray, shape (N, 3, 3)
        Frame of the process force (x the feed, z the tool axis; :func:`feed_frames_of`).
    """

    T_base_tcp: np.ndarray
    q: np.ndarray
    kind: np.ndarray
    edge: np.ndarray
    k: np.ndarray
    dalpha_deg: np.ndarray
    R_base_feed: np.ndarray


@dataclass(frozen=True)
class RmpStates:
    """The planned path as RMP states with the corner turns inserted, M points.

    ``arc_deg`` is the turn of the lateral tool offset about the tool axis (the tool centre on
    an arc around the corner vertex), 0 on the edges.
    """

    k: np.ndarray
    dalpha_deg: np.ndarray
    arc_deg: np.ndarray
    kind: np.ndarray
    edge: np.ndarray


def corner_steps(swept_deg: float, shift_deg: float, radius_mm: float) -> int:
    """Number of programmed steps of a corner: orientation steps ≤ 45°, arc chord ≤ 4 µm."""
    n = int(np.ceil(abs(swept_deg) / CORNER_STEP_DEG - ANGLE_STEP_TOL_DEG))
    if radius_mm > OFFSET_MIN_MM and abs(shift_deg) > ANGLE_STEP_TOL_DEG:
        half = np.arccos(max(-1.0, 1.0 - CORNER_CHORD_MM / radius_mm))
        n = max(n, int(np.ceil(np.radians(abs(shift_deg)) / (2 * half) - ANGLE_STEP_TOL_DEG)))
    return n


def rmp_states(
    costmap: CostMap, planned: PlannedPath, radius_mm: float = 0.0, knot_k=None
) -> RmpStates:
    """The path as RMP states with the corner turns inserted.

    Every map row is a ``path`` point; after each junction row come the ``corner`` points: the
    tool rotation in the frame of the ending edge goes from the arriving δα through the planned
    sweep, and, when the process has a lateral (tool-radius) offset, the tool centre moves on an
    arc around the vertex by ``arc_deg`` (0 … the frame change of the corner) at the same time.
    Knots of the tool-centre path (``knot_k``, :class:`~rmp.product.ProductModel`) between two
    rows are path points too (after the corner points), δα linear in k from the row (or the
    corner's exit) to the next row: every vertex of a smooth chain and every arc sample is
    programmed whatever the grid step. The rows between those with inserted points are taken
    as whole stretches of the map's arrays.
    """
    knots = np.unique(np.asarray(knot_k, float)) if knot_k is not None else np.zeros(0)
    corners = {int(c.row): (jj, c) for jj, c in enumerate(planned.corners)}
    k, al = np.asarray(costmap.k, float), np.asarray(planned.dalpha_deg, float)
    inner = _knots_between_rows(k, knots)
    edge = np.asarray(costmap.edge).astype(np.int64)
    parts, start = [], 0
    for i in sorted(set(corners) | set(inner)):
        parts.append(_row_points(k, al, edge, slice(start, i + 1)))
        parts.extend(_points_after_row(costmap, planned, radius_mm, corners, inner, i))
        start = i + 1
    parts.append(_row_points(k, al, edge, slice(start, costmap.n_k)))
    return RmpStates(*(np.concatenate([p[f] for p in parts]) for f in range(5)))


def _row_points(k, al, edge, rows: slice) -> tuple:
    """The map rows ``rows`` (a slice with its start and stop) as path points: (k, δα, arc,
    kind, edge) arrays."""
    n = rows.stop - rows.start
    kind = np.full(n, MotionKind.path.value, KIND_DTYPE)
    return k[rows], al[rows], np.zeros(n), kind, edge[rows]


def _knots_between_rows(k: np.ndarray, knots: np.ndarray) -> dict:
    """The knots strictly between rows i and i + 1 (a knot on a row is that row), by row i
    (rows without one left out)."""
    out = {}
    if not knots.size or len(k) < 2:
        return out
    lo_all, hi_all = np.searchsorted(knots, k[:-1]), np.searchsorted(knots, k[1:])
    for i in np.flatnonzero(hi_all > lo_all):
        k0, k1 = float(k[i]), float(k[i + 1])
        lo, hi = int(lo_all[i]), int(hi_all[i])
        near = KNOT_ON_ROW * (k1 - k0)
        between = knots[lo:hi][(knots[lo:hi] > k0 + near) & (knots[lo:hi] < k1 - near)]
        if between.size:
            out[int(i)] = between
    return out


def corner_points(costmap: CostMap, i: int, jj: int, turn, radius_mm: float = 0.0) -> list:
    """The ``corner`` points of ``turn`` (the turn of corner ``jj``) after junction row ``i``,
    each ``(k, δα, arc, kind, edge)``: the tool rotation from the arriving δα through the sweep
    in the ending edge's frame, the tool centre on its arc around the vertex (``arc`` 0 … the
    frame change of the corner) at the same time, in :func:`corner_steps` steps."""
    shift = float(costmap.corner_shift_deg[jj])
    n = corner_steps(turn.swept_deg, shift, radius_mm)
    t = np.arange(1, n + 1) / max(n, 1)
    k, edge, kind = costmap.k[i], int(costmap.edge[i]), MotionKind.corner.value
    sweep = zip(turn.from_deg + turn.swept_deg * t, shift * t, strict=True)
    return [(k, ((a + 180.0) % 360.0) - 180.0, phi, kind, edge) for a, phi in sweep]


def _points_after_row(costmap, planned, radius_mm, corners, inner, i) -> list:
    """The corner points after row ``i`` (a junction) and the knot points before row i + 1, as
    (k, δα, arc, kind, edge) arrays."""
    points = []
    a0 = float(planned.dalpha_deg[i])
    if i in corners:
        jj, c = corners[i]
        points += corner_points(costmap, i, jj, c, radius_mm)
        a0 = c.exit_deg  # in the next segment's frame
    if i in inner:
        k0, k1 = float(costmap.k[i]), float(costmap.k[i + 1])
        a1 = float(planned.dalpha_deg[i + 1])
        a0 = a1 + ((a0 - a1 + 180.0) % 360.0 - 180.0)
        edge = int(costmap.edge[i + 1])
        points += [
            (kk, a0 + (a1 - a0) * (kk - k0) / (k1 - k0), 0.0, MotionKind.path.value, edge)
            for kk in inner[i]
        ]
    if not points:
        return []
    ks, als, arcs, kinds, edges = zip(*points, strict=True)
    arrays = (np.array(ks, float), np.array(als, float), np.array(arcs, float))
    return [(*arrays, np.array(kinds, KIND_DTYPE), np.array(edges, np.int64))]


def feed_frames_of(space: RmpSpace, st: RmpStates, T_base_tcp) -> np.ndarray:
    """The frame of the process force at every state (M, 3, 3): x the feed, z the tool axis.

    The feed is the direction the tool centre moves: the product frame's x of ``T_W^p(k)``
    (Algorithm 1 on the tool-centre path: along a straight piece, the interpolated tangent on
    an arc or a smooth chain); during a turn in place at a sharp vertex the tool does not move
    on, and the force keeps the feed of the segment it arrived on until it moves along the next.
    """
    R_path = space.product.frames(st.k)[:, :3, :3]
    return feed_frame(R_path[:, :, 0], np.asarray(T_base_tcp)[:, :3, 2])


def lift(T: np.ndarray, distance_mm: float) -> np.ndarray:
    """The frame ``T (4, 4)`` backed out along its tool axis (z) by ``distance_mm``."""
    out = T.copy()
    out[:3, 3] = T[:3, 3] - distance_mm * T[:3, 2]
    return out


def centre_wrist_turns(robot: Robot, q: np.ndarray, ks: np.ndarray, edges: np.ndarray):
    """Unwrap A4 and A6 along the motion, then centre each in its range by one 2π shift.

    Returns a copy of ``q (N, 6)``; raises InfeasibleTaskError when an axis cannot stay within
    its limits.
    """
    q = q.copy()
    for axis in (3, 5):
        q[:, axis] = np.unwrap(q[:, axis])
        lo, hi = robot.q_min[axis], robot.q_max[axis]
        mid = 0.5 * (lo + hi)
        span_mid = 0.5 * (q[:, axis].min() + q[:, axis].max())
        q[:, axis] += 2 * np.pi * np.round((mid - span_mid) / (2 * np.pi))
        out = (q[:, axis] < lo - LIMIT_TOL_RAD) | (q[:, axis] > hi + LIMIT_TOL_RAD)
        if np.any(out):
            bad = int(np.flatnonzero(out)[0])
            raise InfeasibleTaskError(
                f"A{axis + 1} would leave its range [{np.degrees(lo):g}, {np.degrees(hi):g}] deg "
                f"once unwrapped along the motion (at k = {ks[bad]:g}, edge {edges[bad] + 1})",
                None,
            )
    return q


def _check_limits(robot: Robot, q, ks, edges, kinds, path) -> None:
    """Every point within the joint limits: the cost map validates its rows; the knots of the
    tool-centre path programmed between them (arcs, smooth chains) are checked here."""
    lo, hi = np.asarray(robot.q_min, float), np.asarray(robot.q_max, float)
    out = (q < lo - LIMIT_TOL_RAD) | (q > hi + LIMIT_TOL_RAD)
    if not np.any(out):
        return
    i, axis = (int(v[0]) for v in np.nonzero(out))
    where = f"at k = {ks[i]:g} on edge {edges[i] + 1}" if edges[i] >= 0 else f"at the {kinds[i]}"
    raise InfeasibleTaskError(
        f"A{axis + 1} would leave its range [{np.degrees(lo[axis]):g}, "
        f"{np.degrees(hi[axis]):g}] deg {where} (between two rows of the cost map: a finer "
        "grid step dk lets the planner see the arc there)",
        path,
    )


def build_motion(
    job: Job, space: RmpSpace, costmap: CostMap, planned: PlannedPath, settings: Settings
) -> Motion:
    """Solve the whole motion of one pass: approach, plunge (or lead-in arc, ramp), the
    planned path with corner turns, overlap, lead-out, retract (:mod:`rmp.motion.entry`).

    Raises
    ------
    InfeasibleTaskError
        When a point has no joint solution in the map's arm configuration, A4/A6 leave their
        range once unwrapped along the motion, or an axis would turn faster than its limit.
    """
    robot, ee = job.cell.robot, job.cell.end_effector
    st = rmp_states(costmap, planned, knot_k=space.product.knot_k)
    # Path points: Eq. 7 on the tool-centre path (arcs of outside corners are pieces of it).
    # Corner points: the ending segment's frame at the sharp vertex (Algorithm 1: k = m·l
    # belongs to edge m), the tool rotated in place by the planned sweep.
    T_path = space.transform(st.k, st.dalpha_deg)
    R_feed = feed_frames_of(space, st, T_path)
    pm = pass_motion(job, space, T_path, R_feed, st)
    T_all, R_feed, kinds, edges, ks, als = (
        pm.T_base_tcp,
        pm.R_base_feed,
        pm.kind,
        pm.edge,
        pm.k,
        pm.dalpha_deg,
    )

    T_flange = T_all @ np.linalg.inv(ee.T_flange_tcp)
    q, ok = ik_for_status(robot, T_flange, costmap.status)
    if not np.all(ok):
        bad = int(np.flatnonzero(~ok)[0])
        where = (
            f"at k = {ks[bad]:g} on edge {edges[bad] + 1}"
            if edges[bad] >= 0
            else f"at the {kinds[bad]} point"
        )
        raise InfeasibleTaskError(
            f"the robot cannot reach the {kinds[bad]} pose {where} in arm configuration "
            f"S {costmap.status}",
            job.path,
        )
    try:
        q = centre_wrist_turns(robot, q, ks, edges)
    except InfeasibleTaskError as exc:
        raise InfeasibleTaskError(exc.message, job.path) from None
    _check_limits(robot, q, ks, edges, kinds, job.path)
    motion = Motion(T_all, q, kinds, edges, ks, als, R_feed)
    check_joint_speeds(job, motion, settings.corner_speed_deg_s)
    return motion
