"""``load_job``: the AutomationML job file -> :class:`~rmp.job.Job` (paper sections 4 and 6.1).

The job file (CAEX 3.0) has one top-level ``InternalElement`` — the job, whose ``Name`` names
it — holding three PPR elements found by role:

* role ``Resource``: ``ExternalDataReference`` to the cell AML, relative to the cells library,
  and optionally a child with role ``Tool`` whose ``ExternalDataReference`` names a tool file
  of the library (relative to it) that replaces the cell's tool for this job;
* role ``Product`` (the workpiece): ``Frame`` (where the part lies, in the cell world, or in
  the robot base with ``FrameReference`` = ``robot_base``), ``Material``, optional
  ``ModelUnit`` (STL unit, mm), ``ExternalDataReference`` to the STL (``model/stl``), and a child
  ``InternalElement`` named ``MachiningPath`` (optional ``FeatureAngle``, ``SnapTolerance``)
  whose child elements are the edges in machining order, each with ``Edge`` (an id of
  ``rmp edges``) or ``Start`` and ``End`` (x, y, z in the STL frame), optional ``Reverse`` and
  ``MachinedFace``;
* role ``Process``: ``ExternalDataReference`` to the process XML (Listing 1 form).

Optional ``PlanningSettings`` on the job element: ``l``, ``dk``, ``DalphaStep``,
``MaxRotationRate``, ``Status``, ``WristMargin``, ``CornerSpeed``, ``BlendDistance``,
``Compensate`` (true/false: offline deflection compensation of the targets), ``SmoothAngle``
and ``ChordTolerance`` (smooth chains and arcs of the tool-centre path). The
job's STL and process XML must lie in the job's folder (or below it). The format is documented
in full in docs/job-format.md.
"""

from __future__ import annotations

import re
from os import PathLike
from pathlib import Path

import numpy as np

from rmp.errors import InputError
from rmp.filenames import unportable_name_reason
from rmp.io import caex
from rmp.io.safexml import read_xml, resolve_ref
from rmp.io.units import unit_factor
from rmp.job.cells import TOML_MIMES, find_cells_dir, load_cell, load_tool, with_tool
from rmp.job.fixtures import placed, read_static_objects
from rmp.job.frames import frame_pose
from rmp.job.model import Cell, Job
from rmp.job.sanity import check_part_size, check_path_size
from rmp.process import build_process_model, find_material, load_materials, read_process_xml
from rmp.product import (
    DEFAULT_FEATURE_ANGLE_DEG,
    DEFAULT_SNAP_TOL_MM,
    EdgeRequest,
    ProductModel,
    build_product_model,
    feature_edges,
    load_stl,
    select_edges,
)
from rmp.product.toolpath import (
    DEFAULT_CHORD_TOL_MM,
    DEFAULT_SMOOTH_ANGLE_DEG,
    OffsetError,
    check_offset_side,
)
from rmp.resource.rotations import invert_pose

STL_MIMES = ("model/stl", "model/x.stl-binary", "model/x.stl-ascii", "application/sla")
XML_MIMES = ("application/xml", "text/xml")
_JOB_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.\-]{0,63}$")

#: PlanningSettings attribute -> (settings key, kind, lower, upper) ; kind "int" = whole number
SETTINGS = {
    "l": ("l", "int", 1, 100_000),
    "dk": ("dk", "count", 1e-6, 1e6),
    "DalphaStep": ("dalpha_step_deg", "angle", 1e-3, 90.0),
    "MaxRotationRate": ("max_rotation_rate_deg_per_mm", "rotation_rate", 1e-6, 360.0),
    "Status": ("status", "int", 0, 7),
    "WristMargin": ("wrist_margin_deg", "angle", 0.0, 45.0),
    "CornerSpeed": ("corner_speed_deg_s", "angular_speed", 0.1, 500.0),
    "BlendDistance": ("blend_mm", "length", 0.0, 10.0),
    "Compensate": ("compensate", "bool", None, None),
    "CollisionClearance": ("collision_clearance_mm", "length", 0.0, 500.0),
    "SmoothAngle": ("smooth_angle_deg", "angle", 0.0, 45.0),
    "ChordTolerance": ("chord_tol_mm", "length", 1e-4, 1.0),
}


