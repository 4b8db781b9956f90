"""The process model: ``T_p^proc(δα)`` (Eq. 2), the free DoF bounds and the milling force.

``T_p^proc(δα) = [R_eul(α+δα, β, γ) | (x, y, z)]`` with KUKA Euler angles
``R = Rz(A)·Ry(B)·Rx(C)``, ``A = α + δα``; (x, y, z, α, β, γ) are the process XML's Fixed
values (α the nominal value of the A Range), δα ∈ [δα_min, δα_max] the Range bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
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


@dataclass(frozen=True)
class EntryPlan:
    """How the tool enters, leaves and steps down (docs/job-format.md "Entry, exit, passes").

    ``lead_in``/``lead_out`` are ``arc``, ``ramp`` or ``none`` (``none`` in: today's straight
    plunge onto the first path point; out: straight retract). ``n_passes`` passes of
    ``step_mm`` = TotalDepth / n each; the job's contour is the last pass. ``overlap_mm`` is
    milled again past the start of a closed contour. ``new_style``: the process XML gives any
    of the entry/pass parameters (then the arc/ramp defaults apply).
    """

    lead_in: str = "none"
    lead_out: str = "none"
    lead_radius_mm: float = 0.0
    ramp_angle_deg: float = 3.0
    overlap_mm: float = 0.0
    total_depth_mm: float = 0.0
    step_mm: float = 0.0
    n_passes: int = 1
    new_style: bool = False

    def pass_shift_mm(self, i: int) -> float:
        """Shift of pass ``i`` (0-based) along the tool axis from the contour: −(n−1−i)·a_p."""
        return -(self.n_passes - 1 - i) * self.step_mm


#: Parameters that make a process XML use the entry, exit and pass model.
ENTRY_PARAMETERS = ("TotalDepth", "LeadRadius", "RampAngle", "Overlap")
#: Default ramp angle (deg) and overlap on closed contours (mm) of a new-style process.
DEFAULT_RAMP_DEG = 3.0
DEFAULT_OVERLAP_MM = 1.0


def entry_plan(desc: ProcessDescription, d: float, a_e: float) -> EntryPlan:
    """Entry, exit and passes of a process: defaults per docs/job-format.md.

    Passes: n = ceil(TotalDepth / DeepCut) of a_p = TotalDepth / n. Lead defaults (new-style
    process only): an arc in and out with a lateral tool offset (not a slot), a ramp in and a
    straight retract for slots and contours without offset.
    """
    step = float(desc.value("DeepCut"))
    total = float(desc.value("TotalDepth", step))
    n = max(1, math.ceil(total / step - 1e-9))
    new = any(k in desc.parameters for k in ENTRY_PARAMETERS) or bool(desc.choices)
    off = desc.frame
    lateral = math.hypot(off["X"].value, off["Y"].value) > 1e-9 and a_e < d - 1e-12
    lead_in = desc.choice("LeadIn", ("arc" if lateral else "ramp") if new else "none")
    lead_out = desc.choice("LeadOut", ("arc" if lateral else "none") if new else "none")
    return EntryPlan(
        lead_in=lead_in,
        lead_out=lead_out,
        lead_radius_mm=float(desc.value("LeadRadius", d / 2.0)),
        ramp_angle_deg=float(desc.value("RampAngle", DEFAULT_RAMP_DEG)),
        overlap_mm=float(desc.value("Overlap", DEFAULT_OVERLAP_MM if new else 0.0)),
        total_depth_mm=total,
        step_mm=total / n,
        n_passes=n,
        new_style=new,
    )


def feed_rate(desc: ProcessDescription, n: float, z: int) -> float:
    """v_f in mm/min: FeedRate, or f_z·z·n from FeedPerTooth; both given must agree (1e-6)."""
    vf, f_z = desc.value("FeedRate"), desc.value("FeedPerTooth")
    if f_z is None:
        return float(vf)
    from_fz = float(f_z) * z * float(n)
    if vf is not None and not math.isclose(vf, from_fz, rel_tol=1e-6):
        raise InputError(
            f"Parameter FeedRate {vf:g} mm/min disagrees with FeedPerTooth {f_z:g} mm x "
            f"{z} teeth x {n:g} 1/min = {from_fz:g} mm/min (give one of them)",
            desc.path,
        )
    return from_fz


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
    entry: EntryPlan = field(default_factory=lambda: EntryPlan())

    @property
    def n_passes(self) -> int:
        """Number of depth passes (``entry.n_passes``)."""
        return self.entry.n_passes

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
    z = int(round(desc.value("NrToolTeeth")))
    vf = feed_rate(desc, n, z)
    entry = entry_plan(desc, d, a_e)
    a_p = entry.step_mm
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
        entry=entry,
    )


def pass_process(process: ProcessModel, i: int) -> ProcessModel:
    """The process of depth pass ``i`` (0-based): the offset shifted along the tool axis by
    :meth:`EntryPlan.pass_shift_mm` (the force already uses the pass's a_p)."""
    if process.n_passes == 1:
        return process
    offset = np.array(process.offset_mm, float)
    offset[2] += process.entry.pass_shift_mm(i)
    offset.setflags(write=False)
    return replace(process, offset_mm=offset)


def load_process(
    path: str | PathLike, material: Material, cutter_diameter_mm: float | None = None
) -> ProcessModel:
    """Read a process XML (Listing 1 form) and build its :class:`ProcessModel`."""
    return build_process_model(read_process_xml(path), material, cutter_diameter_mm)
