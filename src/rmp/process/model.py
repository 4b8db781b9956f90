"""The process model: ``T_p^proc(δα)`` (Eq. 2), the free DoF bounds and the milling force.

``T_p^proc(δα) = [R_eul(α+δα, β, γ) | (x, y, z)]`` with KUKA Euler angles
``R = Rz(A)·Ry(B)·Rx(C)``, ``A = α + δα``; (x, y, z, α, β, γ) are the process XML's Fixed
values (α the nominal value of the A Range), δα ∈ [δα_min, δα_max] the Range bounds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path

import numpy as np

from rmp.errors import InputError
from rmp.process.force import (
    engagement_angle_deg,
    engagement_arc_rad,
    feed_per_tooth,
    kienzle_kc,
    mean_chip_thickness,
    mean_force_vector,
    tangential_force,
)
from rmp.process.listing import ProcessDescription, read_process_xml
from rmp.process.materials import Material
from rmp.resource.rotations import matrix_from_abc


@dataclass(frozen=True, eq=False)
class ProcessModel:
    """Listing 1, Eq. 2 and section 4.2.1 for one job (internal units: mm, deg, N, 1/min).

    ``force_N`` is the paper's mean tangential force on one engaged cutting edge,
    ``force_vector_N`` the mean force of the workpiece on the tool over a revolution, in the
    process frame (x feed, z tool axis into the work); conventions in :mod:`rmp.process.force`.
    ``mode`` is ``slot`` (a_e = d), ``climb`` or ``conventional``; ``warnings`` are the process
    XML's (wrong Listing 1 units, unknown parameters, cutter mismatch, offset side).
    """

    spindle_speed_rpm: float
    feed_mm_min: float
    entering_feed_mm_min: float
    depth_mm: float  # a_p
    radial_engagement_mm: float  # a_e
    tool_diameter_mm: float
    teeth: int
    offset_mm: np.ndarray  # (3,) Fixed X, Y, Z
    offset_abc_deg: np.ndarray  # (3,) α (nominal A), Fixed B, C
    dalpha_min_deg: float
    dalpha_max_deg: float
    force_N: float
    force_vector_N: np.ndarray  # (3,)
    name: str = "Milling"
    mode: str = "climb"
    material: Material | None = None
    feed_per_tooth_mm: float = 0.0
    engagement_deg: float = 0.0
    mean_chip_mm: float = 0.0
    kc_N_mm2: float = 0.0
    engaged_teeth: float = 0.0
    cutting_speed_m_min: float = 0.0
    cutting_power_W: float = 0.0
    warnings: tuple[str, ...] = field(default=())
    path: Path | None = None  # the process XML, named in errors about the process

    def frames(self, dalpha_deg) -> np.ndarray:
        """``T_p^proc(δα)``: ``dalpha_deg`` array-like (...,) degrees -> (..., 4, 4)."""
        da = np.asarray(dalpha_deg, float)
        a, b, c = self.offset_abc_deg
        T = np.zeros(da.shape + (4, 4))
        abc = np.stack(np.broadcast_arrays(a + da, float(b), float(c)), axis=-1)
        T[..., :3, :3] = matrix_from_abc(abc)
        T[..., :3, 3] = self.offset_mm
        T[..., 3, 3] = 1.0
        return T


def build_process_model(
    desc: ProcessDescription,
    material: Material,
    cutter_diameter_mm: float | None = None,
) -> ProcessModel:
    """Process model from a checked description and the workpiece material.

    ``cutter_diameter_mm`` (the mounted tool's cutter) is used when the XML has no ToolDiameter; a
    differing ToolDiameter gives a warning (the tool file's TCP belongs to the mounted cutter).
    """
    path = desc.path
    warnings = list(desc.warnings)
    d = desc.value("ToolDiameter")
    if d is None:
        if cutter_diameter_mm is None:
            raise InputError(
                "Parameter ToolDiameter is missing (and the cell names no cutter)", path
            )
        d = float(cutter_diameter_mm)
        warnings.append(f"ToolDiameter not given: using the tool's cutter, {d:g} mm")
    elif cutter_diameter_mm is not None and abs(d - cutter_diameter_mm) > 1e-9:
        warnings.append(
            f"ToolDiameter {d:g} mm differs from the tool's cutter ({cutter_diameter_mm:g} mm); "
            "check the TCP of the tool, or select the job's tool (docs/job-format.md)"
        )
    a_e = desc.value("RadialEngagement", d)
    if a_e > d + 1e-12:
        raise InputError(
            f"Parameter RadialEngagement: a_e = {a_e:g} mm exceeds the tool diameter {d:g} mm",
            path,
        )
    n = desc.value("SpindleSpeed")
    vf = desc.value("FeedRate")
    a_p = desc.value("DeepCut")
    z = int(round(desc.value("NrToolTeeth")))
    v_enter = desc.value("EnteringFeedRate", vf)

    f_z = float(feed_per_tooth(vf, n, z))
    dphi = float(engagement_angle_deg(a_e, d))
    h_m = float(mean_chip_thickness(f_z, a_e, d))
    k_c = float(kienzle_kc(h_m, material.kc11_N_mm2, material.mc))
    force = float(tangential_force(a_p, h_m, k_c))
    slot = a_e >= d - 1e-12
    mode = desc.mode
    t1, t2 = (-np.pi / 2, np.pi / 2) if slot else engagement_arc_rad(a_e, d, mode)
    K_t = k_c
    vec = mean_force_vector(z, a_p, f_z, K_t, material.kr_kt * K_t, material.ka_kt * K_t, t1, t2)
    engaged = z * dphi / 360.0
    v_c = np.pi * d * n / 1000.0  # m/min
    power = engaged * force * v_c / 60.0

    frame = desc.frame
    offset = np.array([frame["X"].value, frame["Y"].value, frame["Z"].value])
    abc = np.array([frame["A"].value, frame["B"].value, frame["C"].value])
    if not slot and abs(offset[1]) > 1e-9:
        material_side = -np.sign(offset[1])  # the cutter sits on the offset side
        implied = "climb" if material_side > 0 else "conventional"
        if implied != mode:
            warnings.append(
                f"process mode is {mode}, but the Y offset {offset[1]:g} mm puts the material "
                f"on the {'+' if material_side > 0 else '-'}y side: that is {implied} milling "
                "with a clockwise spindle"
            )
    for v in (offset, abc, vec):
        v.setflags(write=False)
    return ProcessModel(
        spindle_speed_rpm=float(n),
        feed_mm_min=float(vf),
        entering_feed_mm_min=float(v_enter),
        depth_mm=float(a_p),
        radial_engagement_mm=float(a_e),
        tool_diameter_mm=float(d),
        teeth=z,
        offset_mm=offset,
        offset_abc_deg=abc,
        dalpha_min_deg=float(frame["A"].min),
        dalpha_max_deg=float(frame["A"].max),
        force_N=force,
        force_vector_N=vec,
        name=desc.name,
        mode="slot" if slot else mode,
        material=material,
        feed_per_tooth_mm=f_z,
        engagement_deg=dphi,
        mean_chip_mm=h_m,
        kc_N_mm2=k_c,
        engaged_teeth=engaged,
        cutting_speed_m_min=float(v_c),
        cutting_power_W=float(power),
        warnings=tuple(warnings),
        path=None if path is None else Path(path),
    )


def load_process(
    path: str | PathLike, material: Material, cutter_diameter_mm: float | None = None
) -> ProcessModel:
    """Read a process XML (Listing 1 form) and build its :class:`ProcessModel`."""
    return build_process_model(read_process_xml(path), material, cutter_diameter_mm)
