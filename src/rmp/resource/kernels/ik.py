"""Closed-form inverse kinematics of one branch of an OPW-type arm, and KUKA Status bits
(section 4.3.1; frames and angle names of :mod:`rmp.resource.geometry`).

The wrist point fixes joints 1-3 (a turn about axis 1 and a planar two-link problem); the
remaining rotation, written in link-3 coordinates, fixes the wrist ``Rz(q4) Ry(β) Rz(q6)``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rmp.resource.geometry import ArmGeometry
from rmp.resource.kernels.joint_trig import JointTrig
from rmp.resource.kernels.soa import (
    CosSin,
    Vec3,
    add,
    const_vec3,
    inverse,
    mat_vec,
    ry,
    rz,
    sub,
    turn,
    vadd,
    weighted_sum,
)
from rmp.resource.kernels.tool import ToolConstants
from rmp.tolerances import REACH_AXIS1_TOL_MM2, REACH_ELBOW_COS_TOL, WRIST_SINGULAR_SIN

TWO_PI = 2.0 * np.pi


class BranchSigns(NamedTuple):
    """Signs choosing one of the 8 IK branches (floats, or arrays of shape (n,))."""

    front: object  # +1: wrist point in front of axis 1, -1: behind
    elbow: object  # sign of sin γ (elbow up or down)
    wrist: object  # sign of sin β (wrist flipped or not)


class Pose(NamedTuple):
    """TCP poses as components: ``rows`` of ``R_base_tcp`` (3 Vec3) and ``position`` (Vec3)."""

    rows: tuple
    position: Vec3


def wrap_kernel_angle(x):
    """``x`` shifted by a multiple of 2π into (-π, π]."""
    return x - TWO_PI * np.ceil((x - np.pi) / TWO_PI)


def status_bits(arm: ArmGeometry, q):
    """KUKA Status bits (bit0 behind axis 1, bit1 elbow up, bit2 wrist flipped) as int arrays.

    ``q`` is given as 6 arrays of a common shape.
    """
    t2 = CosSin(np.cos(arm.s2 * q[1]), np.sin(arm.s2 * q[1]))
    t3 = CosSin(np.cos(arm.s3 * q[2]), np.sin(arm.s3 * q[2]))
    v = ry(t3, const_vec3(arm.d4))
    v = ry(t2, vadd(const_vec3(arm.d3), v))
    x_arm = arm.d2[0] + v.x
    elbow = wrap_kernel_angle(q[2] - arm.q3_stretched)
    wrist = wrap_kernel_angle(q[4] + arm.phi_wrist)
    return (x_arm < 0).astype(np.int64) + 2 * (elbow >= 0) + 4 * (wrist < 0)


def branch_signs(arm: ArmGeometry, status) -> BranchSigns:
    """:class:`BranchSigns` of the IK branch with the given KUKA Status (int or int array)."""
    status = np.asarray(status, dtype=np.int64)
    front = np.where(status & 1, -1.0, 1.0)
    elbow = np.where(status & 2, arm.s3, -arm.s3)
    wrist = np.where(status & 4, -1.0, 1.0) * arm.wrist_sign
    if status.ndim == 0:
        return BranchSigns(float(front), float(elbow), float(wrist))
    return BranchSigns(front, elbow, wrist)


def _columns(rows) -> tuple:
    return tuple(Vec3(*(row[j] for row in rows)) for j in range(3))


def wrist_target(tc: ToolConstants, pose: Pose):
    """Wrist point (Vec3) and the K7 frame (3 column Vec3) in canonical base coordinates B'."""
    arm = tc.arm
    c0_t = arm.c0.T
    wrist = Vec3(
        *(
            add(sub(p, float(p1)), weighted_sum(tc.wrist_in_tcp, row))
            for p, p1, row in zip(pose.position, arm.p1, pose.rows, strict=True)
        )
    )
    r_base_k7 = tuple(mat_vec(tc.tcp_from_k7.T, row) for row in pose.rows)
    k7_columns = tuple(mat_vec(c0_t, col) for col in _columns(r_base_k7))
    return mat_vec(c0_t, wrist), k7_columns


