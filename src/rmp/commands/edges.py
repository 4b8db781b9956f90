"""``rmp edges PART.stl [--json]``: the feature edges of a workpiece with their stable ids."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from rmp.errors import InputError


def _vec(v) -> list[float]:
    import numpy as np

    return [round(float(x), 6) + 0.0 for x in np.asarray(v)]


def edges_document(stl: Path, angle_deg: float, unit: str) -> dict:
    """The JSON document ``rmp edges --json`` prints."""
    from rmp.product import feature_edges, load_stl

    mesh = load_stl(stl, unit)
    found = feature_edges(mesh, angle_deg)
    return {
        "file": str(stl),
        "unit": "mm",
        "feature_angle_deg": angle_deg,
        "triangles": int(len(mesh.faces)),
        "edges": [
            {
                "id": e.id,
                "start": _vec(e.start),
                "end": _vec(e.end),
                "length_mm": round(e.length_mm, 6),
                "kind": e.kind,
                "normals": [_vec(n) for n in e.normals],
            }
            for e in found
        ],
    }


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in v) + ")"


def edges(
    stl: Path = typer.Argument(..., help="Workpiece STL file (binary or ASCII)."),
    json_out: bool = typer.Option(False, "--json", help="Print JSON instead of a table."),
    angle: float = typer.Option(
        30.0, "--angle", help="Feature angle in degrees between adjacent face normals."
    ),
    unit: str = typer.Option("mm", "--unit", help="Length unit of the STL coordinates."),
) -> None:
    """List the feature (sharp) edges of a workpiece mesh with stable ids E1..En."""
    if not 1.0 <= angle <= 179.0:
        raise InputError(f"{angle:g} outside [1, 179] degrees", "--angle")
    from rmp.console import stdout_console, write_stdout

    doc = edges_document(stl, angle, unit)
    if json_out:
        write_stdout(json.dumps(doc, indent=2) + "\n")
        return
    from rich.table import Table

    table = Table(
        title=f"{stl.name}: {len(doc['edges'])} feature edges (angle > {angle:g} deg, mm)",
        title_justify="left",
    )
    for col in ("id", "start", "end", "length", "kind", "face normals"):
        table.add_column(col, justify="right" if col == "length" else "left")
    for e in doc["edges"]:
        table.add_row(
            e["id"],
            _fmt(e["start"]),
            _fmt(e["end"]),
            f"{e['length_mm']:.3f}",
            e["kind"],
            "  ".join(_fmt(n) for n in e["normals"]),
        )
    stdout_console().print(table)