def _settings(job_ie, path: Path, warnings: list[str]) -> dict:
    out = {key: None for key, *_ in SETTINGS.values()}
    out["l"] = 100
    out["smooth_angle_deg"] = DEFAULT_SMOOTH_ANGLE_DEG  # the product model needs them at load
    out["chord_tol_mm"] = DEFAULT_CHORD_TOL_MM
    block = caex.attribute(job_ie, "PlanningSettings", path)
    if block is None:
        return out
    for sub in caex.children(block, "Attribute"):
        name = sub.get("Name")
        if name not in SETTINGS:
            warnings.append(f"unknown planning setting '{name}' ignored")
            continue
        key, kind, lo, hi = SETTINGS[name]
        if kind == "bool":
            out[key] = caex.attr_bool(block, name, path)
            continue
        if kind == "int":
            v = caex.attr_int(block, name, path)
        else:
            v = caex.attr_quantity(block, name, kind, path)
        if not lo <= v <= hi:
            raise InputError(f"planning setting {name} = {v:g} outside [{lo:g}, {hi:g}]", path)
        out[key] = v
    if out["dk"] is not None and out["dk"] > out["l"]:
        raise InputError(f"planning setting dk = {out['dk']:g} exceeds l = {out['l']}", path)
    return out


def _edge_requests(path_ie, path: Path):
    reqs = []
    for el in caex.children(path_ie, "InternalElement"):
        label = el.get("Name") or f"edge {len(reqs) + 1}"
        edge_id = caex.attr_str(el, "Edge", path)
        start = caex.vector_attr(el, "Start", "length", path)
        end = caex.vector_attr(el, "End", "length", path)
        if edge_id is not None and (start is not None or end is not None):
            raise InputError(f"edge '{label}': give either Edge or Start/End, not both", path)
        if edge_id is None and (start is None or end is None):
            raise InputError(f"edge '{label}': give an Edge id or both Start and End", path)
        reqs.append(
            EdgeRequest(
                label=label,
                edge_id=edge_id,
                start=start,
                end=end,
                reverse=caex.attr_bool(el, "Reverse", path),
                face=caex.attr_str(el, "MachinedFace", path),
            )
        )
    return reqs


def _job_tool(res_ie, path: Path, lib: Path) -> Path | None:
    """The job's own tool file (child of the Resource element with role Tool), or None."""
    tools = caex.descendants_with_role(res_ie, "Tool")
    if not tools:
        return None
    if len(tools) > 1:
        raise InputError(f"the job's Resource element has {len(tools)} tools (at most 1)", path)
    ref = caex.one_external_ref(tools[0], path, TOML_MIMES)
    return resolve_ref(ref.uri, base_dir=lib, root=lib, source=path, what="tool file")


def _check_spindle_speed(cell, process, path: Path) -> None:
    """The process's spindle speed must fit the cell's spindle interface (``$ANOUT`` ≤ 1)."""
    spindle = cell.spindle_speed
    if spindle is None or spindle.max_rpm is None:
        return
    rpm = float(process.spindle_speed_rpm)
    if rpm > spindle.max_rpm:
        raise InputError(
            f"SpindleSpeed {rpm:g} 1/min exceeds the spindle's maximum {spindle.max_rpm:g} 1/min "
            f"(cell '{cell.name}', SpindleMaxSpeed)",
            path,
        )


def read_job_element(path: Path):
    """The job's top-level InternalElement and its checked name (it names the output folder)."""
    root = read_xml(path, what="job file")
    caex.check_caex_root(root, path)
    tops = caex.instance_elements(root)
    if len(tops) != 1:
        raise InputError(
            f"a job file needs exactly one top-level InternalElement (the job), has {len(tops)}",
            path,
        )
    job_ie = tops[0]
    name = job_ie.get("Name") or Path(root.get("FileName")).stem
    if not _JOB_NAME.match(name):
        raise InputError(
            f"job name '{name}' must be 1-64 letters, digits, '_', '-' or '.' (it names the "
            "output folder)",
            path,
        )
    unportable = unportable_name_reason(name)
    if unportable is not None:
        raise InputError(f"job name '{name}' cannot name the output folder: {unportable}", path)
    return job_ie, name


def _load_resource(job_ie, p: Path, name: str, lib: Path) -> tuple[Cell, Path | None]:
    """The job's cell (the Resource element's reference into the cells library) with the job's
    own tool mounted when it selects one, and that tool file (None: the cell's tool)."""
    res_ie = caex.one_with_role(job_ie, "Resource", p, f"job '{name}'")
    ref = caex.one_external_ref(res_ie, p)
    cell_path = resolve_ref(ref.uri, base_dir=lib, root=lib, source=p, what="cell")
    cell = load_cell(cell_path, lib)
    tool_path = _job_tool(res_ie, p, lib)
    if tool_path is not None:
        cell = with_tool(cell, load_tool(tool_path))
    return cell, tool_path