def solve_joint1(arm: ArmGeometry, wrist: Vec3, front):
    """Joint 1: the wrist point lies at ``(x_arm, b)`` in the plane turning with axis 1.

    Returns ``(cos, sin)`` of q1, ``x_arm`` and the reachability mask, arrays of shape (n,).
    """
    dx, dy = wrist.x, wrist.y
    rho2 = dx * dx + dy * dy
    r2 = rho2 - arm.b * arm.b
    ok = r2 >= -REACH_AXIS1_TOL_MM2
    x_arm = front * np.sqrt(np.maximum(r2, 0.0))
    if arm.b == 0.0:
        cn, sn = dx * x_arm, dy * x_arm
    else:
        cn, sn = dx * x_arm + dy * arm.b, dy * x_arm - dx * arm.b
    if rho2.min() > 0.0:
        inv = 1.0 / rho2
        return CosSin(cn * inv, sn * inv), x_arm, ok
    # Wrist point on axis 1: A1 is free, take 0.
    inv = 1.0 / np.where(rho2 > 0.0, rho2, 1.0)
    return CosSin(np.where(rho2 > 0.0, cn * inv, 1.0), sn * inv), x_arm, ok


def solve_joints23(arm: ArmGeometry, x_arm, wrist_z, elbow):
    """Joints 2 and 3: planar two-link problem in ``(X, Y) = (x', -z')`` of the arm plane.

    Returns ``(cos, sin)`` of θ2 and θ3 and the reachability mask, arrays of shape (n,).
    """
    # D: joint 2 → wrist point; γ: angle from (joint 2 → 3) to (joint 3 → wrist), law of cosines.
    d_x = x_arm - arm.d2[0]
    d_y = float(arm.d2[2]) - wrist_z
    cos_g = d_x * d_x  # (|D|² - (l2² + l3²)) / (2 l2 l3), in place
    cos_g += d_y * d_y
    cos_g -= arm.l2 * arm.l2 + arm.l3 * arm.l3
    cos_g *= 0.5 / (arm.l2 * arm.l3)
    ok = np.abs(cos_g) <= 1.0 + REACH_ELBOW_COS_TOL
    np.maximum(cos_g, -1.0, out=cos_g)
    np.minimum(cos_g, 1.0, out=cos_g)
    sin_g = cos_g * cos_g
    np.subtract(1.0, sin_g, out=sin_g)
    np.sqrt(sin_g, out=sin_g)
    sin_g = elbow * sin_g
    cos_g0, sin_g0 = np.cos(arm.gamma0), np.sin(arm.gamma0)
    # θ3 = γ - γ0
    t3 = CosSin(cos_g * cos_g0 + sin_g * sin_g0, sin_g * cos_g0 - cos_g * sin_g0)
    # E: joint 2 → wrist point in link-2 coordinates, l2 + Rot(θ3)·l3.
    e_x, e_y = turn(t3, float(arm.d4[0]), float(-arm.d4[2]))
    e_x, e_y = add(e_x, float(arm.d3[0])), add(e_y, float(-arm.d3[2]))
    # θ2 = angle(D) - angle(E)
    cos_num = e_x * d_x + e_y * d_y
    sin_num = e_x * d_y - e_y * d_x
    inv_norm = 1.0 / np.sqrt(cos_num * cos_num + sin_num * sin_num)
    t2 = CosSin(cos_num * inv_norm, sin_num * inv_norm)
    return t2, t3, ok & np.isfinite(t2.cos)


