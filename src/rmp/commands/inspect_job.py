"""``rmp inspect JOB.aml [--json]``: the interpreted product, process and resource model."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:  # pragma: no cover - types only
    from rich.table import Table

    from rmp.job import Cell, Job
    from rmp.process import Material


def _r(x, nd: int = 6):
    """JSON-friendly rounding of scalars and arrays (no -0.0)."""
    import numpy as np

    a = np.asarray(x, float)
    if a.ndim == 0:
        return round(float(a), nd) + 0.0
    return [_r(v, nd) for v in a]


def _edges_doc(job: Job) -> list[dict]:
    """The selected edges (the job's, before compensation) in the robot base frame."""
    import numpy as np

    T = np.asarray(job.T_base_part, float)
    out = []
    for e in job.selected:
        a, b = T[:3, :3] @ e.start + T[:3, 3], T[:3, :3] @ e.end + T[:3, 3]
        out.append(
            {
                "id": e.edge_id,
                "label": e.label,
                "start": _r(a),
                "end": _r(b),
                "direction": _r((b - a) / np.linalg.norm(b - a)),
                "tool_axis": _r(T[:3, :3] @ e.tool_axis),
                "length_mm": _r(np.linalg.norm(b - a)),
            }
        )
    return out


def _product_doc(job: Job) -> dict:
    """The ``product`` part: placement, feature settings, every selected edge and every segment
    of the tool-centre path (Algorithm 1's edges after tool-radius compensation and chaining)."""
    import numpy as np

    prod = job.product
    K = prod.segment_k
    segments = [
        {
            "id": prod.edge_ids[m],
            "label": prod.labels[m],
            "start": _r(prod.starts_mm[m]),
            "end": _r(prod.ends_mm[m]),
            "direction": _r(prod.directions[m]),
            "tool_axis": _r(prod.tool_axes[m]),
            "length_mm": _r(prod.lengths_mm[m]),
            "k_start": int(round(K[m])),
            "k_end": int(round(K[m + 1])),
            "knots": int(np.count_nonzero(prod.knot_segment == m)),
            "edges": [int(e) + 1 for e in prod.source_edges[m]],
        }
        for m in range(prod.n_edges)
    ]
    if not job.selected:  # a job built in code without its selection
        edges = [dict(s) for s in segments]
    else:
        edges = _edges_doc(job)
    return {
        "stl": str(job.workpiece_path),
        "T_base_part": _r(job.T_base_part),
        "feature_angle_deg": job.feature_angle_deg,
        "snap_tolerance_mm": job.snap_tol_mm,
        "compensation_mm": _r(job.compensation_mm),
        "n_edges": len(edges),
        "n_segments": prod.n_edges,
        "l": prod.l,
        "k_max": prod.k_max,
        "edges": edges,
        "segments": segments,
    }


def _material_doc(mat: Material | None) -> dict | None:
    if mat is None:
        return None
    return {
        "name": mat.name,
        "kc11_N_mm2": mat.kc11_N_mm2,
        "mc": mat.mc,
        "kr_kt": mat.kr_kt,
        "ka_kt": mat.ka_kt,
        "source": mat.source,
        "assumption": mat.assumption,
    }


def _process_doc(job: Job) -> dict:
    """The ``process`` part: cutting data, the force of section 4.2.1 and Eq. 2's frame."""
    proc = job.process
    return {
        "xml": str(job.process_path),
        "name": proc.name,
        "mode": proc.mode,
        "spindle_speed_rpm": _r(proc.spindle_speed_rpm),
        "feed_mm_min": _r(proc.feed_mm_min),
        "entering_feed_mm_min": _r(proc.entering_feed_mm_min),
        "depth_mm": _r(proc.depth_mm),
        "radial_engagement_mm": _r(proc.radial_engagement_mm),
        "tool_diameter_mm": _r(proc.tool_diameter_mm),
        "teeth": proc.teeth,
        "feed_per_tooth_mm": _r(proc.feed_per_tooth_mm),
        "engagement_deg": _r(proc.engagement_deg),
        "mean_chip_mm": _r(proc.mean_chip_mm),
        "kc_N_mm2": _r(proc.kc_N_mm2, 3),
        "force_N": _r(proc.force_N, 3),
        "force_vector_N": _r(proc.force_vector_N, 3),
        "engaged_teeth": _r(proc.engaged_teeth),
        "cutting_speed_m_min": _r(proc.cutting_speed_m_min),
        "cutting_power_W": _r(proc.cutting_power_W, 3),
        "offset_mm": _r(proc.offset_mm),
        "offset_abc_deg": _r(proc.offset_abc_deg),
        "dalpha_min_deg": _r(proc.dalpha_min_deg),
        "dalpha_max_deg": _r(proc.dalpha_max_deg),
        "material": _material_doc(proc.material),
        "entry": _entry_doc(job),
        "passes": _passes_doc(job),
    }


def _entry_doc(job: Job) -> dict:
    """Lead-in/out, their sizes and the overlap (docs/job-format.md "Entry, exit, passes"): the
    summary's ``entry`` block, rounded, and whether the contour is closed."""
    from rmp.motion.entry import is_closed
    from rmp.pipeline_passes import entry_block

    doc = {k: v if isinstance(v, str) else _r(v) for k, v in entry_block(job).items()}
    doc["closed_contour"] = is_closed(job)
    return doc


def _passes_doc(job: Job) -> list[dict]:
    """Every depth pass: its depth below the first pass's top, a_p and force."""
    e, proc = job.process.entry, job.process
    return [
        {"pass": i + 1, "depth_mm": _r((i + 1) * e.step_mm), "a_p_mm": _r(e.step_mm),
         "force_N": _r(proc.force_N, 3)}
        for i in range(e.n_passes)
    ]  # fmt: skip


def entry_warnings(job: Job) -> list[str]:
    """What ``rmp plan`` would refuse about the entry and exit, and several passes plunging
    straight into the material."""
    from rmp.motion.entry import entry_refusals

    out = [f"rmp plan would refuse: {r}" for r in entry_refusals(job)]
    e = job.process.entry
    if e.n_passes > 1 and e.lead_in == "none":
        out.append(f"{e.n_passes} passes each plunge straight down into the material "
                   "(LeadIn ramp or arc enters gently)")  # fmt: skip
    return out


def _load_doc(ee) -> dict:
    """The tool's load data (``LOAD_DATA``): mass, centre of mass, inertia (None: not given)."""
    return {
        "mass_kg": ee.mass_kg,
        "com_mm": _r(ee.com_mm),
        "inertia_abc_deg": _r(ee.inertia_abc_deg),
        "inertia_kg_m2": None if ee.inertia_kg_m2 is None else _r(ee.inertia_kg_m2),
    }


def _spindle_speed_doc(cell: Cell) -> dict | None:
    sp = cell.spindle_speed
    if sp is None:
        return None
    return {
        "interface": sp.kind,
        "output": sp.output,
        "max_rpm": sp.max_rpm,
        "subprogram": sp.subprogram,
    }


def _resource_doc(job: Job) -> dict:
    """The ``resource`` part: robot, tool, cutter, load, frames and the controller settings."""
    import numpy as np

    from rmp.resource import abc_from_matrix

    cell = job.cell
    ee = cell.end_effector
    tool_abc = abc_from_matrix(ee.T_flange_tcp[:3, :3])
    return {
        "cell": cell.name,
        "cell_path": str(cell.path),
        "robot": cell.robot.name,
        "robot_path": str(cell.robot_path),
        "tool": ee.name,
        "tool_path": str(cell.end_effector_path),
        "tool_data": _r(np.concatenate([ee.T_flange_tcp[:3, 3], tool_abc])),
        "job_tool": job.tool_path is not None,
        "cutter": None
        if cell.cutter is None
        else {
            "name": cell.cutter.name,
            "diameter_mm": cell.cutter.diameter_mm,
            "teeth": cell.cutter.teeth,
            "length_mm": cell.cutter.length_mm,
            "flute_length_mm": cell.cutter.flute_length_mm,
            "shank_diameter_mm": cell.cutter.shank_diameter_mm_or_default,
            "shank_length_mm": cell.cutter.shank_length_mm_or_default,
        },
        "load": _load_doc(ee),
        "T_world_base": _r(cell.T_world_base),
        "T_world_part": _r(job.T_world_part),
        "gravity_base_mm_s2": _r(cell.gravity_base_mm_s2),
        "controller": cell.controller,
        "tool_number": cell.tool_number,
        "load_number": cell.load_number,
        "base_number": cell.base_number,
        "spindle_output": cell.spindle_output,
        "spindle_speed": _spindle_speed_doc(cell),
        "spindle_dwell_s": cell.spindle_dwell_s,
        "home_deg": _r(np.degrees(cell.home_rad)),
        "approach_mm": cell.approach_mm,
        "deflection_compensation": cell.deflection_compensation,
    }


def inspect_document(job: Job) -> dict:
    """The JSON document ``rmp inspect --json`` prints for a loaded :class:`~rmp.job.Job`."""
    return {
        "job": {
            "name": job.name,
            "path": str(job.path),
            "material": job.material,
            "settings": job.settings,
            "warnings": [*job.all_warnings(), *entry_warnings(job)],
        },
        "product": _product_doc(job),
        "process": _process_doc(job),
        "resource": _resource_doc(job),
    }


def _num(x: float) -> str:
    """``x`` with 3 decimals, never ``-0.000``."""
    text = f"{x:.3f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def _fmt(v) -> str:
    return "(" + ", ".join(_num(x) for x in v) + ")"


def _frame(T) -> str:
    """A pose (4, 4) as KUKA X, Y, Z (mm), A, B, C (deg)."""
    import numpy as np

    from rmp.resource import abc_from_matrix

    T = np.asarray(T, float)
    x, y, z = T[:3, 3]
    a, b, c = abc_from_matrix(T[:3, :3])
    return " ".join(f"{k} {_num(v)}" for k, v in zip("XYZABC", (x, y, z, a, b, c), strict=True))


def _spindle(res: dict) -> str:
    text = f"$OUT[{res['spindle_output']}], dwell {res['spindle_dwell_s']:g} s"
    sp = res["spindle_speed"]
    if sp is None:
        return text + ", speed not set by the program"
    if sp["interface"] == "anout":
        return text + f", speed $ANOUT[{sp['output']}] = n / {sp['max_rpm']:g} 1/min"
    return text + f", speed {sp['subprogram']}(n)"


def _load(res: dict) -> str:
    ld = res["load"]
    j = "not in the tool file" if ld["inertia_kg_m2"] is None else _fmt(ld["inertia_kg_m2"])
    return (
        f"LOAD_DATA[{res['load_number']}]: M {ld['mass_kg']:g} kg, CM {_fmt(ld['com_mm'])} mm, "
        f"J {j} kg m^2"
    )


def _table(title: str) -> Table:
    """A table whose cells wrap instead of cutting values (``overflow="fold"`` columns)."""
    from rich.table import Table

    return Table(title=title, title_justify="left")


def _column(table: Table, name: str, **kwargs) -> None:
    table.add_column(name, overflow="fold", **kwargs)


def _product_table(prod: dict) -> Table:
    """The segments of the tool-centre path in the robot base frame."""
    t = _table(
        f"product: {prod['n_edges']} edges in {prod['n_segments']} segments of the tool-centre "
        f"path (offset {prod['compensation_mm']:g} mm), l = {prod['l']}, k 0..{prod['k_max']} "
        "(robot base frame, mm)"
    )
    for col in ("#", "edge", "id", "k", "start", "end", "length", "tool axis"):
        _column(t, col)
    for i, e in enumerate(prod["segments"]):
        t.add_row(
            str(i + 1),
            e["label"],
            e["id"],
            f"{e['k_start']}..{e['k_end']}",
            _fmt(e["start"]),
            _fmt(e["end"]),
            f"{e['length_mm']:.3f}",
            _fmt(e["tool_axis"]),
        )
    return t


def _process_table(proc: dict) -> Table:
    """Cutting data and force of the process."""
    t = _table(f"process: {proc['name']} ({proc['mode']})")
    _column(t, "quantity")
    _column(t, "value", justify="right")
    rows = [
        ("spindle speed n", f"{proc['spindle_speed_rpm']:g} 1/min"),
        (
            "feed V_f / entering",
            f"{proc['feed_mm_min']:g} / {proc['entering_feed_mm_min']:g} mm/min",
        ),
        ("depth a_p / radial a_e", f"{proc['depth_mm']:g} / {proc['radial_engagement_mm']:g} mm"),
        ("tool d, teeth z", f"{proc['tool_diameter_mm']:g} mm, {proc['teeth']}"),
        ("feed per tooth f_z", f"{proc['feed_per_tooth_mm']:.4f} mm"),
        ("engagement angle", f"{proc['engagement_deg']:.2f} deg"),
        ("mean chip h_m", f"{proc['mean_chip_mm']:.4f} mm"),
        ("k_c", f"{proc['kc_N_mm2']:.1f} N/mm^2"),
        ("force F per engaged edge", f"{proc['force_N']:.2f} N"),
        ("mean force vector (x feed, z tool)", _fmt(proc["force_vector_N"]) + " N"),
        ("cutting power", f"{proc['cutting_power_W']:.1f} W"),
        (
            "process frame offset",
            _fmt(proc["offset_mm"]) + " mm, ABC " + _fmt(proc["offset_abc_deg"]) + " deg",
        ),
        ("free rotation δα", f"[{proc['dalpha_min_deg']:g}, {proc['dalpha_max_deg']:g}] deg"),
    ]
    e = proc["entry"]
    rows.append(
        (
            "lead-in / lead-out",
            f"{e['lead_in']} / {e['lead_out']}"
            + (
                f", radius {e['lead_radius_mm']:g} mm"
                if "arc" in (e["lead_in"], e["lead_out"])
                else ""
            )
            + (
                f", ramp {e['ramp_angle_deg']:g} deg over {e['ramp_length_mm']:.4g} mm"
                if "ramp" in (e["lead_in"], e["lead_out"])
                else ""
            )
            + (f", overlap {e['overlap_mm']:g} mm" if e["overlap_mm"] else ""),
        )
    )
    passes = proc["passes"]
    rows.append((f"depth passes ({len(passes)})", "; ".join(
        f"{p['pass']}: to {p['depth_mm']:.4g} mm, a_p {p['a_p_mm']:.4g} mm, F {p['force_N']:.2f} N"
        for p in passes)))  # fmt: skip
    if proc["material"]:
        m = proc["material"]
        rows.append(("material", f"{m['name']}: k_c1.1 {m['kc11_N_mm2']:g}, m_c {m['mc']:g}"))
    for r in rows:
        t.add_row(*r)
    return t


def _resource_table(res: dict) -> Table:
    """Robot, tool and controller settings of the cell."""
    t = _table(f"resource: {res['cell']}")
    _column(t, "item")
    _column(t, "value")
    td = res["tool_data"]
    for r in (
        ("robot", res["robot"]),
        (
            "tool",
            f"{res['tool']}  TOOL_DATA[{res['tool_number']}] = "
            f"X {td[0]:g} Y {td[1]:g} Z {td[2]:g} A {td[3]:g} B {td[4]:g} C {td[5]:g}",
        ),
        ("tool file", res["tool_path"] + ("  (the job's tool)" if res["job_tool"] else "")),
        (
            "cutter",
            "-"
            if res["cutter"] is None
            else f"{res['cutter']['name']} (D {res['cutter']['diameter_mm']:g} mm)",
        ),
        ("load", _load(res)),
        ("workpiece base", f"BASE_DATA[{res['base_number']}] = " + _frame(res["T_world_part"])),
        ("robot base $ROBROOT", _frame(res["T_world_base"])),
        ("gravity (base)", _fmt(res["gravity_base_mm_s2"]) + " mm/s^2"),
        ("spindle", _spindle(res)),
        ("home", _fmt(res["home_deg"]) + " deg"),
        ("approach", f"{res['approach_mm']:g} mm"),
        ("controller compensates", res["deflection_compensation"]),
    ):
        t.add_row(*r)
    return t


def _tables(doc: dict) -> None:
    """Print the three tables: on a terminal at its width (cells wrap), else as wide as they
    need; a closed pipe (``| head``) ends quietly."""
    from rmp.console import stdout_console

    job, res = doc["job"], doc["resource"]
    tables = [_product_table(doc["product"]), _process_table(doc["process"]), _resource_table(res)]
    con = stdout_console()
    if not con.is_terminal:
        wide = stdout_console(width=10_000)
        con = stdout_console(width=max(80, *(wide.measure(t).maximum for t in tables)))
    con.print(f"job {job['name']}  material {job['material']}  cell {res['cell']}", markup=False)
    for t in tables:
        con.print(t)


def inspect(
    job: Path = typer.Argument(..., help="AutomationML job file."),
    json_out: bool = typer.Option(False, "--json", help="Print JSON instead of tables."),
    cells: Path | None = typer.Option(
        None, "--cells", help="Cells library folder (default: nearest cells/ above the job)."
    ),
) -> None:
    """Show the interpreted product, process and resource model of a job."""
    from rmp.console import write_stdout
    from rmp.job import load_job
    from rmp.motion.gouge import nominal_gouge_warning

    loaded = load_job(job, cells_dir=cells, strict=False)
    gouge = nominal_gouge_warning(loaded)
    for w in (*loaded.all_warnings(), *entry_warnings(loaded), *([gouge] if gouge else [])):
        sys.stderr.write(f"warning: {w}\n")
    doc = inspect_document(loaded)
    if gouge:
        doc["job"]["warnings"].append(gouge)
    if json_out:
        write_stdout(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    else:
        _tables(doc)
