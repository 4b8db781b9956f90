"""TCP deviation and state cost: Eq. 8-10, and the whole state-cost chain for many TCP poses.

``evaluate_tcp_poses`` runs, for one KUKA Status, IK → joint torques (Eq. 3-5) → joint
deflections (Eq. 6, 8) → ``δx = FK(q + δq) − FK(q)`` (Eq. 9) → ``|δx|`` (Eq. 10), vectorised
in cache-sized chunks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.resource.compliance import compliance_columns, eq6_deflection_deg
from rmp.resource.inverse import within_limits_columns
from rmp.resource.kernels import (
    ToolConstants,
    Vec3,
    add_angles,
    branch_signs,
    const_vec3,
    evaluate_in_chunks,
    ik_branch,
    joint_torque_kernel,
    joint_trig_of_q,
    kernel_deltas,
    point_displacement,
    pose_chunk,
    status_chunk,
    tool_constants,
)
from rmp.resource.kernels.chunks import columns, flatten_poses
from rmp.resource.kernels.soa import mat_vec, norm
from rmp.resource.robot import EndEffector, Robot
from rmp.resource.statics import N_PER_KG_FROM_MM_S2


@dataclass
class TcpEvaluation:
    """Result of :func:`evaluate_tcp_poses` for N TCP poses (NaN where ``ok`` is False).

    Attributes
    ----------
    q : ndarray, shape (N, 6)
        Joint values of the requested Status, rad.
    ok : ndarray of bool, shape (N,)
        Reachable with that Status.
    within_limits : ndarray of bool, shape (N,)
        Reachable and inside the joint limits.
    tau_Nmm : ndarray, shape (N, 6), or None
        Joint torques, N·mm (Eq. 5) (None when not asked for).
    dq : ndarray, shape (N, 6), or None
        Joint deflections, rad (Eq. 8) (None when not asked for).
    dx_mm : ndarray, shape (N, 3)
        TCP deviation in the robot base frame, mm (Eq. 9).
    cost_mm : ndarray, shape (N,)
        State cost |δx|, mm (Eq. 10).
    """

    q: np.ndarray
    ok: np.ndarray
    within_limits: np.ndarray
    tau_Nmm: np.ndarray | None
    dq: np.ndarray | None
    dx_mm: np.ndarray
    cost_mm: np.ndarray


def state_cost(dx_mm) -> np.ndarray:
    """Euclidean norm of TCP deviations, Eq. 10: shape (..., 3) -> (...)."""
    dx = np.asarray(dx_mm, dtype=float)
    return norm(Vec3(dx[..., 0], dx[..., 1], dx[..., 2]))


def tcp_deviation(robot: Robot, ee: EndEffector | None, q, dq) -> np.ndarray:
    """TCP position change when the joints deflect by ``dq``, Eq. 9: ``FK(q + dq) − FK(q)``.

    Parameters
    ----------
    robot : Robot
    ee : EndEffector or None (None: the flange origin)
    q, dq : array-like, shape (..., 6), rad

    Returns
    -------
    ndarray, shape (..., 3)
        Deviation in the robot base frame, mm.
    """
    q = np.asarray(q, dtype=float)
    dq = np.asarray(dq, dtype=float)
    batch = np.broadcast_shapes(q.shape[:-1], dq.shape[:-1])
    qf = np.broadcast_to(q, batch + (6,)).reshape(-1, 6)
    dqf = np.broadcast_to(dq, batch + (6,)).reshape(-1, 6)
    tc = tool_constants(robot, ee)
    arm = robot.arm

    def kernel(sl):
        trig = joint_trig_of_q(arm, columns(qf, sl))
        deflected = add_angles(trig, kernel_deltas(arm, columns(dqf, sl)))
        return (point_displacement(arm, trig, deflected, tc.tcp_in_k7),)

    (out,) = evaluate_in_chunks(qf.shape[0], kernel, (3,))
    return out.reshape(batch + (3,))


def _chain_kernel(
    robot: Robot, tc: ToolConstants, columns_eq6, poses, force, gravity: Vec3, status, loads
):
    """The kernel of the state-cost chain for :func:`evaluate_in_chunks`: on the chunk ``sl``
    of n states it returns q, ok, within the joint limits, τ (6, n), δq (6, n) rad, δx (Vec3,
    mm) and |δx| (n,) (without τ and δq unless ``loads``)."""
    arm = tc.arm
    one_branch = branch_signs(arm, status) if status.ndim == 0 else None

    def kernel(sl):
        signs = one_branch or branch_signs(arm, status_chunk(status, sl))
        q, ok, trig = ik_branch(tc, pose_chunk(poses, sl), signs)
        inside = within_limits_columns(robot, q, ok)
        f = force if isinstance(force, Vec3) else mat_vec(arm.c0.T, columns(force, sl))
        n = sl.stop - sl.start
        tau = np.empty((6, n))  # τ1..τ6 (a torque may be a structural zero, broadcast)
        for i, t in enumerate(joint_torque_kernel(tc, trig, f, gravity)):
            tau[i] = t
        dq = eq6_deflection_deg(columns_eq6, tau)
        dq *= np.pi / 180.0
        deflected = add_angles(trig, kernel_deltas(arm, dq))
        dx = point_displacement(arm, trig, deflected, tc.tcp_in_k7)
        if loads:
            return q, ok, inside, tau, dq, dx, norm(dx)
        return q, ok, inside, dx, norm(dx)

    return kernel


def evaluate_tcp_poses(
    robot: Robot,
    ee: EndEffector,
    T_base_tcp,
    force_base_N,
    gravity_mm_s2,
    status,
    loads: bool = True,
    out: tuple[np.ndarray, np.ndarray] | None = None,
) -> TcpEvaluation:
    """The state-cost chain of section 5.2 for many TCP poses and one KUKA Status.

    Parameters
    ----------
    robot : Robot
    ee : EndEffector
    T_base_tcp : array-like, shape (N, 4, 4)
        Desired TCP poses in the robot base frame, mm.
    force_base_N : array-like, shape (N, 3) or (3,)
        Force of the workpiece on the tool at the TCP, robot base frame, N.
    gravity_mm_s2 : array-like, shape (3,)
        Gravity in the robot base frame, mm/s².
    status : int or array-like of int, shape (N,)
        KUKA Status of the configurations to use.
    loads : bool
        Keep the joint torques and deflections (``tau_Nmm``, ``dq``; None otherwise: the cost
        map needs only q, δx and |δx|, the same bits either way).
    out : (ndarray (N, 3), ndarray (N,)), optional
        Arrays the TCP deviations and the state costs are written into (the cost map's rows):
        ``dx_mm`` and ``cost_mm`` are then views of them.

    Returns
    -------
    TcpEvaluation
    """
    poses, batch = flatten_poses(T_base_tcp)
    n = poses.shape[0]
    force = np.asarray(force_base_N, dtype=float)
    if force.shape not in ((3,), (n, 3)):
        force = np.broadcast_to(force, batch + (3,)).reshape(n, 3)
    g = np.asarray(gravity_mm_s2, dtype=float)
    if g.shape != (3,):
        raise ValueError(f"gravity_mm_s2 needs shape (3,), got {g.shape}")
    status = np.asarray(status, dtype=np.int64)
    if status.ndim:
        status = np.broadcast_to(status, batch).reshape(-1)
    tc = tool_constants(robot, ee)
    gravity = const_vec3(robot.arm.c0.T @ (g * N_PER_KG_FROM_MM_S2))
    if force.ndim == 1:
        force = const_vec3(robot.arm.c0.T @ force)
    eq6 = compliance_columns(robot.compliance)
    kernel = _chain_kernel(robot, tc, eq6, poses, force, gravity, status, loads)
    widths = (6, None, None, 6, 6, 3, None)
    dtypes = (float, bool, bool, float, float, float, float)
    if not loads:
        widths, dtypes = widths[:3] + widths[5:], dtypes[:3] + dtypes[5:]
    given = [None] * (len(widths) - 2) + ([None, None] if out is None else list(out))
    outs = evaluate_in_chunks(n, kernel, widths, dtypes, given)
    q_out, ok_out, inside, dx_out, cost = outs[:3] + outs[-2:]
    tau_out, dq_out = outs[3:5] if loads else (None, None)
    bad = ~ok_out
    if bad.any():
        for arr in outs[:1] + outs[3:]:
            arr[bad] = np.nan
    shape = batch
    return TcpEvaluation(
        q=q_out.reshape(shape + (6,)),
        ok=ok_out.reshape(shape),
        within_limits=inside.reshape(shape),
        tau_Nmm=None if tau_out is None else tau_out.reshape(shape + (6,)),
        dq=None if dq_out is None else dq_out.reshape(shape + (6,)),
        dx_mm=dx_out.reshape(shape + (3,)),
        cost_mm=cost.reshape(shape),
    )
