"""Forward kinematics of the joint chain and the geometric Jacobian (section 4.3.1).

The chain is ``T_base_link_i = T_base_link_(i-1) · Trans(o_i) · Rot(a_i, q_i)`` and
``T_base_flange = T_base_link6 · Rot(R_flange)``, straight from the robot file. This is the
definitional FK; the vectorised kernels used on the hot path are checked against it.
"""

from __future__ import annotations

import numpy as np

from rmp.resource.robot import EndEffector, Robot
from rmp.resource.rotations import rot_axis


def _as_q(q) -> np.ndarray:
    arr = np.asarray(q, dtype=float)
    if arr.shape[-1:] != (6,):
        raise ValueError(f"joint values need shape (..., 6), got {arr.shape}")
    return arr


def link_frames(robot: Robot, q) -> np.ndarray:
    """Frames of links 1..6 and of $FLANGE in the robot base frame.

    Parameters
    ----------
    robot : Robot
    q : array-like, shape (..., 6)
        Joint values, rad.

    Returns
    -------
    ndarray, shape (..., 7, 4, 4)
        ``[..., i]`` is ``T_base_link(i+1)`` for i < 6, ``[..., 6]`` is ``T_base_flange``.
    """
    q = _as_q(q)
    batch = q.shape[:-1]
    out = np.zeros(batch + (7, 4, 4))
    rot = np.broadcast_to(np.eye(3), batch + (3, 3))
    pos = np.zeros(batch + (3,))
    for i in range(6):
        pos = pos + rot @ robot.joint_origins_mm[i]
        rot = rot @ rot_axis(robot.joint_axes[i], q[..., i])
        out[..., i, :3, :3] = rot
        out[..., i, :3, 3] = pos
    out[..., 6, :3, :3] = rot @ robot.flange_rotation
    out[..., 6, :3, 3] = pos
    out[..., :, 3, 3] = 1.0
    return out


def forward_kinematics(robot: Robot, q) -> np.ndarray:
    """Pose of $FLANGE in the robot base frame.

    Parameters
    ----------
    robot : Robot
    q : array-like, shape (..., 6)
        Joint values, rad.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``T_base_flange``, mm.
    """
    return link_frames(robot, q)[..., 6, :, :]


def tcp_pose(robot: Robot, ee: EndEffector, q) -> np.ndarray:
    """Pose of the tool centre point in the robot base frame, ``T_base_flange · T_flange_tcp``.

    Parameters
    ----------
    q : array-like, shape (..., 6)

    Returns
    -------
    ndarray, shape (..., 4, 4)
    """
    return forward_kinematics(robot, q) @ ee.T_flange_tcp


def link_com_positions(robot: Robot, q) -> np.ndarray:
    """Centres of mass of links 1..6 in the robot base frame.

    Parameters
    ----------
    q : array-like, shape (..., 6)

    Returns
    -------
    ndarray, shape (..., 6, 3), mm
    """
    frames = link_frames(robot, q)[..., :6, :, :]
    return (
        np.einsum("...ij,...j->...i", frames[..., :3, :3], robot.link_com_mm) + frames[..., :3, 3]
    )


def jacobian(robot: Robot, q, point_in_flange_mm=None) -> np.ndarray:
    """Geometric Jacobian at a point fixed to the flange.

    Column i is ``[z_i × (p - o_i); z_i]`` with ``z_i`` the axis of joint i and ``o_i`` its
    origin, all in the robot base frame.

    Parameters
    ----------
    q : array-like, shape (..., 6)
        Joint values, rad.
    point_in_flange_mm : array-like, shape (3,) or (..., 3), optional
        The point in $FLANGE coordinates (default: the flange origin).

    Returns
    -------
    ndarray, shape (..., 6, 6)
        Rows 0-2: linear velocity of the point, mm/rad; rows 3-5: angular velocity, rad/rad.
    """
    frames = link_frames(robot, q)
    flange = frames[..., 6, :, :]
    p = flange[..., :3, 3]
    if point_in_flange_mm is not None:
        off = np.asarray(point_in_flange_mm, dtype=float)
        p = p + np.einsum("...ij,...j->...i", flange[..., :3, :3], off)
    # Axis of joint i in the base frame: R_base_link(i-1) · a_i = R_base_link(i) · a_i.
    axes = np.einsum("...kij,kj->...ki", frames[..., :6, :3, :3], robot.joint_axes)
    origins = frames[..., :6, :3, 3]
    lin = np.cross(axes, p[..., None, :] - origins)
    jac = np.concatenate([lin, axes], axis=-1)  # (..., 6 joints, 6 rows)
    return np.swapaxes(jac, -1, -2)
