"""The resource model as data: robot, joint compliance (Eq. 6) and end-effector (section 4.3)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rmp.resource.geometry import ArmGeometry, derive_arm_geometry
from rmp.resource.rotations import abc_from_matrix


def _frozen(value, shape) -> np.ndarray:
    arr = np.array(value, dtype=float).reshape(shape)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class JointCompliance:
    """Piecewise joint compliance of Eq. 6 (Tables 1 and 2): torque N·mm -> deflection degrees.

    ``δq = S_c τ + S_d`` for ``τ < S_min``, ``S_e τ³ + S_f τ² + S_g τ + S_h`` for
    ``S_min ≤ τ ≤ S_max`` and ``S_a τ + S_b`` for ``τ > S_max``. Each attribute has shape (6,),
    one value per joint.
    """

    s_a: np.ndarray
    s_b: np.ndarray
    s_c: np.ndarray
    s_d: np.ndarray
    s_e: np.ndarray
    s_f: np.ndarray
    s_g: np.ndarray
    s_h: np.ndarray
    s_min: np.ndarray
    s_max: np.ndarray

    def __post_init__(self):
        for name in ("s_a", "s_b", "s_c", "s_d", "s_e", "s_f", "s_g", "s_h", "s_min", "s_max"):
            object.__setattr__(self, name, _frozen(getattr(self, name), (6,)))


@dataclass(frozen=True, eq=False)
class Robot:
    """A 6R industrial robot with spherical wrist (OPW type), all values from its robot file.

    Attributes
    ----------
    name : str
    joint_origins_mm : ndarray, shape (6, 3)
        Origin of joint i in the frame of link i-1 at the zero pose (link frames are parallel to
        the base at the zero pose), mm.
    joint_axes : ndarray, shape (6, 3)
        Unit axis of joint i in the frame of link i-1; positive joint values turn about it.
    flange_rotation : ndarray, shape (3, 3)
        Orientation of $FLANGE in the link-6 frame (origin = joint-6 origin).
    q_min, q_max : ndarray, shape (6,)
        Joint limits, rad.
    qdot_max : ndarray, shape (6,)
        Joint speed limits, rad/s.
    home : ndarray, shape (6,)
        HOME configuration, rad.
    link_mass_kg : ndarray, shape (6,)
    link_com_mm : ndarray, shape (6, 3)
        Centre of mass of link i in the link-i chain frame (origin at joint i, axes parallel to
        the base at the zero pose, turning with the link), mm. The robot file states it in its own
        centre-of-mass frame per link; see ``docs/robot-model.md``.
    compliance : JointCompliance
    joint_names : tuple of str
    arm : ArmGeometry
        Derived OPW-type constants (not an argument; computed from the chain).
    """

    name: str
    joint_origins_mm: np.ndarray
    joint_axes: np.ndarray
    flange_rotation: np.ndarray
    q_min: np.ndarray
    q_max: np.ndarray
    qdot_max: np.ndarray
    home: np.ndarray
    link_mass_kg: np.ndarray
    link_com_mm: np.ndarray
    compliance: JointCompliance
    joint_names: tuple[str, ...] = ("A1", "A2", "A3", "A4", "A5", "A6")
    arm: ArmGeometry = field(init=False, repr=False)

    def __post_init__(self):
        shapes = {
            "joint_origins_mm": (6, 3),
            "joint_axes": (6, 3),
            "flange_rotation": (3, 3),
            "q_min": (6,),
            "q_max": (6,),
            "qdot_max": (6,),
            "home": (6,),
            "link_mass_kg": (6,),
            "link_com_mm": (6, 3),
        }
        for name, shape in shapes.items():
            value = np.array(getattr(self, name), dtype=float).reshape(shape)
            if name == "joint_axes":
                value = value / np.linalg.norm(value, axis=1, keepdims=True)
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "joint_names", tuple(self.joint_names))
        arm = derive_arm_geometry(self.joint_origins_mm, self.joint_axes, self.flange_rotation)
        object.__setattr__(self, "arm", arm)


@dataclass(frozen=True, eq=False)
class EndEffector:
    """A tool on the robot flange: its weight and the tool centre point (TCP).

    Attributes
    ----------
    name : str
    mass_kg : float
    com_mm : ndarray, shape (3,)
        Centre of mass in the $FLANGE frame, mm.
    T_flange_tcp : ndarray, shape (4, 4)
        TCP frame in the $FLANGE frame (z = tool axis, out of the cutter towards the work).
    inertia_kg_m2 : ndarray, shape (3,), or None
        Principal moments of inertia about the centre of mass, kg·m² (None: not given).
    inertia_abc_deg : ndarray, shape (3,)
        Orientation A, B, C (deg) of the principal axes in $FLANGE (KUKA ``LOAD_DATA`` CM).
    """

    name: str
    mass_kg: float
    com_mm: np.ndarray
    T_flange_tcp: np.ndarray
    inertia_kg_m2: np.ndarray | None = None
    inertia_abc_deg: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "mass_kg", float(self.mass_kg))
        object.__setattr__(self, "com_mm", _frozen(self.com_mm, (3,)))
        object.__setattr__(self, "T_flange_tcp", _frozen(self.T_flange_tcp, (4, 4)))
        if self.inertia_kg_m2 is not None:
            object.__setattr__(self, "inertia_kg_m2", _frozen(self.inertia_kg_m2, (3,)))
        object.__setattr__(self, "inertia_abc_deg", _frozen(self.inertia_abc_deg, (3,)))

    @property
    def tool_data(self) -> np.ndarray:
        """The TCP as KUKA ``TOOL_DATA`` X, Y, Z (mm), A, B, C (deg), shape (6,)."""
        t = self.T_flange_tcp
        return np.concatenate([t[:3, 3], abc_from_matrix(t[:3, :3])])
