"""TCP deviation and state cost: Eq. 8-10, and the whole state-cost chain for many TCP poses.

``evaluate_tcp_poses`` runs, for one KUKA Status, IK → joint torques (Eq. 3-5) → joint
deflections (Eq. 6, 8) → ``δx = FK(q + δq) − FK(q)`` (Eq. 9) → ``|δx|`` (Eq. 10), vectorised
in cache-sized chunks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.resource import _kernels as K
from rmp.resource.inverse import CHUNK, _flat_poses, _pose_components, within_limits
from rmp.resource.robot import EndEffector, Robot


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
    tau_Nmm : ndarray, shape (N, 6)
        Joint torques, N·mm (Eq. 5).
    dq : ndarray, shape (N, 6)
        Joint deflections, rad (Eq. 8).
    dx_mm : ndarray, shape (N, 3)
        TCP deviation in the robot base frame, mm (Eq. 9).
    cost_mm : ndarray, shape (N,)
        State cost |δx|, mm (Eq. 10).
    """

    q: np.ndarray
    ok: np.ndarray
    within_limits: np.ndarray
    tau_Nmm: np.ndarray
    dq: np.ndarray
    dx_mm: np.ndarray
    cost_mm: np.ndarray


def state_cost(dx_mm) -> np.ndarray:
    """Euclidean norm of TCP deviations, Eq. 10: shape (..., 3) -> (...)."""
    dx = np.asarray(dx_mm, dtype=float)
    return np.sqrt(np.sum(dx * dx, axis=-1))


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
    tc = K.tool_constants(robot, ee)
    arm = robot.arm
    n = qf.shape[0]
    out = np.empty((n, 3))
    for start in range(0, n, CHUNK):
        sl = slice(start, min(start + CHUNK, n))
        trig = K.trig_of(K.kernel_angles(arm, [qf[sl, i] for i in range(6)]))
        trig2 = K.trig_add(trig, K.kernel_deltas(arm, [dqf[sl, i] for i in range(6)]))
        p0 = K.point_position_kernel(arm, trig, tc.r_tcp7)
        p1 = K.point_position_kernel(arm, trig2, tc.r_tcp7)
        d = [b - a for a, b in zip(p0, p1, strict=True)]
        for i in range(3):
            out[sl, i] = K.lin(arm.c0[i], d)
    return out.reshape(batch + (3,))


def _chunk(tc, comp, poses, force, gravity, status, sl):
    arm = tc.arm
    st = status if status.ndim == 0 else status[sl]
    sf, se, sw = K.branch_signs(arm, st)
    rot, pos = _pose_components(poses, sl)
    q, ok, trig = K.ik_branch(tc, rot, pos, sf, se, sw)
    if force.ndim == 1:
        f = K.const_vec(arm.c0.T @ force)
    else:
        fc = (force[sl, 0], force[sl, 1], force[sl, 2])
        f = tuple(K.lin(arm.c0[:, k], fc) for k in range(3))
    tau = K.joint_torque_kernel(tc, trig, f, gravity)
    n = sl.stop - sl.start
    tau = np.stack([np.broadcast_to(x, (n,)) for x in tau])
    t = tau
    low = comp[2] * t + comp[3]
    mid = ((comp[4] * t + comp[5]) * t + comp[6]) * t + comp[7]
    high = comp[0] * t + comp[1]
    dq = np.where(t < comp[8], low, np.where(t > comp[9], high, mid))
    dq *= np.pi / 180.0
    dt = K.kernel_deltas(arm, dq)
    trig2 = K.trig_add(trig, dt)
    p0 = K.point_position_kernel(arm, trig, tc.r_tcp7)
    p1 = K.point_position_kernel(arm, trig2, tc.r_tcp7)
    d = [b - a for a, b in zip(p0, p1, strict=True)]
    dx = [K.lin(arm.c0[i], d) for i in range(3)]
    return q, ok, tau, dq, dx


def evaluate_tcp_poses(
    robot: Robot,
    ee: EndEffector,
    T_base_tcp,
    force_base_N,
    gravity_mm_s2,
    status,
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

    Returns
    -------
    TcpEvaluation
    """
    poses, batch = _flat_poses(T_base_tcp)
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
    tc = K.tool_constants(robot, ee)
    gravity = K.const_vec(robot.arm.c0.T @ (g * 1e-3))
    c = robot.compliance
    comp = [
        v[:, None]
        for v in (c.s_a, c.s_b, c.s_c, c.s_d, c.s_e, c.s_f, c.s_g, c.s_h, c.s_min, c.s_max)
    ]
    q_out = np.empty((n, 6))
    tau_out = np.empty((n, 6))
    dq_out = np.empty((n, 6))
    dx_out = np.empty((n, 3))
    cost = np.empty(n)
    ok_out = np.empty(n, dtype=bool)
    with np.errstate(invalid="ignore", divide="ignore"):
        for start in range(0, n, CHUNK):
            sl = slice(start, min(start + CHUNK, n))
            q, ok, tau, dq, dx = _chunk(tc, comp, poses, force, gravity, status, sl)
            for i in range(6):
                q_out[sl, i] = q[i]
            tau_out[sl] = tau.T
            dq_out[sl] = dq.T
            for i in range(3):
                dx_out[sl, i] = dx[i]
            cost[sl] = np.sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2])
            ok_out[sl] = ok
    bad = ~ok_out
    if bad.any():
        for arr in (q_out, tau_out, dq_out, dx_out, cost):
            arr[bad] = np.nan
    inside = within_limits(robot, q_out)
    shape = batch
    return TcpEvaluation(
        q=q_out.reshape(shape + (6,)),
        ok=ok_out.reshape(shape),
        within_limits=inside.reshape(shape),
        tau_Nmm=tau_out.reshape(shape + (6,)),
        dq=dq_out.reshape(shape + (6,)),
        dx_mm=dx_out.reshape(shape + (3,)),
        cost_mm=cost.reshape(shape),
    )
