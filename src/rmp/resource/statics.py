"""Joint torques from the TCP wrench and the weights of links and end-effector (Eq. 3-5)."""

from __future__ import annotations

import numpy as np

from rmp.resource import _kernels as K
from rmp.resource.inverse import CHUNK
from rmp.resource.robot import EndEffector, Robot

#: Floor-mounted robot: gravity along base -z, mm/s².
GRAVITY_FLOOR_MM_S2 = (0.0, 0.0, -9810.0)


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
    n = qf.shape[0]
    tc = K.tool_constants(robot, ee)
    c0 = robot.arm.c0
    loads = [np.asarray(force_N, dtype=float), np.asarray(gravity_mm_s2, dtype=float) * 1e-3]
    if moment_Nmm is not None:
        loads.append(np.asarray(moment_Nmm, dtype=float))
    # Constant loads become component constants; per-state loads are sliced per chunk.
    fixed = [K.const_vec(c0.T @ v) if v.ndim == 1 else None for v in loads]
    full = [None if v.ndim == 1 else np.broadcast_to(v, batch + (3,)).reshape(-1, 3) for v in loads]
    out = np.empty((n, 6))
    for start in range(0, n, CHUNK):
        sl = slice(start, min(start + CHUNK, n))
        comps = [
            fixed[i]
            if full[i] is None
            else tuple(np.ascontiguousarray(full[i][sl] @ c0[:, k]) for k in range(3))
            for i in range(len(loads))
        ]
        trig = K.trig_of(K.kernel_angles(robot.arm, [qf[sl, i] for i in range(6)]))
        tau = K.joint_torque_kernel(
            tc, trig, comps[0], comps[1], comps[2] if len(comps) > 2 else None
        )
        for i in range(6):
            out[sl, i] = tau[i]
    return out.reshape(batch + (6,))
