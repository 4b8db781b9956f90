"""Analytic inverse kinematics (8 branches), KUKA Status/Turn, joint limits (section 4.3.1).

Branch ``s`` of :func:`inverse_kinematics` is the configuration whose KUKA Status is ``s``:
bit 0 wrist point behind axis 1 (in the frame turning with A1), bit 1 elbow up (A3 at or above
its stretched value, −atan(41/1200) for the KR 270 R2700 ultra, derived from the chain), bit 2
wrist flipped (A5 < 0 for a wrist whose axes 4 and 6 align at A5 = 0). A1..A6 from the IK lie in
(−180°, 180°]; :func:`unwrap_joints` makes A4 and A6 continuous along a path.
"""

from __future__ import annotations

import numpy as np

from rmp.resource.kernels import (
    ToolConstants,
    branch_signs,
    evaluate_in_chunks,
    flatten_poses,
    ik_branch,
    pose_chunk,
    status_bits,
    status_chunk,
    tool_constants,
)
from rmp.resource.robot import EndEffector, Robot
from rmp.tolerances import JOINT_LIMIT_TOL


def solve_branch(tc: ToolConstants, poses: np.ndarray, status) -> tuple[np.ndarray, np.ndarray]:
    """IK of one Status for poses of the frame ``tc`` was built for, shape (n, 4, 4).

    ``status`` is an int or an int array of shape (n,). Returns ``q (n, 6)`` and ``ok (n,)``.
    """
    status = np.asarray(status, dtype=np.int64)

    def kernel(sl):
        signs = branch_signs(tc.arm, status_chunk(status, sl))
        q, ok, _ = ik_branch(tc, pose_chunk(poses, sl), signs)
        return q, ok

    q_out, ok_out = evaluate_in_chunks(poses.shape[0], kernel, (6, None), (float, bool))
    q_out[~ok_out] = np.nan
    return q_out, ok_out


def ik_for_status(robot: Robot, T_base_flange, status) -> tuple[np.ndarray, np.ndarray]:
    """The one IK configuration with the given KUKA Status (only that branch is computed).

    Parameters
    ----------
    robot : Robot
    T_base_flange : array-like, shape (..., 4, 4)
        Flange poses in the robot base frame, mm.
    status : int or array-like of int, shape (...)
        KUKA Status 0..7.

    Returns
    -------
    q : ndarray, shape (..., 6)
        Joint values, rad; NaN where unreachable.
    ok : ndarray of bool, shape (...)
        Reachable (joint limits are not checked: see :func:`within_limits`).
    """
    t, batch = flatten_poses(T_base_flange)
    st = np.asarray(status, dtype=np.int64)
    if st.ndim:
        st = np.broadcast_to(st, batch).reshape(-1)
    q, ok = solve_branch(tool_constants(robot, None), t, st)
    return q.reshape(batch + (6,)), ok.reshape(batch)


def ik_tcp_for_status(
    robot: Robot, ee: EndEffector, T_base_tcp, status
) -> tuple[np.ndarray, np.ndarray]:
    """Like :func:`ik_for_status` for TCP poses ``T_base_tcp`` of the end-effector ``ee``."""
    t, batch = flatten_poses(T_base_tcp)
    st = np.asarray(status, dtype=np.int64)
    if st.ndim:
        st = np.broadcast_to(st, batch).reshape(-1)
    q, ok = solve_branch(tool_constants(robot, ee), t, st)
    return q.reshape(batch + (6,)), ok.reshape(batch)


def inverse_kinematics(robot: Robot, T_base_flange) -> tuple[np.ndarray, np.ndarray]:
    """All 8 IK branches of flange poses.

    Parameters
    ----------
    robot : Robot
    T_base_flange : array-like, shape (..., 4, 4)

    Returns
    -------
    q : ndarray, shape (..., 8, 6)
        ``q[..., s, :]`` has KUKA Status ``s``; rad, NaN where unreachable.
    ok : ndarray of bool, shape (..., 8)
        Reachable (joint limits are separate: :func:`within_limits`).
    """
    t, batch = flatten_poses(T_base_flange)
    tc = tool_constants(robot, None)
    n = t.shape[0]
    q = np.empty((n, 8, 6))
    ok = np.empty((n, 8), dtype=bool)
    for s in range(8):
        q[:, s], ok[:, s] = solve_branch(tc, t, s)
    return q.reshape(batch + (8, 6)), ok.reshape(batch + (8,))


def status_turn(robot: Robot, q) -> tuple[np.ndarray, np.ndarray]:
    """KUKA Status and Turn of joint configurations.

    Parameters
    ----------
    q : array-like, shape (..., 6), rad

    Returns
    -------
    S : ndarray of int, shape (...)
        bit 0: wrist point behind axis 1; bit 1: elbow up; bit 2: wrist flipped.
    T : ndarray of int, shape (...)
        bit i-1 set when joint i is negative.
    """
    q = np.asarray(q, dtype=float)
    cols = [q[..., i] for i in range(6)]
    s = status_bits(robot.arm, cols)
    t = sum((q[..., i] < 0).astype(np.int64) << i for i in range(6))
    return np.asarray(s, dtype=np.int64), np.asarray(t, dtype=np.int64)


def within_limits(robot: Robot, q) -> np.ndarray:
    """True where every joint is within its limits (tolerance
    :data:`~rmp.tolerances.JOINT_LIMIT_TOL`); NaN is outside.

    Parameters
    ----------
    q : array-like, shape (..., 6), rad

    Returns
    -------
    ndarray of bool, shape (...)
    """
    q = np.asarray(q, dtype=float)
    inside = (q >= robot.q_min - JOINT_LIMIT_TOL) & (q <= robot.q_max + JOINT_LIMIT_TOL)
    return np.all(inside, axis=-1)


def within_limits_columns(robot: Robot, q, ok) -> np.ndarray:
    """:func:`within_limits` of joint values given as 6 arrays of shape (n,) (a chunk's
    columns, compared in the cache), and ``ok (n,)``: the same bool per state (NaN is
    outside)."""
    lo = (robot.q_min - JOINT_LIMIT_TOL).tolist()
    hi = (robot.q_max + JOINT_LIMIT_TOL).tolist()
    inside = np.array(ok, dtype=bool)
    for x, a, b in zip(q, lo, hi, strict=True):
        inside &= x >= a
        inside &= x <= b
    return inside


def unwrap_joints(q_sequence, joints=(3, 5)) -> np.ndarray:
    """Make the wrist joints continuous along a path.

    Each value of the given joints (default A4 and A6) is shifted by the multiple of 2π that
    brings it nearest to the previous (already unwrapped) value.

    Parameters
    ----------
    q_sequence : array-like, shape (N, 6), rad
    joints : sequence of int
        0-based joint indices to unwrap.

    Returns
    -------
    ndarray, shape (N, 6)
    """
    q = np.array(q_sequence, dtype=float)
    if q.ndim != 2 or q.shape[1] != 6:
        raise ValueError(f"q_sequence needs shape (N, 6), got {q.shape}")
    idx = list(joints)
    if q.shape[0] > 1 and idx:
        steps = np.diff(q[:, idx], axis=0)
        shift = np.round(steps / (2.0 * np.pi)) * (2.0 * np.pi)
        q[1:, idx] -= np.cumsum(shift, axis=0)
    return q
