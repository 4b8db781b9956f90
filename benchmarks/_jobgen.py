"""Generated jobs for the benchmarks: a polygonal pocket with any number of floor edges.

The job is the shipped ``jobs/paper_square`` job (same cell, material and process) with its
workpiece replaced by a block holding a regular ``n``-gon pocket, 1 mm deep, whose floor edges
are all selected in order. Written into a folder of its own, with the cells library beside it.
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

import numpy as np
import trimesh

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "jobs"))

from make_examples import prism_with_feature, rectangle, regular_polygon  # noqa: E402

_Q = 'Unit="mm" AttributeDataType="xs:double"'
_EDGE = (
    '<InternalElement ID="e{i}" Name="e{i}">\n'
    '<Attribute Name="Start">\n'
    f'<Attribute Name="x" {_Q}><Value>{{sx!r}}</Value></Attribute>\n'
    f'<Attribute Name="y" {_Q}><Value>{{sy!r}}</Value></Attribute>\n'
    f'<Attribute Name="z" {_Q}><Value>{{z!r}}</Value></Attribute>\n'
    "</Attribute>\n"
    '<Attribute Name="End">\n'
    f'<Attribute Name="x" {_Q}><Value>{{ex!r}}</Value></Attribute>\n'
    f'<Attribute Name="y" {_Q}><Value>{{ey!r}}</Value></Attribute>\n'
    f'<Attribute Name="z" {_Q}><Value>{{z!r}}</Value></Attribute>\n'
    "</Attribute>\n"
    '<Attribute Name="MachinedFace" AttributeDataType="xs:string"><Value>+z</Value></Attribute>\n'
    "</InternalElement>\n"
)


def write_polygon_job(folder: Path, name: str, n_edges: int, radius_mm: float = 60.0) -> Path:
    """Write ``folder/job.aml`` (+ STL, process XML) milling the n floor edges of an n-gon pocket.

    Returns the job file. The cells library is copied to ``folder.parent / "cells"`` so the job
    finds it as the nearest ``cells/`` folder.
    """
    folder.mkdir(parents=True, exist_ok=True)
    cells = folder.parent / "cells"
    if not cells.exists():
        shutil.copytree(REPO / "cells", cells)
    src = REPO / "jobs" / "paper_square"
    shutil.copy(src / "process.xml", folder / "process.xml")
    side = 2 * radius_mm + 80.0
    poly = regular_polygon(n_edges, radius_mm)
    outer = rectangle(side, side)
    mesh = prism_with_feature(outer, 0.0, 60.0, poly, -1.0, pieces=max(1, n_edges // 4))
    (folder / "pocket.stl").write_bytes(trimesh.exchange.stl.export_stl(mesh))
    text = (src / "job.aml").read_text()
    edges = "".join(
        _EDGE.format(
            i=i + 1,
            sx=float(poly[i, 0]),
            sy=float(poly[i, 1]),
            ex=float(poly[(i + 1) % n_edges, 0]),
            ey=float(poly[(i + 1) % n_edges, 1]),
            z=59.0,
        )
        for i in range(n_edges)
    )
    start = text.index('          <InternalElement ID="AB"')
    end = text.index("        </InternalElement>\n        <RoleRequirements", start)
    text = text[:start] + edges + text[end:]
    text = text.replace('Name="paper_square"', f'Name="{name}"', 1)
    text = text.replace("<Value>block.stl</Value>", "<Value>pocket.stl</Value>")
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    job = folder / "job.aml"
    job.write_text(text)
    return job


def polygon_lengths(n_edges: int, radius_mm: float = 60.0) -> np.ndarray:
    """Edge lengths of the generated polygon (all equal), mm."""
    return np.full(n_edges, 2 * radius_mm * np.sin(np.pi / n_edges))
