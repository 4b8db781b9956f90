"""Offline deflection compensation of a motion: pre-deflected targets whose loaded TCP lands on
the nominal path (beyond the paper; cf. Klimchik et al. 2012, Reinl et al. 2011).

Per point, :func:`rmp.resource.compensate` finds the commanded joints ``q`` with
``FK(q + δq(τ(q))) = T_nominal`` (6-D), the process force on while cutting and off for approach
and retract. The programmed pose is ``FK(q)``, or ``FK(q + δq_g(q))`` when the controller itself
compensates the deflection under the weights (it then moves to ``q`` for that pose). The
commanded motion keeps the plan's Status and Turn, stays within the joint limits and the joint
speeds; a point that cannot be compensated makes the task infeasible.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rmp.errors import InfeasibleTaskError
from rmp.job.model import Job
from rmp.motion.build import Motion
from rmp.motion.kinds import CUTTING, is_kind
from rmp.motion.loads import process_forces
from rmp.motion.timing import check_joint_speeds
from rmp.planning import PlannedPath
from rmp.process import force_in_base
from rmp.resource import compensate, ik_for_status, loaded_tcp_pose, status_turn, tcp_pose
from rmp.resource import within_limits as joints_within_limits
from rmp.rmpspace import CostMap, RmpSpace, feed_frames
from rmp.settings import Settings
from rmp.tolerances import TURN_ZERO_RAD

#: The force error the compensation is judged against: the real force this much above the model.
FORCE_ERROR_SCALE = 1.2


@dataclass(frozen=True)
class CompensatedMotion:
    """A compensated motion: the commanded motion and how close its loaded TCP comes.

    Attributes
    ----------
    motion : Motion
        ``T_base_tcp`` the programmed (pre-deflected) poses, ``q`` the commanded joints.
    T_nominal : ndarray, shape (N, 4, 4)
        The nominal poses the loaded TCP must reach.
    residual_mm, residual_deg : ndarray, shape (N,)
        Distance and rotation of the predicted loaded TCP from the nominal pose.
    iterations : int
        Newton steps the compensation took.
    """

    motion: Motion
    T_nominal: np.ndarray
    residual_mm: np.ndarray
    residual_deg: np.ndarray
    iterations: int


def _where(motion: Motion, i: int) -> str:
    if motion.edge[i] >= 0:
        return f"the {motion.kind[i]} point at k = {motion.k[i]:g} on edge {motion.edge[i] + 1}"
    return f"the {motion.kind[i]} point"


def programmed_poses(job: Job, q) -> np.ndarray:
    """The pose to program for commanded joints ``q (N, 6)``: ``FK(q)``, or the pose under the
    weights when the controller compensates them (``FK(q + δq_g(q))``)."""
    cell = job.cell
    if cell.controller_gravity:
        return loaded_tcp_pose(
            cell.robot, cell.end_effector, q, cell.gravity_base_mm_s2, np.zeros(3)
        )
    return tcp_pose(cell.robot, cell.end_effector, q)


def compensate_motion(job: Job, motion: Motion, settings: Settings) -> CompensatedMotion:
    """Pre-deflect every point of ``motion`` (see the module docstring).

    Raises
    ------
    InfeasibleTaskError
        A point does not converge, changes its Status or Turn, leaves the joint limits, or the
        commanded motion turns an axis faster than its limit.
    """
    cell = job.cell
    robot, ee = cell.robot, cell.end_effector
    force = process_forces(job, motion)
    res = compensate(robot, ee, motion.T_base_tcp, motion.q, cell.gravity_base_mm_s2, force)
    q = res.q
    s0, t0 = status_turn(robot, motion.q)
    s1, t1 = (np.full(len(q), -1), np.full(len(q), -1))
    finite = np.all(np.isfinite(q), axis=-1)
    if finite.all():
        s1, t1 = status_turn(robot, q)
    inside = finite & np.asarray(joints_within_limits(robot, q), bool)
    # a joint within TURN_ZERO_RAD of 0 matches either Turn sign (as rmp verify reads it)
    near_zero = np.abs(np.where(np.isfinite(q), q, 1.0)) < TURN_ZERO_RAD
    either = (near_zero | (np.abs(motion.q) < TURN_ZERO_RAD)) * (1 << np.arange(6))
    turn_changed = ((t1 ^ t0) & ~either.sum(axis=-1)) != 0
    problems = (
        (~res.converged, "the iteration does not converge (residual {r:.4f} mm)"),
        ((s1 != s0) | turn_changed, "the compensated joints change the arm's Status or Turn"),
        (~inside, "the compensated joints leave the joint limits"),
    )
    for bad, why in problems:
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise InfeasibleTaskError(
                f"cannot compensate the deflection at {_where(motion, i)}: "
                + why.format(r=float(res.residual_mm[i])),
                job.path,
            )
    commanded = replace(motion, T_base_tcp=programmed_poses(job, q), q=q)
    check_joint_speeds(job, commanded, settings.corner_speed_deg_s)
    return CompensatedMotion(
        commanded, motion.T_base_tcp, res.residual_mm, res.residual_deg, res.iterations
    )


def loaded_residual_mm(job: Job, T_nominal, q, force_N) -> np.ndarray:
    """Distance of the loaded TCP of commanded joints ``q (N, 6)`` under ``force_N (N, 3)`` from
    the nominal poses ``T_nominal (N, 4, 4)``, mm (N,)."""
    cell = job.cell
    T = loaded_tcp_pose(cell.robot, cell.end_effector, q, cell.gravity_base_mm_s2, force_N)
    return np.linalg.norm(T[:, :3, 3] - np.asarray(T_nominal)[:, :3, 3], axis=-1)


def force_error_residual(
    job: Job, space: RmpSpace, costmap: CostMap, path: PlannedPath, scale=FORCE_ERROR_SCALE
) -> dict | None:
    """Residual deviation of a compensated path when the real force is ``scale`` × the model.

    The path's map states (one per k row; corner turns left out) are compensated for the
    modelled force and then loaded with ``scale`` times it. States the path cannot reach in the
    map's Status are left out. Returns ``{"mean_mm", "max_mm", "points"}`` or None (no state).
    """
    cell = job.cell
    robot, ee, g = cell.robot, cell.end_effector, cell.gravity_base_mm_s2
    k = np.asarray(costmap.k, float)
    alpha = np.asarray(path.dalpha_deg, float)
    keep = np.isfinite(alpha)
    T = space.transform(k[keep], alpha[keep])
    q0, ok = ik_for_status(robot, T @ np.linalg.inv(ee.T_flange_tcp), costmap.status)
    ok = np.asarray(ok, bool) & np.all(np.isfinite(q0), axis=-1)
    if not ok.any():
        return None
    T, q0 = T[ok], np.asarray(q0)[ok]
    force = force_in_base(feed_frames(space, k[keep][ok], T), job.process.force_vector_N)
    res = compensate(robot, ee, T, q0, g, force)
    done = res.converged
    if not done.any():
        return None
    r = loaded_residual_mm(job, T[done], res.q[done], scale * force[done])
    return {"mean_mm": float(r.mean()), "max_mm": float(r.max()), "points": int(done.sum())}


def cutting_stats(values_mm, kinds) -> dict:
    """Mean and max of ``values_mm (N,)`` over the cutting points."""
    v = np.asarray(values_mm, float)[is_kind(kinds, CUTTING)]
    return {"mean_mm": float(v.mean()), "max_mm": float(v.max())}