def _part_placement(prod_ie, p: Path, cell: Cell) -> np.ndarray:
    """``T_base_part (4, 4)``: the workpiece ``Frame`` in the robot base (from world or base)."""
    T_ref_part = frame_pose(prod_ie, p, required=True)
    frame_ref = (caex.attr_str(prod_ie, "FrameReference", p, default="world") or "").lower()
    if frame_ref == "world":
        return invert_pose(cell.T_world_base) @ T_ref_part
    if frame_ref in ("robot_base", "robotbase", "base"):
        return T_ref_part
    raise InputError(f"FrameReference '{frame_ref}' must be world or robot_base", p)


def _workpiece_mesh(prod_ie, p: Path, job_dir: Path):
    """The workpiece STL (in mm), its path and its ``ModelUnit`` (checked as the job's error)."""
    model_unit = caex.attr_str(prod_ie, "ModelUnit", p, default="mm")
    unit_factor(model_unit, "length", f"ModelUnit of {caex.describe(prod_ie)}", p)
    stl_ref = caex.one_external_ref(prod_ie, p, STL_MIMES)
    stl_path = resolve_ref(
        stl_ref.uri, base_dir=job_dir, root=job_dir, source=p, what="workpiece STL"
    )
    return load_stl(stl_path, model_unit), stl_path, model_unit


def _machining_path(
    prod_ie, p: Path, mesh, warnings: list[str]
) -> tuple[float, float, tuple, tuple]:
    """The MachiningPath element: feature angle, snap tolerance, feature edges, selection
    (merged slivers are reported in ``warnings``)."""
    paths = [
        c for c in caex.children(prod_ie, "InternalElement") if c.get("Name") == "MachiningPath"
    ]
    if len(paths) != 1:
        raise InputError(
            f"the workpiece needs exactly one child InternalElement named MachiningPath "
            f"(has {len(paths)})",
            p,
        )
    path_ie = paths[0]
    angle = caex.attr_quantity(
        path_ie, "FeatureAngle", "angle", p, default=DEFAULT_FEATURE_ANGLE_DEG
    )
    if not 1.0 <= angle <= 179.0:
        raise InputError(f"FeatureAngle {angle:g} deg outside [1, 179] deg", p)
    tol = caex.attr_quantity(path_ie, "SnapTolerance", "length", p, default=DEFAULT_SNAP_TOL_MM)
    if not 1e-6 <= tol <= 10.0:
        raise InputError(f"SnapTolerance {tol:g} mm outside [1e-6, 10] mm", p)
    edges = feature_edges(mesh, angle)
    selected = select_edges(edges, _edge_requests(path_ie, p), tol, p, warnings)
    return float(angle), float(tol), edges, selected


def _place_product(
    selected, T_base_part: np.ndarray, settings: dict, offset_mm: float, p: Path
) -> ProductModel:
    """Algorithm 1's product model in the robot base on the tool-centre path (the process's Y
    offset); a degenerate placement is bad input."""
    try:
        return build_product_model(
            selected,
            T_base_part,
            settings["l"],
            offset_mm=offset_mm,
            smooth_angle_deg=settings["smooth_angle_deg"],
            chord_tol_mm=settings["chord_tol_mm"],
            path=p,
        )
    except ValueError as exc:  # e.g. an edge that vanishes numerically after the placement
        raise InputError(
            f"the machining path cannot be placed in the robot base: {exc}", p
        ) from None


def _load_process(
    job_ie,
    p: Path,
    name: str,
    job_dir: Path,
    lib: Path,
    material_name: str,
    cell: Cell,
    warnings: list[str],
):
    """The process model (XML next to the job), its path and the material from the library."""
    proc_ie = caex.one_with_role(job_ie, "Process", p, f"job '{name}'")
    proc_ref = caex.one_external_ref(proc_ie, p, XML_MIMES)
    proc_path = resolve_ref(
        proc_ref.uri, base_dir=job_dir, root=job_dir, source=p, what="process XML"
    )
    desc = read_process_xml(proc_path)
    material = find_material(load_materials(lib / "materials.toml"), material_name, p)
    cutter_d = None if cell.cutter is None else cell.cutter.diameter_mm
    process = build_process_model(desc, material, cutter_d)
    _check_spindle_speed(cell, process, proc_path)
    if cell.cutter is not None and cell.cutter.teeth not in (None, process.teeth):
        warnings.append(
            f"NrToolTeeth {process.teeth} differs from the tool's cutter ({cell.cutter.teeth})"
        )
    return process, proc_path, material


