"""Units sanity: is the workpiece's size plausible for the cutter and the robot?

An STL has no unit; ``ModelUnit`` (default mm) says which. A part drawn in metres or inches and
read as mm is 1000× or 25.4× too small, one drawn in mm and read as metres 1000× too large. The
checks compare the part's size ``D`` (diagonal of its bounding box, mm after ``ModelUnit``) and
the machining path with the cutter diameter ``d`` and the robot's reach ``R``
(:func:`reach_mm`):

* ``D < d`` — the whole part is smaller than the cutter: bad input (exit 2);
* the path spans less than :data:`PATH_MIN_CUTTERS` cutter diameters and its median edge is
  shorter than the cutter radius — a warning (small features exist, but they are rare);
* ``D >`` :data:`PART_MAX_REACHES` ``· R`` — a warning (the plan then usually fails as out of
  reach, exit 3).

Each message names the STL and suggests the ``ModelUnit`` values (of mm, inch, m) that make the
size plausible, with the size the part then has.
"""

from __future__ import annotations

from collections.abc import Callable
from os import PathLike
from pathlib import Path

import numpy as np

from rmp.errors import InputError
from rmp.io.units import unit_factor
from rmp.median import median

#: a path spanning fewer cutter diameters than this, with short edges, is implausible
PATH_MIN_CUTTERS = 3.0
#: a part larger than this many robot reaches is implausible
PART_MAX_REACHES = 2.0
#: the ModelUnit values suggested
SUGGESTED_UNITS = ("mm", "inch", "m")


def reach_mm(cell) -> float:
    """Upper bound of the TCP's distance from the shoulder (A2) axis, mm: the lengths of the
    chain from A2 to the flange plus the TCP offset (KR 270 R2700 with its spindle: 3308 mm)."""
    links = np.linalg.norm(cell.robot.joint_origins_mm[1:], axis=1).sum()
    return float(links + np.linalg.norm(cell.end_effector.T_flange_tcp[:3, 3]))


def part_size_mm(mesh) -> float:
    """Diagonal of the mesh's axis-aligned bounding box, mm."""
    v = np.asarray(mesh.vertices)
    return float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))


def _mm(x: float) -> str:
    """A length for a message: four significant digits, whole mm above 10 m."""
    return f"{x:.0f}" if x >= 1e4 else f"{x:.4g}"


def _suggest(size_mm: float, unit: str, plausible: Callable[[float], bool]) -> str:
    """``... set ModelUnit inch (then 133.6 mm) or m (...)`` for the units in which the size
    ``size_mm`` (read with ``unit``) becomes ``plausible``."""
    here = unit_factor(unit, "length", "ModelUnit", None)
    sizes = {
        u: size_mm * unit_factor(u, "length", "ModelUnit", None) / here for u in SUGGESTED_UNITS
    }
    options = [f"{u} (then {_mm(s)} mm)" for u, s in sizes.items() if s != size_mm and plausible(s)]
    if not options:
        return "check the unit of the STL (ModelUnit)"
    return "if the STL is in another unit, set ModelUnit " + " or ".join(options)


def _stl(stl_path) -> str:
    return f"the workpiece STL '{Path(stl_path).name}'"


def _smaller_than_cutter(size: float, unit: str, d: float, reach: float, stl_path, path):
    """InputError when the part (``size`` mm across) is smaller than the cutter (``d`` mm)."""
    if size < d:
        hint = _suggest(size, unit, lambda s: d <= s <= PART_MAX_REACHES * reach)
        raise InputError(
            f"{_stl(stl_path)} is {_mm(size)} mm across with ModelUnit {unit}, smaller than the "
            f"{d:g} mm cutter: {hint}",
            path,
        )


def check_part_size(
    mesh, unit: str, cell, stl_path: str | PathLike, path: str | PathLike | None = None
) -> list[str]:
    """Raise when the part is smaller than the cell's cutter; a warning when larger than the
    robot can reach.

    ``mesh`` in mm (``unit`` = the ModelUnit it was read with). Needs no edge selection, so it
    runs before it (a part in metres read as mm has no edge longer than the snap tolerance).
    Returns the warnings; ``path`` = the job file (it holds ModelUnit).
    """
    size, reach = part_size_mm(mesh), reach_mm(cell)
    if cell.cutter is not None:
        _smaller_than_cutter(size, unit, cell.cutter.diameter_mm, reach, stl_path, path)
    if size > PART_MAX_REACHES * reach:
        hint = _suggest(size, unit, lambda s: s <= PART_MAX_REACHES * reach)
        return [
            f"{_stl(stl_path)} is {_mm(size)} mm across with ModelUnit {unit}, more than "
            f"{PART_MAX_REACHES:g} × the robot's reach ({reach:.0f} mm): {hint}"
        ]
    return []


def check_path_size(
    mesh,
    unit: str,
    selected,
    cutter_d_mm: float,
    cell,
    stl_path: str | PathLike,
    path: str | PathLike | None = None,
) -> list[str]:
    """The part against the process's cutter, and the machining path's size.

    ``selected`` : the path's edges (:class:`~rmp.product.SelectedEdge`, STL frame, mm);
    ``cutter_d_mm`` : the process's ToolDiameter. Raises when the part is smaller than the
    cutter; a warning when the path spans less than :data:`PATH_MIN_CUTTERS` cutter diameters
    and its median edge is shorter than the cutter radius.
    """
    d, reach, size = cutter_d_mm, reach_mm(cell), part_size_mm(mesh)
    _smaller_than_cutter(size, unit, d, reach, stl_path, path)
    pts = np.array([p for s in selected for p in (s.start, s.end)])  # (2n, 3)
    span = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))
    middle = median(np.array([s.length_mm for s in selected]))
    if span >= PATH_MIN_CUTTERS * d or middle >= d / 2:
        return []
    grow = size / span  # part size / path span (span > 0: every edge is longer than 0)
    hint = _suggest(
        span, unit, lambda s: s >= PATH_MIN_CUTTERS * d and s * grow <= PART_MAX_REACHES * reach
    )
    return [
        f"the machining path on {_stl(stl_path)} spans only {_mm(span)} mm with ModelUnit "
        f"{unit}, its edges mostly shorter than the radius of the {d:g} mm cutter (median "
        f"{middle:.4g} mm): {hint}"
    ]
