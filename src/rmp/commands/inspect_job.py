"""``rmp inspect JOB.aml [--json]``: the interpreted product, process and resource model."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import typer

if TYPE_CHECKING:  # pragma: no cover - types only
    from rich.table import Table

    from rmp.job import Cell, Job
    from rmp.process import Material


def _r(x, nd: int = 6):
    """JSON-friendly rounding of scalars and arrays (no -0.0)."""
    a = np.asarray(x, float)
    if a.ndim == 0:
        return round(float(a), nd) + 0.0
    return [_r(v, nd) for v in a]


def _product_doc(job: Job) -> dict:
    """The ``product`` part: placement, feature settings and every selected edge."""
    prod = job.product
    l = prod.l
    edges = [
        {
            "id": prod.edge_ids[m],
            "label": prod.labels[m],
            "start": _r(prod.starts_mm[m]),
            "end": _r(prod.ends_mm[m]),
            "direction": _r(prod.directions[m]),
            "tool_axis": _r(prod.tool_axes[m]),
            "length_mm": _r(prod.lengths_mm[m]),
            "k_start": m * l,
            "k_end": (m + 1) * l,
        }
        for m in range(prod.n_edges)
    ]
    return {
        "stl": str(job.workpiece_path),
        "T_base_part": _r(job.T_base_part),
        "feature_angle_deg": job.feature_angle_deg,
        "snap_tolerance_mm": job.snap_tol_mm,
        "n_edges": prod.n_edges,
        "l": l,
        "k_max": prod.k_max,
        "edges": edges,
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
    }


def _resource_doc(cell: Cell) -> dict:
    """The ``resource`` part: robot, tool, cutter and the controller settings of the cell."""
    from rmp.resource import abc_from_matrix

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
        "cutter": None
        if cell.cutter is None
        else {
            "name": cell.cutter.name,
            "diameter_mm": cell.cutter.diameter_mm,
            "teeth": cell.cutter.teeth,
        },
        "T_world_base": _r(cell.T_world_base),
        "gravity_base_mm_s2": _r(cell.gravity_base_mm_s2),
        "controller": cell.controller,
        "tool_number": cell.tool_number,
        "base_number": cell.base_number,
        "T_base_krlbase": _r(cell.T_base_krlbase),
        "spindle_output": cell.spindle_output,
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
            "warnings": list(job.all_warnings()),
        },
        "product": _product_doc(job),
        "process": _process_doc(job),
        "resource": _resource_doc(job.cell),
    }


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in v) + ")"


def _product_table(prod: dict) -> Table:
    """The selected edges in the robot base frame."""
    from rich.table import Table

    t = Table(
        title=f"product: {prod['n_edges']} edges, l = {prod['l']}, k 0..{prod['k_max']} "
        "(robot base frame, mm)",
        title_justify="left",
    )
    for col in ("#", "edge", "id", "k", "start", "end", "length", "tool axis"):
        t.add_column(col)
    for i, e in enumerate(prod["edges"]):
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
    from rich.table import Table

    t = Table(title=f"process: {proc['name']} ({proc['mode']})", title_justify="left")
    t.add_column("quantity")
    t.add_column("value", justify="right")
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
    if proc["material"]:
        m = proc["material"]
        rows.append(("material", f"{m['name']}: k_c1.1 {m['kc11_N_mm2']:g}, m_c {m['mc']:g}"))
    for r in rows:
        t.add_row(*r)
    return t


def _resource_table(res: dict) -> Table:
    """Robot, tool and controller settings of the cell."""
    from rich.table import Table

    t = Table(title=f"resource: {res['cell']}", title_justify="left")
    t.add_column("item")
    t.add_column("value")
    td = res["tool_data"]
    for r in (
        ("robot", res["robot"]),
        (
            "tool",
            f"{res['tool']}  TOOL_DATA[{res['tool_number']}] = "
            f"X {td[0]:g} Y {td[1]:g} Z {td[2]:g} A {td[3]:g} B {td[4]:g} C {td[5]:g}",
        ),
        (
            "cutter",
            "-"
            if res["cutter"] is None
            else f"{res['cutter']['name']} (D {res['cutter']['diameter_mm']:g} mm)",
        ),
        ("base", f"BASE_DATA[{res['base_number']}]"),
        ("robot base in world", _fmt(np.asarray(res["T_world_base"])[:3, 3]) + " mm"),
        ("gravity (base)", _fmt(res["gravity_base_mm_s2"]) + " mm/s^2"),
        ("spindle", f"$OUT[{res['spindle_output']}], dwell {res['spindle_dwell_s']:g} s"),
        ("home", _fmt(res["home_deg"]) + " deg"),
        ("approach", f"{res['approach_mm']:g} mm"),
        ("controller compensates", res["deflection_compensation"]),
    ):
        t.add_row(*r)
    return t


def _tables(doc: dict) -> None:
    from rich.console import Console

    con = Console(highlight=False)
    job, res = doc["job"], doc["resource"]
    con.print(
        f"[bold]job[/bold] {job['name']}  material {job['material']}  cell {res['cell']}",
        markup=True,
    )
    con.print(_product_table(doc["product"]))
    con.print(_process_table(doc["process"]))
    con.print(_resource_table(res))


def inspect(
    job: Path = typer.Argument(..., help="AutomationML job file."),
    json_out: bool = typer.Option(False, "--json", help="Print JSON instead of tables."),
    cells: Path | None = typer.Option(
        None, "--cells", help="Cells library folder (default: nearest cells/ above the job)."
    ),
) -> None:
    """Show the interpreted product, process and resource model of a job."""
    from rmp.job import load_job

    loaded = load_job(job, cells_dir=cells)
    for w in loaded.all_warnings():
        sys.stderr.write(f"warning: {w}\n")
    doc = inspect_document(loaded)
    if json_out:
        sys.stdout.write(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    else:
        _tables(doc)
