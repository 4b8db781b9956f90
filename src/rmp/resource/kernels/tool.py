"""Constants of one robot carrying one tool, in the kernel frames of :mod:`rmp.resource.geometry`.

Computed once per (robot, end-effector) pair: the TCP relative to the wrist point, and the mass
moments (mass × centre-of-mass lever, kg·mm) of every link about its joint point, which the
statics kernel (Eq. 3-5) multiplies by gravity.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from rmp.resource.geometry import ArmGeometry
from rmp.resource.kernels.soa import Vec3, const_vec3
from rmp.resource.robot import EndEffector, Robot


@dataclass(frozen=True, eq=False)
class ToolConstants:
    """Constants of one robot with one TCP (the flange for no tool) and the tool's weight.

    Attributes
    ----------
    arm : ArmGeometry
    tcp_from_k7 : ndarray, shape (3, 3)
        Maps K7 (link 6) coordinates to TCP coordinates, ``(R_K7_flange · R_flange_tcp)ᵀ``.
    wrist_in_tcp : Vec3
        TCP → wrist point in TCP coordinates, mm.
    tcp_in_k7 : Vec3
        Wrist point → TCP in K7 coordinates, mm.
    mass_moment_link1, mass_moment_link2, mass_moment_link3 : Vec3
        Mass moments of links 1-3 about joints 1-3 in L1, L2, L3 coordinates, kg·mm.
    mass_moment_link4, mass_moment_link5 : Vec3
        Mass moments of links 4 and 5 about the wrist point in K5 and K6 coordinates, kg·mm.
    mass_moment_link6 : Vec3
        Mass moment of link 6 and the end-effector about the wrist point in K7, kg·mm.
    mass_wrist_kg : float
        Links 4-6 and the end-effector.
    mass_link3_kg, mass_link2_kg : float
    """

    arm: ArmGeometry
    tcp_from_k7: np.ndarray
    wrist_in_tcp: Vec3
    tcp_in_k7: Vec3
    mass_moment_link1: Vec3
    mass_moment_link2: Vec3
    mass_moment_link3: Vec3
    mass_moment_link4: Vec3
    mass_moment_link5: Vec3
    mass_moment_link6: Vec3
    mass_wrist_kg: float
    mass_link3_kg: float
    mass_link2_kg: float


def _tool_constants(
    robot: Robot, t_flange_tcp: np.ndarray, ee_mass: float, ee_com
) -> ToolConstants:
    arm = robot.arm
    k7_from_flange = arm.k7_from_flange
    r_flange_tcp = t_flange_tcp[:3, :3]
    p_flange_tcp = t_flange_tcp[:3, 3]
    flange_in_k7 = arm.flange_from_wrist_k7
    joint_points = np.cumsum(robot.joint_origins_mm, axis=0)
    wrist0 = arm.wrist_point_zero
    m = robot.link_mass_kg
    com = robot.link_com_mm
    link4 = m[3] * (arm.cw.T @ (com[3] + joint_points[3] - wrist0))
    link5 = m[4] * (arm.k6_from_link5 @ (com[4] + joint_points[4] - wrist0))
    link6 = m[5] * (arm.k7_from_link6 @ (com[5] + joint_points[5] - wrist0)) + ee_mass * (
        k7_from_flange @ np.asarray(ee_com, dtype=float) + flange_in_k7
    )
    return ToolConstants(
        arm=arm,
        tcp_from_k7=(k7_from_flange @ r_flange_tcp).T,
        wrist_in_tcp=const_vec3(r_flange_tcp.T @ (-p_flange_tcp - k7_from_flange.T @ flange_in_k7)),
        tcp_in_k7=const_vec3(k7_from_flange @ p_flange_tcp + flange_in_k7),
        mass_moment_link1=const_vec3(m[0] * (arm.c0.T @ com[0])),
        mass_moment_link2=const_vec3(m[1] * (arm.c0.T @ com[1])),
        mass_moment_link3=const_vec3(m[2] * (arm.c0.T @ com[2])),
        mass_moment_link4=const_vec3(link4),
        mass_moment_link5=const_vec3(link5),
        mass_moment_link6=const_vec3(link6),
        mass_wrist_kg=float(m[3] + m[4] + m[5] + ee_mass),
        mass_link3_kg=float(m[2]),
        mass_link2_kg=float(m[1]),
    )


@lru_cache(maxsize=64)
def tool_constants(robot: Robot, ee: EndEffector | None) -> ToolConstants:
    """Cached :class:`ToolConstants` for ``robot`` with ``ee`` (None: bare flange, no load)."""
    if ee is None:
        return _tool_constants(robot, np.eye(4), 0.0, np.zeros(3))
    return _tool_constants(robot, ee.T_flange_tcp, ee.mass_kg, ee.com_mm)
