"""From a planned path in the RMP space to the robot motion that executes it.

The planned path gives δα at every k row of the cost map and the in-place corner turns at the
edge junctions. Here it becomes a sequence of TCP frames (Eq. 7), joint solutions in the job's
arm configuration with A4/A6 unwrapped continuously (and kept within the robot's limits, ±350°
on the KR 270), and the approach, plunge and retract moves around it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.errors import InfeasibleTaskError, InputError

#: Largest orientation change of one programmed corner step (LIN with #VAR orientation
#: interpolates along the shorter rotation, so steps must stay well below 180°).
CORNER_STEP_DEG = 45.0
#: Largest chord error of the programmed arc around an outside corner (tool-radius offset), mm.
CORNER_CHORD_MM = 0.004


@dataclass
class MotionPoints:
    """The ordered motion of a job: every commanded TCP frame and its joint solution.

    Attributes
    ----------
    T_base_tcp : ndarray, shape (N, 4, 4)
    q : ndarray, shape (N, 6)
        Joint values in rad, A4/A6 unwrapped along the sequence.
    kind : ndarray of str, shape (N,)
        ``approach``, ``plunge``, ``path``, ``corner`` or ``retract``.
    edge : ndarray of int, shape (N,)
        0-based edge of path and corner points, −1 elsewhere.
    k, dalpha_deg : ndarray, shape (N,)
        RMP state of each point (NaN for approach/retract; corner points carry the δα of the turn
        in the frame of the ending edge).
    """

    T_base_tcp: np.ndarray
    q: np.ndarray
    kind: np.ndarray
    edge: np.ndarray
    k: np.ndarray
    dalpha_deg: np.ndarray


def _corner_steps(swept_deg: float, shift_deg: float, radius_mm: float) -> int:
    """Number of programmed steps of a corner: orientation steps ≤ 45°, arc chord ≤ 4 µm."""
    n = int(np.ceil(abs(swept_deg) / CORNER_STEP_DEG - 1e-9))
    if radius_mm > 1e-9 and abs(shift_deg) > 1e-9:
        half = np.arccos(max(-1.0, 1.0 - CORNER_CHORD_MM / radius_mm))
        n = max(n, int(np.ceil(np.radians(abs(shift_deg)) / (2 * half) - 1e-9)))
    return n


def rmp_states(costmap, planned, radius_mm: float = 0.0):
    """The path as RMP states with the corner turns inserted.

    Returns k (M,), dalpha_deg (M,), arc_deg (M,), kind (M,), edge (M,): every map row
    (``path``) and, after each junction row, the corner (``corner``): the tool rotation in the
    frame of the ending edge goes from the arriving δα through the planned sweep, and, when the
    process has a lateral (tool-radius) offset, the tool centre moves on an arc around the vertex
    by ``arc_deg`` (0 … the frame change of the corner) at the same time.
    """
    ks, als, arcs, kinds, edges = [], [], [], [], []
    corners = {int(c.row): (jj, c) for jj, c in enumerate(planned.corners)}
    for i in range(costmap.n_k):
        ks.append(costmap.k[i])
        als.append(planned.dalpha_deg[i])
        arcs.append(0.0)
        kinds.append("path")
        edges.append(int(costmap.edge[i]))
        if i in corners:
            jj, c = corners[i]
            shift = float(costmap.corner_shift_deg[jj])
            n = _corner_steps(c.swept_deg, shift, radius_mm)
            t = np.arange(1, n + 1) / max(n, 1)
            for a, phi in zip(c.from_deg + c.swept_deg * t, shift * t, strict=True):
                ks.append(costmap.k[i])
                als.append(((a + 180.0) % 360.0) - 180.0)
                arcs.append(phi)
                kinds.append("corner")
                edges.append(int(costmap.edge[i]))
    return np.array(ks), np.array(als), np.array(arcs), np.array(kinds), np.array(edges)


def _check_corners(job, space, costmap) -> float:
    """The lateral tool offset (mm); an inside corner with such an offset is bad input.

    With a tool-radius offset the offset edges of an inside corner cross before the vertex, so
    following Algorithm 1's edges to the vertex would cut into the part.
    """
    offset = np.asarray(space.process.offset_mm, float)
    lateral = offset.copy()
    lateral[2] = 0.0
    radius = float(np.linalg.norm(lateral))
    if radius < 1e-9:
        return 0.0
    R = np.asarray(space.product.rotations, float)
    for i in costmap.junction_rows:
        m, n = int(costmap.edge[i]), int(costmap.edge[i + 1])
        if float(R[n][:, 0] @ (R[m] @ lateral)) > 1e-9:
            raise InputError(
                f"edges {m + 1} and {n + 1} form an inside corner; with the tool offset of "
                f"{radius:g} mm the tool would cut into the part there (rmp programs outside "
                f"corners as arcs; split the contour at inside corners)",
                getattr(space.process, "path", None) or job.path,
            )
    return radius


def build_motion(job, space, costmap, planned, approach_mm: float) -> MotionPoints:
    """Solve the whole motion: approach, plunge, the planned path with corner turns, retract.

    Raises
    ------
    InfeasibleTaskError
        When a point has no joint solution in the map's arm configuration, or A4/A6 leave their
        range once unwrapped along the motion.
    """
    from rmp.resource import ik_for_status

    robot, ee = job.cell.robot, job.cell.end_effector
    radius = _check_corners(job, space, costmap)
    k, dalpha, arc, kind, edge = rmp_states(costmap, planned, radius)
    # Path points: the map's own frames (Eq. 7). Corner points: the ending edge's frame at the
    # vertex (Algorithm 1: k = m·l belongs to edge m), the tool rotated by the planned sweep and
    # the process offset carried round the vertex by the arc angle.
    T_proc = space.process.frames(dalpha)
    c, s_ = np.cos(np.radians(arc)), np.sin(np.radians(arc))
    off = np.asarray(space.process.offset_mm, float)
    T_proc[:, 0, 3] = c * off[0] - s_ * off[1]
    T_proc[:, 1, 3] = s_ * off[0] + c * off[1]
    T_path = space.product.frames(k) @ T_proc

    def lift(T: np.ndarray, distance: float) -> np.ndarray:
        out = T.copy()
        out[:3, 3] = T[:3, 3] - distance * T[:3, 2]  # back out along the tool axis
        return out

    T_all = np.concatenate(
        [lift(T_path[0], approach_mm)[None], T_path, lift(T_path[-1], approach_mm)[None]]
    )
    kinds = np.concatenate([["approach"], kind, ["retract"]]).astype("<U8")
    kinds[1] = "plunge"  # the first path point is reached by the plunge
    edges = np.concatenate([[-1], edge, [-1]])
    ks = np.concatenate([[np.nan], k, [np.nan]])
    als = np.concatenate([[np.nan], dalpha, [np.nan]])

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
    # unwrap A4 and A6 continuously along the motion, then centre each in its range with one
    # common 2π shift
    q = q.copy()
    for axis in (3, 5):
        q[:, axis] = np.unwrap(q[:, axis])
        lo, hi = robot.q_min[axis], robot.q_max[axis]
        mid = 0.5 * (lo + hi)
        shift = (
            2 * np.pi * np.round((mid - 0.5 * (q[:, axis].min() + q[:, axis].max())) / (2 * np.pi))
        )
        q[:, axis] += shift
        out = (q[:, axis] < lo - 1e-9) | (q[:, axis] > hi + 1e-9)
        if np.any(out):
            bad = int(np.flatnonzero(out)[0])
            raise InfeasibleTaskError(
                f"A{axis + 1} would leave its range [{np.degrees(lo):g}, {np.degrees(hi):g}] deg "
                f"once unwrapped along the motion (at k = {ks[bad]:g}, edge {edges[bad] + 1})",
                job.path,
            )
    _check_joint_speeds(job, T_all, q, kinds, edges, ks)
    return MotionPoints(T_all, q, kinds, edges, ks, als)


def _check_joint_speeds(job, T: np.ndarray, q: np.ndarray, kinds, edges, ks) -> None:
    """Every LIN of the program within the axis speed limits at its programmed speeds.

    The time of a LIN to point i is the largest of its length / ``$VEL.CP`` (the feed; the
    entering feed for plunge and retract) and its tool swivel and turn about the tool axis /
    ``$VEL.ORI1/2`` (the corner speed). Near the wrist singularity a small tool rotation can turn
    A4 and A6 a lot: such a plan is infeasible at the feed (exit 3), never written.
    """
    from rmp.options import job_setting
    from rmp.output.job_outputs import DEFAULT_CORNER_SPEED_DEG_S
    from rmp.output.verify import lin_joint_speeds

    robot = job.cell.robot
    ori = job_setting(job, "corner_speed_deg_s", DEFAULT_CORNER_SPEED_DEG_S)
    feed = float(job.process.feed_mm_min) / 60.0
    entering = float(job.process.entering_feed_mm_min) / 60.0
    i = np.arange(1, len(q))
    v = np.where(np.isin(kinds[i], ("plunge", "retract")), entering, feed)  # mm/s
    speed = lin_joint_speeds(T[i - 1], T[i], q[i] - q[i - 1], v, ori, ori)
    ratio = speed / np.asarray(robot.qdot_max, float)
    if np.all(ratio <= 1.0):
        return
    m, axis = divmod(int(np.argmax(ratio)), 6)
    n = int(i[m])
    where = f"k = {ks[n]:g} on edge {edges[n] + 1}" if edges[n] >= 0 else f"the {kinds[n]} move"
    raise InfeasibleTaskError(
        f"the planned motion turns A{axis + 1} at {np.degrees(speed[m, axis]):.0f} deg/s at "
        f"{where}, above its {np.degrees(robot.qdot_max[axis]):.0f} deg/s at the programmed "
        "feed (near the wrist singularity: raise the wrist margin or lower the feed)",
        job.path,
    )