def _check_table(cell: Cell, mesh, T_base_part: np.ndarray, warnings: list[str]) -> None:
    """Warn when the workpiece reaches more than 1 mm below the top of the cell's table."""
    if cell.table is None:
        return
    T_world_part = cell.T_world_base @ T_base_part
    z_low = float((mesh.vertices @ T_world_part[:3, :3].T + T_world_part[:3, 3])[:, 2].min())
    below = cell.table.top_z_world_mm - z_low
    if below > 1.0:
        warnings.append(
            f"the workpiece reaches {below:.1f} mm below the top of the table '{cell.table.name}'"
        )


def _job_fixtures(job_ie, p: Path, job_dir: Path, T_world_part: np.ndarray) -> tuple:
    """The job's own static objects (clamps), their frames given in the workpiece frame."""
    objects = read_static_objects(job_ie, p, job_dir)
    return tuple(placed(o, T_world_part) for o in objects)


def _compensated_product(selected, mesh, T_base_part, settings, process, p, strict, warnings):
    """The product model on the tool-centre path, the offset side checked against the mesh.

    With ``strict`` False an offset the cutter cannot follow is a warning and the product model
    keeps the uncompensated edges (``rmp inspect``); ``rmp plan`` refuses it (exit 2).
    """
    offset = float(process.offset_mm[1])
    try:
        check_offset_side(mesh, selected, offset, process.depth_mm, process.path or p)
        return _place_product(selected, T_base_part, settings, offset, p), offset
    except OffsetError as exc:
        if strict:
            raise
        warnings.append(f"rmp plan would refuse this job: {exc.message}")
        return _place_product(selected, T_base_part, settings, 0.0, p), 0.0


def load_job(
    path: str | PathLike, cells_dir: str | PathLike | None = None, strict: bool = True
) -> Job:
    """Read and interpret an AutomationML job (all poses in the robot base frame).

    Parameters
    ----------
    path : path-like
        The job ``.aml`` file.
    cells_dir : path-like, optional
        The cells library (default: the nearest ``cells/`` folder above the job, else the
        library bundled with rmp).

    Raises
    ------
    InputError
        Anything wrong in the job, the cell, the STL, the edge selection, the process XML or the
        material, naming the file it is in; with ``strict`` (default) also a tool-radius
        offset the cutter cannot follow (:class:`~rmp.product.toolpath.OffsetError`), else that
        is a warning.
    """
    p = Path(path)
    job_ie, name = read_job_element(p)
    job_dir = p.resolve().parent
    lib = find_cells_dir(p, cells_dir)
    warnings: list[str] = []
    cell, tool_path = _load_resource(job_ie, p, name, lib)

    prod_ie = caex.one_with_role(job_ie, "Product", p, f"job '{name}'")
    T_base_part = _part_placement(prod_ie, p, cell)
    material_name = caex.attr_str(prod_ie, "Material", p, required=True)
    mesh, stl_path, model_unit = _workpiece_mesh(prod_ie, p, job_dir)
    warnings += check_part_size(mesh, model_unit, cell, stl_path, p)
    angle, tol, edges, selected = _machining_path(prod_ie, p, mesh, warnings)
    settings = _settings(job_ie, p, warnings)
    process, proc_path, material = _load_process(
        job_ie, p, name, job_dir, lib, material_name, cell, warnings
    )
    product, compensated = _compensated_product(
        selected, mesh, T_base_part, settings, process, p, strict, warnings
    )
    warnings += check_path_size(
        mesh, model_unit, selected, process.tool_diameter_mm, cell, stl_path, p
    )
    _check_table(cell, mesh, T_base_part, warnings)
    fixtures = _job_fixtures(job_ie, p, job_dir, cell.T_world_base @ T_base_part)

    T_base_part = np.array(T_base_part)
    T_base_part.setflags(write=False)
    return Job(
        name=name,
        path=p,
        cell=cell,
        product=product,
        process=process,
        material=material.name,
        settings=settings,
        material_data=material,
        workpiece_path=stl_path,
        process_path=proc_path,
        cells_dir=lib,
        T_base_part=T_base_part,
        feature_angle_deg=angle,
        snap_tol_mm=tol,
        edges=edges,
        selected=selected,
        mesh=mesh,
        warnings=tuple(warnings),
        tool_path=tool_path,
        fixtures=fixtures,
        compensation_mm=compensated,
    )
