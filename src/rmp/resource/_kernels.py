"""Vectorised kernels of the resource model on structure-of-arrays data.

Every state quantity is a 1-D array over a chunk of states (one array per vector component);
robot constants are Python floats, and a constant that is exactly 0 or ±1 costs no array
operation (a zero component is carried as the float ``0.0``). Coordinates and angle names follow
:mod:`rmp.resource.geometry`: the kernel angles are ``t = (q1, θ2, θ3, q4, β, q6)`` with
``θ2 = s2·q2``, ``θ3 = s3·q3`` and ``β = q5 + φ``; ``trig`` is a tuple of six ``(cos, sin)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from rmp.resource.geometry import ArmGeometry
from rmp.resource.robot import EndEffector, Robot

ZERO = 0.0
#: Wrist treated as singular (axes 4 and 6 aligned) below this |sin β|.
WRIST_EPS = 1e-12
#: Squared-distance tolerance (mm²) for a wrist point on the reach limit around axis 1.
REACH1_TOL = 1e-6
#: Tolerance on the elbow cosine for a wrist point on the outer/inner reach limit.
REACH2_TOL = 1e-12
#: Perturbations below this (rad) use a series for sin/cos (error < 1e-19).
SERIES_MAX = 2e-3


def _is_zero(x) -> bool:
    return isinstance(x, float) and x == 0.0


def lin(coefs, comps):
    """``Σ c_k · x_k`` skipping zero coefficients/components and multiplications by ±1."""
    acc = None
    for c, x in zip(coefs, comps, strict=True):
        c = float(c)
        if c == 0.0 or _is_zero(x):
            continue
        if isinstance(x, float):
            term = c * x
        elif c == 1.0:
            term = x
        elif c == -1.0:
            term = -x
        else:
            term = c * x
        acc = term if acc is None else acc + term
    return ZERO if acc is None else acc


def mat_vec(m, v):
    """Constant 3×3 matrix times a component vector."""
    return tuple(lin(m[i], v) for i in range(3))


def _mul(a, b):
    if _is_zero(a) or _is_zero(b):
        return ZERO
    return a * b


def _add(a, b):
    if _is_zero(a):
        return b
    if _is_zero(b):
        return a
    return a + b


def _sub(a, b):
    if _is_zero(b):
        return a
    if _is_zero(a):
        return -b
    return a - b


def rot2(c, s, x, y):
    """Counter-clockwise planar turn of (x, y) by the angle with cosine c and sine s."""
    return _sub(_mul(c, x), _mul(s, y)), _add(_mul(s, x), _mul(c, y))


def rz(c, s, v):
    """``Rz(t) · v``."""
    x, y = rot2(c, s, v[0], v[1])
    return x, y, v[2]


def rz_t(c, s, v):
    """``Rz(t)ᵀ · v``."""
    x, y = rot2(c, -s, v[0], v[1])
    return x, y, v[2]


def ry(c, s, v):
    """``Ry(t) · v`` (z, x turn counter-clockwise)."""
    z, x = rot2(c, s, v[2], v[0])
    return x, v[1], z


def ry_t(c, s, v):
    """``Ry(t)ᵀ · v``."""
    z, x = rot2(c, -s, v[2], v[0])
    return x, v[1], z


def cross(a, b):
    """Cross product of component vectors (constants or arrays)."""
    return (
        _sub(_mul(a[1], b[2]), _mul(a[2], b[1])),
        _sub(_mul(a[2], b[0]), _mul(a[0], b[2])),
        _sub(_mul(a[0], b[1]), _mul(a[1], b[0])),
    )


def vadd(a, b):
    return tuple(_add(x, y) for x, y in zip(a, b, strict=True))


def vscale(k, a):
    return tuple(ZERO if _is_zero(x) else k * x for x in a)


def const_vec(v):
    """Constant vector as a component tuple (exact zeros become :data:`ZERO`)."""
    return tuple(float(x) for x in v)


# --------------------------------------------------------------------------------------------
# Constants per robot and tool


@dataclass(frozen=True, eq=False)
class ToolConstants:
    """Constants of one robot with one TCP (identity for the bare flange) and its loads."""

    arm: ArmGeometry
    j: np.ndarray  # (3, 3) R_flange_tcpᵀ · Kᵀ
    w_tcp: tuple  # TCP -> wrist point, TCP coordinates
    r_tcp7: tuple  # wrist point -> TCP, K7 coordinates
    h1: tuple  # mass moments (kg·mm) about the joint point, in L1, L2, L3, K5, K6, K7
    h2: tuple
    h3: tuple
    h4: tuple
    h5: tuple
    h7: tuple
    m_wrist: float  # links 4-6 and end-effector, kg
    m3: float
    m2: float


def _tool_constants(
    robot: Robot, t_flange_tcp: np.ndarray, ee_mass: float, ee_com
) -> ToolConstants:
    arm = robot.arm
    k = arm.k7_from_flange
    r_ft = t_flange_tcp[:3, :3]
    t_ft = t_flange_tcp[:3, 3]
    fw7 = arm.flange_from_wrist_k7
    pts = np.cumsum(robot.joint_origins_mm, axis=0)
    w0 = arm.wrist_point_zero
    m = robot.link_mass_kg
    com = robot.link_com_mm
    h4 = m[3] * (arm.cw.T @ (com[3] + pts[3] - w0))
    h5 = m[4] * (arm.k6_from_link5 @ (com[4] + pts[4] - w0))
    h7 = m[5] * (arm.k7_from_link6 @ (com[5] + pts[5] - w0)) + ee_mass * (
        k @ np.asarray(ee_com, dtype=float) + fw7
    )
    return ToolConstants(
        arm=arm,
        j=(k @ r_ft).T,
        w_tcp=const_vec(r_ft.T @ (-t_ft - k.T @ fw7)),
        r_tcp7=const_vec(k @ t_ft + fw7),
        h1=const_vec(m[0] * (arm.c0.T @ com[0])),
        h2=const_vec(m[1] * (arm.c0.T @ com[1])),
        h3=const_vec(m[2] * (arm.c0.T @ com[2])),
        h4=const_vec(h4),
        h5=const_vec(h5),
        h7=const_vec(h7),
        m_wrist=float(m[3] + m[4] + m[5] + ee_mass),
        m3=float(m[2]),
        m2=float(m[1]),
    )


@lru_cache(maxsize=64)
def tool_constants(robot: Robot, ee: EndEffector | None) -> ToolConstants:
    """Cached :class:`ToolConstants` for ``robot`` with ``ee`` (None: bare flange, no load)."""
    if ee is None:
        return _tool_constants(robot, np.eye(4), 0.0, np.zeros(3))
    return _tool_constants(robot, ee.T_flange_tcp, ee.mass_kg, ee.com_mm)


# --------------------------------------------------------------------------------------------
# Angles


def kernel_angles(arm: ArmGeometry, q):
    """Kernel angles ``t`` (list of 6 arrays) of joint values ``q`` given as 6 arrays."""
    return [q[0], arm.s2 * q[1], arm.s3 * q[2], q[3], q[4] + arm.phi, q[5]]


def kernel_deltas(arm: ArmGeometry, dq):
    """Changes of the kernel angles for joint changes ``dq`` given as 6 arrays."""
    return [dq[0], arm.s2 * dq[1], arm.s3 * dq[2], dq[3], dq[4], dq[5]]


def trig_of(t):
    """``(cos, sin)`` of each kernel angle."""
    return tuple((np.cos(x), np.sin(x)) for x in t)


def trig_add(trig, dt):
    """``(cos, sin)`` of ``t + dt`` from those of ``t`` (angle addition, series for small dt)."""
    out = []
    for (c, s), d in zip(trig, dt, strict=True):
        if d.size and float(np.max(np.abs(d))) <= SERIES_MAX:
            d2 = d * d
            cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0))
            sd = d * (1.0 - d2 * ((1.0 / 6.0) - d2 * (1.0 / 120.0)))
        else:
            cd, sd = np.cos(d), np.sin(d)
        out.append((c * cd - s * sd, s * cd + c * sd))
    return tuple(out)


def status_bits(arm: ArmGeometry, q):
    """KUKA Status bits (bit0 behind axis 1, bit1 elbow up, bit2 wrist flipped) as int arrays."""
    c2, s2 = np.cos(arm.s2 * q[1]), np.sin(arm.s2 * q[1])
    c3, s3 = np.cos(arm.s3 * q[2]), np.sin(arm.s3 * q[2])
    v = ry(c3, s3, const_vec(arm.d4))
    v = ry(c2, s2, vadd(const_vec(arm.d3), v))
    x_arm = arm.d2[0] + v[0]
    two_pi = 2.0 * np.pi
    elbow = q[2] - arm.q3_stretched
    elbow = elbow - two_pi * np.ceil((elbow - np.pi) / two_pi)
    wrist = q[4] + arm.phi_wrist
    wrist = wrist - two_pi * np.ceil((wrist - np.pi) / two_pi)
    return (x_arm < 0).astype(np.int64) + 2 * (elbow >= 0) + 4 * (wrist < 0)


def branch_signs(arm: ArmGeometry, status):
    """Signs (front/back, elbow, wrist) of the IK branch with the given KUKA Status."""
    status = np.asarray(status, dtype=np.int64)
    sf = np.where(status & 1, -1.0, 1.0)
    se = np.where(status & 2, arm.s3, -arm.s3)
    sw = np.where(status & 4, -1.0, 1.0) * arm.wrist_sign
    if status.ndim == 0:
        return float(sf), float(se), float(sw)
    return sf, se, sw


# --------------------------------------------------------------------------------------------
# Inverse kinematics of one branch


def ik_branch(tc: ToolConstants, rot, pos, sf, se, sw):
    """Closed-form IK of one branch for TCP poses given as components.

    Parameters
    ----------
    tc : ToolConstants
    rot : 3×3 nested tuple of arrays (n,)
        ``R_base_tcp`` entries.
    pos : tuple of 3 arrays (n,)
        TCP position in the base frame, mm.
    sf, se, sw : float or array (n,)
        Branch signs from :func:`branch_signs`.

    Returns
    -------
    q : list of 6 arrays (n,)
        Joint values, rad, in (-π, π]; meaningless where not ``ok``.
    ok : array of bool (n,)
    trig : tuple of 6 (cos, sin) pairs of the kernel angles.
    """
    arm = tc.arm
    c0 = arm.c0
    # Wrist point and wrist rotation target in canonical base coordinates B'.
    wb = tuple(_add(_sub(pos[i], float(arm.p1[i])), lin(tc.w_tcp, rot[i])) for i in range(3))
    d = tuple(lin(c0[:, k], wb) for k in range(3))
    a_rows = [[lin(tc.j[:, jj], rot[i]) for jj in range(3)] for i in range(3)]
    e = [
        [lin(c0[:, k], (a_rows[0][jj], a_rows[1][jj], a_rows[2][jj])) for jj in range(3)]
        for k in range(3)
    ]

    # Joint 1: the wrist point lies at (x_arm, b) in the plane turning with axis 1.
    dx, dy, dz = d
    rho2 = dx * dx + dy * dy
    r2 = rho2 - arm.b * arm.b
    ok = r2 >= -REACH1_TOL
    x_arm = sf * np.sqrt(np.maximum(r2, 0.0))
    if arm.b == 0.0:
        cn, sn = dx * x_arm, dy * x_arm
    else:
        cn, sn = dx * x_arm + dy * arm.b, dy * x_arm - dx * arm.b
    if rho2.min() > 0.0:
        inv = 1.0 / rho2
        c1, s1 = cn * inv, sn * inv
    else:  # wrist point on axis 1: A1 is free, take 0
        inv = 1.0 / np.where(rho2 > 0.0, rho2, 1.0)
        c1 = np.where(rho2 > 0.0, cn * inv, 1.0)
        s1 = sn * inv
    q1 = np.arctan2(s1, c1)

    # Joints 2 and 3: planar two-link problem in (X, Y) = (x', -z') of the arm plane.
    big_x = x_arm - arm.d2[0]
    big_y = float(arm.d2[2]) - dz
    dd = big_x * big_x + big_y * big_y
    cg = (dd - (arm.l2 * arm.l2 + arm.l3 * arm.l3)) * (0.5 / (arm.l2 * arm.l3))
    ok &= np.abs(cg) <= 1.0 + REACH2_TOL
    cg = np.minimum(np.maximum(cg, -1.0), 1.0)
    sg = se * np.sqrt(1.0 - cg * cg)
    cgam0, sgam0 = np.cos(arm.gamma0), np.sin(arm.gamma0)
    # θ3 = γ - γ0
    c3 = cg * cgam0 + sg * sgam0
    s3 = sg * cgam0 - cg * sgam0
    l2x, l2y = float(arm.d3[0]), float(-arm.d3[2])
    l3x, l3y = float(arm.d4[0]), float(-arm.d4[2])
    ex, ey = rot2(c3, s3, l3x, l3y)
    ex, ey = _add(ex, l2x), _add(ey, l2y)
    # θ2 = angle(D) - angle(E)
    cn2 = ex * big_x + ey * big_y
    sn2 = ex * big_y - ey * big_x
    norm = 1.0 / np.sqrt(cn2 * cn2 + sn2 * sn2)
    c2 = cn2 * norm
    s2 = sn2 * norm
    th2 = np.arctan2(s2, c2)
    th3 = np.arctan2(s3, c3)
    c23 = c2 * c3 - s2 * s3
    s23 = s2 * c3 + c2 * s3

    # Wrist: Rz(q4) Ry(β) Rz(q6) = Q · Ry(θ23)ᵀ · Rz(q1)ᵀ · E.
    r0 = [c1 * e[0][jj] + s1 * e[1][jj] for jj in range(3)]
    r1 = [c1 * e[1][jj] - s1 * e[0][jj] for jj in range(3)]
    r2w = e[2]
    b0 = [c23 * r0[jj] - s23 * r2w[jj] for jj in range(3)]
    b2 = [s23 * r0[jj] + c23 * r2w[jj] for jj in range(3)]
    qm = arm.q

    def m_entry(i, jj):
        return lin(qm[i], (b0[jj], r1[jj], b2[jj]))

    m02, m12, m22 = m_entry(0, 2), m_entry(1, 2), m_entry(2, 2)
    m20, m21 = m_entry(2, 0), m_entry(2, 1)
    sb_abs = np.sqrt(m02 * m02 + m12 * m12)
    regular = sb_abs > WRIST_EPS
    inv_sb = sw / np.where(regular, sb_abs, 1.0)
    cb = m22
    sb = sw * sb_abs
    c4 = np.where(regular, m02 * inv_sb, 1.0)
    s4 = m12 * inv_sb * regular
    c6r, s6r = -m20 * inv_sb, m21 * inv_sb
    if np.all(regular):
        c6, s6 = c6r, s6r
    else:  # β = 0 (Rz(q4 + q6)) or β = π (Rz(q4)·Ry(π)·Rz(q6)); q4 := 0
        m00, m10 = m_entry(0, 0), m_entry(1, 0)
        sgn = np.where(cb >= 0.0, 1.0, -1.0)
        nrm = 1.0 / np.sqrt(m00 * m00 + m10 * m10)
        c6 = np.where(regular, c6r, sgn * m00 * nrm)
        s6 = np.where(regular, s6r, m10 * nrm)
    q4 = np.arctan2(s4, c4)
    beta = np.arctan2(sb, cb)
    q6 = np.arctan2(s6, c6)

    two_pi = 2.0 * np.pi
    q2 = arm.s2 * th2
    q3 = arm.s3 * th3
    q5 = beta - arm.phi
    if arm.phi != 0.0:
        q5 = q5 - two_pi * np.ceil((q5 - np.pi) / two_pi)
    q = [q1, q2, q3, q4, q5, q6]
    q = [np.where(x <= -np.pi, x + two_pi, x) for x in q]
    ok &= np.isfinite(c2)
    trig = ((c1, s1), (c2, s2), (c3, s3), (c4, s4), (cb, sb), (c6, s6))
    return q, ok, trig


# --------------------------------------------------------------------------------------------
# Statics: Eq. 3-5, wrench propagation from the TCP and the centres of mass to every joint


def joint_torque_kernel(tc: ToolConstants, trig, force, gravity, moment=None):
    """Torques the loads exert about the joint axes, N·mm (Eq. 3-5).

    Every load wrench is moved to the next joint with the force-moment transform of Eq. 3,
    ``τ_A = V × R F_B + R τ_B`` and ``F_A = R F_B``: here each wrench is written in the frame of
    the link it acts on, the rotations are the joint turns and ``V`` the constant link vectors.

    Parameters
    ----------
    tc : ToolConstants
    trig : tuple of 6 (cos, sin) pairs of the kernel angles.
    force, gravity, moment : component tuples in canonical base coordinates B'.
        TCP force (N), gravity per kilogram (N/kg = mm/s² · 1e-3), TCP moment (N·mm) or None.

    Returns
    -------
    tuple of 6 arrays (or 0.0) : τ1..τ6
    """
    arm = tc.arm
    (c1, s1), (c2, s2), (c3, s3), (c4, s4), (cb, sb), (c6, s6) = trig
    vecs = [force, gravity] + ([moment] if moment is not None else [])
    l1 = [rz_t(c1, s1, v) for v in vecs]
    l2 = [ry_t(c2, s2, v) for v in l1]
    l3 = [ry_t(c3, s3, v) for v in l2]
    w = [mat_vec(arm.q, v) for v in l3]
    k5 = [rz_t(c4, s4, v) for v in w]
    k6 = [ry_t(cb, sb, v) for v in k5]
    k7 = [rz_t(c6, s6, v) for v in k6]

    # Joint 6 (frame K7, axis z): TCP wrench, link 6 and end-effector weight about the wrist point.
    m7 = vadd(cross(tc.r_tcp7, k7[0]), cross(tc.h7, k7[1]))
    if moment is not None:
        m7 = vadd(m7, k7[2])
    tau6 = m7[2]
    # Joint 5 (frame K6, axis y): + link 5.
    m6 = vadd(rz(c6, s6, m7), cross(tc.h5, k6[1]))
    tau5 = m6[1]
    # Joint 4 (frame K5, axis z): + link 4.
    m5 = vadd(ry(cb, sb, m6), cross(tc.h4, k5[1]))
    tau4 = m5[2]
    # Joint 3 (frame L3, axis ±y): wrist force moved from the wrist point, + link 3.
    f4 = vadd(l3[0], vscale(tc.m_wrist, l3[1]))
    m3 = vadd(
        vadd(mat_vec(arm.q.T, rz(c4, s4, m5)), cross(const_vec(arm.d4), f4)), cross(tc.h3, l3[1])
    )
    tau3 = lin((arm.s3,), (m3[1],))
    # Joint 2 (frame L2, axis ±y): + link 2.
    f3 = vadd(l2[0], vscale(tc.m_wrist + tc.m3, l2[1]))
    m2 = vadd(vadd(ry(c3, s3, m3), cross(const_vec(arm.d3), f3)), cross(tc.h2, l2[1]))
    tau2 = lin((arm.s2,), (m2[1],))
    # Joint 1 (frame L1, axis z): + link 1.
    f2 = vadd(l1[0], vscale(tc.m_wrist + tc.m3 + tc.m2, l1[1]))
    m1 = vadd(vadd(ry(c2, s2, m2), cross(const_vec(arm.d2), f2)), cross(tc.h1, l1[1]))
    tau1 = m1[2]
    return tau1, tau2, tau3, tau4, tau5, tau6


# --------------------------------------------------------------------------------------------
# Forward kinematics of a point fixed to link 6


def point_position_kernel(arm: ArmGeometry, trig, r7):
    """Position of a point fixed to link 6 relative to joint 1's origin, in B' coordinates.

    ``p = Rz(q1)[d2 + Ry(θ2)[d3 + Ry(θ3)[d4 + Qᵀ Rz(q4) Ry(β) Rz(q6) r7]]]``.

    Parameters
    ----------
    trig : tuple of 6 (cos, sin) pairs (arrays of any common shape).
    r7 : tuple of 3 floats
        The point relative to the wrist point in K7 coordinates, mm.
    """
    (c1, s1), (c2, s2), (c3, s3), (c4, s4), (cb, sb), (c6, s6) = trig
    v = rz(c6, s6, r7)
    v = ry(cb, sb, v)
    v = rz(c4, s4, v)
    v = vadd(mat_vec(arm.q.T, v), const_vec(arm.d4))
    v = vadd(ry(c3, s3, v), const_vec(arm.d3))
    v = vadd(ry(c2, s2, v), const_vec(arm.d2))
    return rz(c1, s1, v)
