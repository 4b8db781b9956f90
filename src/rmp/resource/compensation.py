"""Offline deflection compensation: the joint values whose loaded TCP is the nominal pose.

For every nominal TCP pose ``T_n`` find ``q`` with ``FK(q + δq(τ(q))) = T_n`` in all six
dimensions (cf. Klimchik et al. 2012, Reinl et al. 2011). Newton iteration on the pose error,
vectorised over all poses: the step solves ``J(q + δq) · Δq = e`` with the geometric Jacobian at
the loaded joints and ``e = [p_n − p; ω]``, ``ω`` the rotation vector of ``R_n · Rᵀ`` (robot
base frame). The derivative of ``δq`` with respect to ``q`` is left out (the joints are stiff,
so it is small and the iteration still converges in a few steps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.resource.chain import jacobian, tcp_pose
from rmp.resource.deflection import loaded_joints
from rmp.resource.robot import EndEffector, Robot
from rmp.tolerances import COMPENSATION_MAX_ITER, COMPENSATION_TOL_DEG, COMPENSATION_TOL_MM


@dataclass(frozen=True)
class Compensation:
    """Result of :func:`compensate` for N poses.

    Attributes
    ----------
    q : ndarray, shape (N, 6)
        Commanded joint values, rad.
    converged : ndarray of bool, shape (N,)
    iterations : int
        Newton steps taken (the most any pose needed).
    residual_mm, residual_deg : ndarray, shape (N,)
        Distance and rotation angle of the loaded TCP from the nominal pose.
    """

    q: np.ndarray
    converged: np.ndarray
    iterations: int
    residual_mm: np.ndarray
    residual_deg: np.ndarray


def pose_error(T_target, T) -> tuple[np.ndarray, np.ndarray]:
    """Position error ``p_t − p`` (N, 3) and rotation vector ``ω`` of ``R_t · Rᵀ`` (N, 3)."""
    dp = T_target[..., :3, 3] - T[..., :3, 3]
    M = T_target[..., :3, :3] @ np.swapaxes(T[..., :3, :3], -1, -2)
    v = 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0],
                        M[..., 1, 0] - M[..., 0, 1]], axis=-1)  # fmt: skip
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    c = 0.5 * (np.trace(M, axis1=-2, axis2=-1)[..., None] - 1.0)
    angle = np.arctan2(s, c)
    scale = np.where(s > 0, angle / np.where(s > 0, s, 1.0), 1.0)
    return dp, v * scale


def compensate(
    robot: Robot,
    ee: EndEffector,
    T_nominal,
    q_start,
    gravity_mm_s2,
    force_N,
    max_iter: int = COMPENSATION_MAX_ITER,
) -> Compensation:
    """Solve ``FK(q + δq(τ(q))) = T_nominal`` for every pose (Newton, see the module docstring).

    Parameters
    ----------
    T_nominal : array-like, shape (N, 4, 4)
        Poses the loaded TCP must reach, robot base frame, mm.
    q_start : array-like, shape (N, 6)
        Start values (the unloaded solution of ``T_nominal``); the result stays in its branch.
    gravity_mm_s2 : array-like, shape (3,)
    force_N : array-like, shape (3,) or (N, 3)
        Force on the tool at the TCP, robot base frame (zero where the tool does not cut).

    Returns
    -------
    Compensation
        Converged where the loaded TCP is within ``COMPENSATION_TOL_MM`` and
        ``COMPENSATION_TOL_DEG`` of the nominal pose.
    """
    T_n = np.asarray(T_nominal, float)
    q = np.array(q_start, float)
    force = np.broadcast_to(np.asarray(force_N, float), q.shape[:-1] + (3,))
    tcp = np.asarray(ee.T_flange_tcp, float)[:3, 3]
    steps = 0
    for steps in range(max_iter + 1):  # noqa: B007 (the count is returned)
        q_l = loaded_joints(robot, ee, q, gravity_mm_s2, force)
        dp, w = pose_error(T_n, tcp_pose(robot, ee, q_l))
        res_mm = np.linalg.norm(dp, axis=-1)
        res_deg = np.degrees(np.linalg.norm(w, axis=-1))
        todo = (res_mm > COMPENSATION_TOL_MM) | (res_deg > COMPENSATION_TOL_DEG)
        todo &= np.all(np.isfinite(q), axis=-1)
        if not todo.any() or steps == max_iter:
            break
        J = jacobian(robot, q_l[todo], tcp)
        e = np.concatenate([dp[todo], w[todo]], axis=-1)
        q[todo] += np.linalg.solve(J, e[..., None])[..., 0]
    converged = (res_mm <= COMPENSATION_TOL_MM) & (res_deg <= COMPENSATION_TOL_DEG)
    return Compensation(q, converged, int(steps), res_mm, res_deg)