def solve_wrist(arm: ArmGeometry, k7_columns, t1: CosSin, t23: CosSin, wrist_sign):
    """Wrist: ``Rz(q4) Ry(β) Rz(q6) = Q · Ry(θ23)ᵀ · Rz(q1)ᵀ · E`` with E the K7 frame in B'.

    Returns ``(cos, sin)`` of q4, β and q6, arrays of shape (n,). At the singularity
    (``|sin β|`` below :data:`~rmp.tolerances.WRIST_SINGULAR_SIN`) q4 is 0.
    """
    # Columns of Ry(θ23)ᵀ Rz(q1)ᵀ E (the K7 frame in L3), then rows 0-2 of Q times them.
    t1_inv, t23_inv = inverse(t1), inverse(t23)
    l3 = [ry(t23_inv, rz(t1_inv, col)) for col in k7_columns]
    # M = Rz(q4) Ry(β) Rz(q6): column 2 is (c4 sβ, s4 sβ, cβ), row 2 is (-sβ c6, sβ s6, cβ).
    m_col2 = mat_vec(arm.q, l3[2])
    m20, m21 = weighted_sum(arm.q[2], l3[0]), weighted_sum(arm.q[2], l3[1])
    abs_sin_beta = np.sqrt(m_col2.x * m_col2.x + m_col2.y * m_col2.y)
    regular = abs_sin_beta > WRIST_SINGULAR_SIN
    inv_sin_beta = wrist_sign / np.where(regular, abs_sin_beta, 1.0)
    beta = CosSin(m_col2.z, wrist_sign * abs_sin_beta)
    q4 = CosSin(np.where(regular, m_col2.x * inv_sin_beta, 1.0), m_col2.y * inv_sin_beta * regular)
    q6 = CosSin(-m20 * inv_sin_beta, m21 * inv_sin_beta)
    if not regular.all():  # β = 0 (Rz(q4 + q6)) or β = π (Rz(q4)·Ry(π)·Rz(q6)); q4 := 0
        m00, m10 = weighted_sum(arm.q[0], l3[0]), weighted_sum(arm.q[1], l3[0])
        sgn = np.where(beta.cos >= 0.0, 1.0, -1.0)
        inv_norm = 1.0 / np.sqrt(m00 * m00 + m10 * m10)
        q6 = CosSin(
            np.where(regular, q6.cos, sgn * m00 * inv_norm),
            np.where(regular, q6.sin, m10 * inv_norm),
        )
    return q4, beta, q6


def joint_values(arm: ArmGeometry, trig: JointTrig) -> list:
    """Joint values q1..q6 (6 arrays of shape (n,), rad, in (-π, π]) of kernel-angle trig."""
    th = [np.arctan2(t.sin, t.cos) for t in trig]  # six new arrays, scaled in place
    q5 = th[4] if arm.phi == 0.0 else wrap_kernel_angle(th[4] - arm.phi)  # x - 0.0 is x
    np.multiply(th[1], arm.s2, out=th[1])
    np.multiply(th[2], arm.s3, out=th[2])
    q = [th[0], th[1], th[2], th[3], q5, th[5]]
    for x in q:
        np.add(x, TWO_PI, out=x, where=x <= -np.pi)  # x + 2π where x <= -π, in place
    return q


def ik_branch(tc: ToolConstants, pose: Pose, signs: BranchSigns):
    """Closed-form IK of one branch for a chunk of n TCP poses.

    Parameters
    ----------
    tc : ToolConstants
    pose : Pose
        ``R_base_tcp`` rows and TCP positions (mm) in the base frame, arrays of shape (n,).
    signs : BranchSigns
        From :func:`branch_signs`.

    Returns
    -------
    q : list of 6 arrays (n,)
        Joint values, rad, in (-π, π]; meaningless where not ``ok``.
    ok : array of bool (n,)
    trig : JointTrig
    """
    arm = tc.arm
    wrist, k7_columns = wrist_target(tc, pose)
    t1, x_arm, ok = solve_joint1(arm, wrist, signs.front)
    t2, t3, ok23 = solve_joints23(arm, x_arm, wrist.z, signs.elbow)
    t23 = CosSin(t2.cos * t3.cos - t2.sin * t3.sin, t2.sin * t3.cos + t2.cos * t3.sin)
    t4, beta, t6 = solve_wrist(arm, k7_columns, t1, t23, signs.wrist)
    trig = JointTrig(t1, t2, t3, t4, beta, t6)
    return joint_values(arm, trig), ok & ok23, trig
