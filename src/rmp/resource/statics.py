"""Joint torques from the TCP wrench and the weights of links and end-effector (Eq. 3-5)."""

from __future__ import annotations

import numpy as np

from rmp.resource.kernels import (
    const_vec3,
    evaluate_in_chunks,
    joint_torque_kernel,
    joint_trig_of_q,
    tool_constants,
)
from rmp.resource.kernels.chunks import columns
from rmp.resource.kernels.soa import Vec3
from rmp.resource.robot import EndEffector, Robot

#: Floor-mounted robot: gravity along base -z, mm/s².
GRAVITY_FLOOR_MM_S2 = (0.0, 0.0, -9810.0)
#: Gravity in mm/s² times this is the weight per kilogram in N/kg.
N_PER_KG_FROM_MM_S2 = 1e-3


def joint_torques(
    robot: Robot,
    ee: EndEffector | None,
    q,
    gravity_mm_s2,
    force_N,
    moment_Nmm=None,
) -> np.ndarray:
    """Torque the loads exert about each joint axis (what the gears resist), Eq. 3-5.

    The loads are the weights of links 1-6 (Table A1 masses at their centres of mass), of the
    end-effector, and the wrench ``(force_N, moment_Nmm)`` applied at the TCP (at the flange
    when ``ee`` is None). They are propagated joint by joint from the TCP and the centres of mass
    with the force-moment transform of Eq. 3 (Eq. 4); the torque of joint i is the moment
    component along its axis (Eq. 5), positive about the axis as given in the robot file.

    Parameters
    ----------
    robot : Robot
    ee : EndEffector or None
    q : array-like, shape (..., 6)
        Joint values, rad.
    gravity_mm_s2 : array-like, shape (3,) or (..., 3)
        Gravity acceleration in the robot base frame, mm/s² (floor mount: (0, 0, -9810)).
    force_N : array-like, shape (3,) or (..., 3)
        Force on the tool at the TCP in the robot base frame, N.
    moment_Nmm : array-like, shape (3,) or (..., 3), optional
        Moment on the tool in the robot base frame, N·mm.

    Returns
    -------
    ndarray, shape (..., 6)
        Joint torques, N·mm.
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (6,):
        raise ValueError(f"joint values need shape (..., 6), got {q.shape}")
    batch = np.broadcast_shapes(
        q.shape[:-1],
        np.shape(force_N)[:-1],
        np.shape(gravity_mm_s2)[:-1],
        () if moment_Nmm is None else np.shape(moment_Nmm)[:-1],
    )
    qf = np.broadcast_to(q, batch + (6,)).reshape(-1, 6)
    tc = tool_constants(robot, ee)
    c0 = robot.arm.c0
    loads = [
        np.asarray(force_N, dtype=float),
        np.asarray(gravity_mm_s2, dtype=float) * N_PER_KG_FROM_MM_S2,
    ]
    if moment_Nmm is not None:
        loads.append(np.asarray(moment_Nmm, dtype=float))
    # Constant loads become constant vectors; per-state loads are turned into B' per state.
    loads = [
        const_vec3(c0.T @ v) if v.ndim == 1 else np.broadcast_to(v, batch + (3,)).reshape(-1, 3)
        for v in loads
    ]

    def kernel(sl):
        comps = [v if isinstance(v, Vec3) else _canonical(v[sl], c0) for v in loads]
        return (joint_torque_kernel(tc, joint_trig_of_q(robot.arm, columns(qf, sl)), *comps),)

    (out,) = evaluate_in_chunks(qf.shape[0], kernel, (6,))
    return out.reshape(batch + (6,))


def _canonical(v: np.ndarray, c0: np.ndarray) -> Vec3:
    """Vectors ``v`` (shape (n, 3), base frame) as a B' :class:`Vec3` of arrays."""
    return Vec3(*(np.ascontiguousarray(v @ c0[:, k]) for k in range(3)))
