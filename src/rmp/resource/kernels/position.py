"""Forward kinematics of a point fixed to link 6, and its displacement when the joints deflect
(Eq. 9), for a chunk of configurations (frames of :mod:`rmp.resource.geometry`)."""

from __future__ import annotations

from rmp.resource.geometry import ArmGeometry
from rmp.resource.kernels.joint_trig import JointTrig
from rmp.resource.kernels.soa import Vec3, const_vec3, mat_vec, ry, rz, vadd


def point_position(arm: ArmGeometry, trig: JointTrig, r7: Vec3) -> Vec3:
    """Position of a point fixed to link 6 relative to joint 1's origin, in B' coordinates, mm.

    ``p = Rz(q1)[d2 + Ry(θ2)[d3 + Ry(θ3)[d4 + Qᵀ Rz(q4) Ry(β) Rz(q6) r7]]]``, with ``r7`` the
    point relative to the wrist point in K7 coordinates.
    """
    v = rz(trig.q4, ry(trig.beta, rz(trig.q6, r7)))
    v = vadd(mat_vec(arm.q.T, v), const_vec3(arm.d4))
    v = vadd(ry(trig.theta3, v), const_vec3(arm.d3))
    v = vadd(ry(trig.theta2, v), const_vec3(arm.d2))
    return rz(trig.q1, v)


def point_displacement(arm: ArmGeometry, trig: JointTrig, deflected: JointTrig, r7: Vec3) -> Vec3:
    """``p(q + δq) − p(q)`` of :func:`point_position` in robot base coordinates, mm (Eq. 9)."""
    p0 = point_position(arm, trig, r7)
    p1 = point_position(arm, deflected, r7)
    return mat_vec(arm.c0, Vec3(*(b - a for a, b in zip(p0, p1, strict=True))))
