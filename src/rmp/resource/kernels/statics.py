"""Joint torques of a chunk of configurations, Eq. 3-5: wrench propagation from the TCP and the
centres of mass to every joint (frames of :mod:`rmp.resource.geometry`).

Every load wrench is moved to the next joint with the force-moment transform of Eq. 3,
``τ_A = V × R F_B + R τ_B`` and ``F_A = R F_B``: each wrench is written in the frame of the link
it acts on, the rotations are the joint turns and ``V`` the constant link vectors.
"""

from __future__ import annotations

from typing import NamedTuple

from rmp.resource.kernels.joint_trig import JointTrig
from rmp.resource.kernels.soa import (
    Vec3,
    const_vec3,
    cross,
    inverse,
    mat_vec,
    ry,
    rz,
    vadd,
    vadd_new,
    vscale,
    weighted_sum,
)
from rmp.resource.kernels.tool import ToolConstants


class FrameLoads(NamedTuple):
    """The loads (force, gravity per kg[, moment], each a Vec3) in each link frame."""

    l1: list
    l2: list
    l3: list
    k5: list
    k6: list
    k7: list


def loads_in_link_frames(tc: ToolConstants, trig: JointTrig, loads: list) -> FrameLoads:
    """Base (B') load vectors turned into L1, L2, L3 and K5, K6, K7 coordinates."""
    back = JointTrig(*(inverse(t) for t in trig))  # Rz(t)ᵀ = Rz(-t), Ry(t)ᵀ = Ry(-t)
    l1 = [rz(back.q1, v) for v in loads]
    l2 = [ry(back.theta2, v) for v in l1]
    l3 = [ry(back.theta3, v) for v in l2]
    w = [mat_vec(tc.arm.q, v) for v in l3]
    k5 = [rz(back.q4, v) for v in w]
    k6 = [ry(back.beta, v) for v in k5]
    k7 = [rz(back.q6, v) for v in k6]
    return FrameLoads(l1, l2, l3, k5, k6, k7)


def wrist_moments(tc: ToolConstants, trig: JointTrig, fl: FrameLoads) -> tuple:
    """Moments about the wrist point in K7, K6 and K5 coordinates (joints 6, 5, 4)."""
    m7 = vadd_new(cross(tc.tcp_in_k7, fl.k7[0]), cross(tc.mass_moment_link6, fl.k7[1]))
    if len(fl.k7) > 2:
        m7 = vadd(m7, fl.k7[2])
    m6 = vadd_new(rz(trig.q6, m7), cross(tc.mass_moment_link5, fl.k6[1]))
    m5 = vadd_new(ry(trig.beta, m6), cross(tc.mass_moment_link4, fl.k5[1]))
    return m7, m6, m5


def _moment_at_joint(turned: Vec3, link: Vec3, force: Vec3, mass_moment: Vec3, gravity: Vec3):
    """Eq. 3 for one link: ``R τ_B + V × F + h × g`` (h the link's mass moment)."""
    return vadd_new(vadd_new(turned, cross(link, force)), cross(mass_moment, gravity))


def arm_moments(tc: ToolConstants, trig: JointTrig, fl: FrameLoads, m5: Vec3) -> tuple:
    """Moments about joints 3, 2, 1 in L3, L2, L1 coordinates; the wrist force acts at the
    wrist point, the link weights at their centres of mass."""
    arm = tc.arm
    mass = tc.mass_wrist_kg
    f4 = vadd_new(fl.l3[0], vscale(mass, fl.l3[1]))
    m4 = mat_vec(arm.q.T, rz(trig.q4, m5))
    m3 = _moment_at_joint(m4, const_vec3(arm.d4), f4, tc.mass_moment_link3, fl.l3[1])
    mass = mass + tc.mass_link3_kg
    f3 = vadd_new(fl.l2[0], vscale(mass, fl.l2[1]))
    m2 = _moment_at_joint(
        ry(trig.theta3, m3), const_vec3(arm.d3), f3, tc.mass_moment_link2, fl.l2[1]
    )
    mass = mass + tc.mass_link2_kg
    f2 = vadd_new(fl.l1[0], vscale(mass, fl.l1[1]))
    m1 = _moment_at_joint(
        ry(trig.theta2, m2), const_vec3(arm.d2), f2, tc.mass_moment_link1, fl.l1[1]
    )
    return m3, m2, m1


def joint_torque_kernel(tc: ToolConstants, trig: JointTrig, force, gravity, moment=None):
    """Torques the loads exert about the joint axes, N·mm (Eq. 5: the moment along each axis).

    Parameters
    ----------
    tc : ToolConstants
    trig : JointTrig
    force, gravity, moment : Vec3 in canonical base coordinates B'
        TCP force (N), gravity per kilogram (N/kg = mm/s² · 1e-3), TCP moment (N·mm) or None.

    Returns
    -------
    tuple of 6 arrays (n,) (or the float 0.0) : τ1..τ6
    """
    loads = [force, gravity] + ([moment] if moment is not None else [])
    fl = loads_in_link_frames(tc, trig, loads)
    m7, m6, m5 = wrist_moments(tc, trig, fl)
    m3, m2, m1 = arm_moments(tc, trig, fl, m5)
    arm = tc.arm
    tau3 = weighted_sum((arm.s3,), (m3.y,))
    tau2 = weighted_sum((arm.s2,), (m2.y,))
    return m1.z, tau2, tau3, m5.z, m6.y, m7.z
