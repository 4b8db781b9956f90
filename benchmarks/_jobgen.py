"""Generated jobs for the benchmarks: a polygonal pocket with any number of floor edges.

The job is the shipped ``jobs/paper_square`` job (same cell, material and process) with its
workpiece replaced by a block holding a regular ``n``-gon pocket, 1 mm deep, whose floor edges
are all selected in order, every vertex a corner (``SmoothAngle`` 0). Written into a folder
of its own, with the cells library beside it.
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


_DALPHA_STEP = (
    '<Attribute Name="DalphaStep" Unit="deg" AttributeDataType="xs:double">'
    "<Value>1</Value></Attribute>\n"
)
_SMOOTH_OFF = (
    '        <Attribute Name="SmoothAngle" Unit="deg" AttributeDataType="xs:double">'
    "<Value>0</Value></Attribute>\n"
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
    # every vertex a corner (SmoothAngle 0): a fine n-gon would otherwise be one smooth segment
    # and the job would not grow with n
    text = text.replace(_DALPHA_STEP, _DALPHA_STEP + _SMOOTH_OFF, 1)
    job = folder / "job.aml"
    job.write_text(text)
    return job


def polygon_lengths(n_edges: int, radius_mm: float = 60.0) -> np.ndarray:
    """Edge lengths of the generated polygon (all equal), mm."""
    return np.full(n_edges, 2 * radius_mm * np.sin(np.pi / n_edges))


# -- a family of contour jobs: pockets and bosses, convex and not, placed across the table --------

_FRAME = re.compile(
    r'(<Attribute Name="Frame" RefAttributeType="[^"]*">)(.*?)(\n        </Attribute>)', re.S
)
_AXES = ("x", "y", "z", "rx", "ry", "rz")


def random_contour(rng: np.random.Generator, n_edges: int, convex: bool) -> np.ndarray:
    """A CCW polygon (n_edges, 2), mm, star-shaped about the origin: random angles, and for a
    non-convex one random radii (alternating dents), 40-90 mm from the centre."""
    gaps = rng.uniform(0.8, 1.2, n_edges)
    angles = 2 * np.pi * np.cumsum(gaps) / gaps.sum() + rng.uniform(0, 2 * np.pi)
    radius = rng.uniform(40.0, 90.0)
    if convex:
        r = np.full(n_edges, radius)
    else:
        r = radius * np.where(np.arange(n_edges) % 2 == 0, 1.0, rng.uniform(0.65, 0.85, n_edges))
    return np.column_stack([r * np.cos(angles), r * np.sin(angles)])


#: How far (mm) a tilted block is lifted above the table beyond the depth its low side dips:
#: the spindle body beside the low side stays clear of the table (cost-map collision layer).
TILT_CLEARANCE_MM = 150.0


def random_placement(rng: np.random.Generator, block_radius_mm: float = 150.0) -> dict[str, float]:
    """A workpiece frame over the table (x 1750-2850, y 850-2150 mm), any turn about z and the
    machined face inclined 0-45° (a tilt about the workpiece's y axis). An untilted block sits on
    the table top (z 700); a tilted one is held above it (a fixture), by the depth its low side
    dips (``block_radius_mm`` · sin tilt) plus ``TILT_CLEARANCE_MM`` · sin tilt, so neither the
    block nor the tool beside its low side meets the table."""
    ry = float(rng.uniform(0.0, 45.0))
    lift = (block_radius_mm + TILT_CLEARANCE_MM) * np.sin(np.deg2rad(ry))
    return {
        "x": float(rng.uniform(1750.0, 2850.0)),
        "y": float(rng.uniform(850.0, 2150.0)),
        "z": 700.0 + float(lift),
        "rx": 0.0,
        "ry": ry,
        "rz": float(rng.uniform(-180.0, 180.0)),
    }


def write_contour_job(
    folder: Path, name: str, contour: np.ndarray, boss: bool, placement: dict[str, float]
) -> Path:
    """Write ``folder/job.aml`` finishing ``contour`` (CCW, (n, 2) mm) with the D8 cutter of
    ``jobs/hex_boss``: the floor edges of a 5 mm deep pocket (CCW, cutter inside) or the base
    edges of a 5 mm boss (clockwise, cutter outside), the cutter centre 4 mm off the edges; the
    block 60 mm beyond the contour, 40 mm high, at ``placement`` (x, y, z mm; rx, ry, rz
    deg). Returns the job file; the cells library is copied to ``folder.parent / "cells"``."""
    folder.mkdir(parents=True, exist_ok=True)
    cells = folder.parent / "cells"
    if not cells.exists():
        shutil.copytree(REPO / "cells", cells)
    shutil.copy(REPO / "jobs" / "hex_boss" / "process.xml", folder / "process.xml")
    contour = np.asarray(contour, dtype=float)
    height = 40.0
    # the block: the contour's directions 60 mm beyond its farthest vertex (a convex polygon
    # star-shaped about the origin like the contour, so the top face triangulates sector by sector)
    radius = np.linalg.norm(contour, axis=1).max() + 60.0
    outer = radius * contour / np.linalg.norm(contour, axis=1, keepdims=True)
    feature = 5.0 if boss else -5.0
    mesh = prism_with_feature(outer, 0.0, height, contour, feature, pieces=1, centre_uv=(0, 0))
    (folder / "part.stl").write_bytes(trimesh.exchange.stl.export_stl(mesh))
    ring = contour[::-1] if boss else contour  # the cutter on the left: outside / inside
    z = height if boss else height - 5.0
    n = ring.shape[0]
    edges = "".join(
        _EDGE.format(
            i=i + 1,
            sx=float(ring[i, 0]),
            sy=float(ring[i, 1]),
            ex=float(ring[(i + 1) % n, 0]),
            ey=float(ring[(i + 1) % n, 1]),
            z=z,
        )
        for i in range(n)
    )
    src = REPO / "jobs" / "paper_square"
    text = (src / "job.aml").read_text()
    start = text.index('          <InternalElement ID="AB"')
    end = text.index("        </InternalElement>\n        <RoleRequirements", start)
    text = text[:start] + edges + text[end:]
    text = text.replace('Name="paper_square"', f'Name="{name}"', 1)
    text = text.replace("<Value>block.stl</Value>", "<Value>part.stl</Value>")
    frame = "".join(
        f'\n          <Attribute Name="{a}" Unit="{"mm" if a in "xyz" else "deg"}" '
        f'AttributeDataType="xs:double"><Value>{placement[a]!r}</Value></Attribute>'
        for a in _AXES
    )
    text = _FRAME.sub(lambda m: m.group(1) + frame + m.group(3), text, count=1)
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    # every vertex a corner (SmoothAngle 0): a fine n-gon would otherwise be one smooth segment
    # and the job would not grow with n
    text = text.replace(_DALPHA_STEP, _DALPHA_STEP + _SMOOTH_OFF, 1)
    job = folder / "job.aml"
    job.write_text(text)
    return job


def job_family(root: Path, n_jobs: int = 50, seed: int = 0) -> list[Path]:
    """``n_jobs`` contour jobs under ``root``, the same for the same ``seed``: 3-40 edges,
    convex and non-convex, pockets and bosses, placements across the table (``random_*``)."""
    rng = np.random.default_rng(seed)
    jobs = []
    for i in range(n_jobs):
        n_edges = int(rng.integers(3, 41)) if i % 5 else int(rng.integers(3, 7))
        convex = bool(i % 2 == 0 or n_edges < 5)
        boss = bool(i % 4 in (1, 2))
        contour = random_contour(rng, n_edges, convex)
        placement = random_placement(rng, float(np.linalg.norm(contour, axis=1).max()) + 60.0)
        name = f"fam{i:02d}_{'boss' if boss else 'pocket'}{n_edges}"
        jobs.append(write_contour_job(root / name, name, contour, boss, placement))
    return jobs
