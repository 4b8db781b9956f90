"""The cells library and the cell AML file (robot, tool, controller settings, table, gravity).

Library lookup for a job: ``--cells DIR`` if given; else the nearest folder named ``cells``
holding a ``materials.toml``, in the job's folder or above it; else the copy bundled with rmp
(``rmp/_cells``, or the source tree's ``cells/``). A cell and everything it references must lie
inside the library.

Cell file (CAEX 3.0): one top-level ``InternalElement`` (the cell, role Resource) with

* ``Gravity`` (x, y, z, acceleration unit; cell-world frame; default (0, 0, −9.81 m/s²));
* an element with role ``Robot``: ``Frame`` = robot base in the cell world, an
  ``ExternalDataReference`` to the robot TOML, and below it an element with role ``Tool``
  (the spindle end-effector) with an ``ExternalDataReference`` to the tool TOML and an
  optional ``Cutter`` attribute (Name, Diameter, NrTeeth);
* an element with role ``RobotController``: ``ToolDataIndex``, ``BaseDataIndex``,
  ``BaseFrame`` (Frame of BASE_DATA in the robot base; default the robot base),
  ``SpindleOutput``, ``SpindleDwell`` (time), ``Home`` (A1..A6, angles), ``SafeApproachHeight``
  (length), ``ControllerType``, ``DeflectionCompensation`` (``none``, the default, or
  ``gravity``: the controller compensates the deflection under the robot's own weight and the
  programmed load data);
* optionally an element with role ``StaticObject`` (the table): ``Frame`` of the top-face centre
  in the world and ``Size`` (x, y, z).
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from rmp.errors import InputError
from rmp.io import caex
from rmp.io.safexml import read_xml, resolve_ref
from rmp.job.frames import frame_pose
from rmp.job.model import CONTROLLER_COMPENSATION, Cell, Cutter, Table
from rmp.resource import load_end_effector, load_robot
from rmp.tolerances import HOME_LIMIT_TOL_RAD

TOML_MIMES = ("application/toml", "text/toml", "text/x-toml")
DEFAULT_GRAVITY_MM_S2 = np.array([0.0, 0.0, -9810.0])


def bundled_cells_dir() -> Path | None:
    """The cells library shipped with rmp (wheel: ``rmp/_cells``; source tree: ``cells/``)."""
    import rmp

    pkg = Path(rmp.__file__).resolve().parent
    for cand in (pkg / "_cells", pkg.parents[1] / "cells"):
        if (cand / "materials.toml").is_file():
            return cand
    return None


def find_cells_dir(job_path: str | PathLike, cells_dir: str | PathLike | None = None) -> Path:
    """The cells library a job uses (lookup order in the module docstring)."""
    if cells_dir is not None:
        d = Path(cells_dir)
        if not d.is_dir():
            raise InputError("cells library folder not found", d)
        return d.resolve()
    job_dir = Path(job_path).resolve().parent
    for parent in (job_dir, *job_dir.parents):
        cand = parent / "cells"
        if (cand / "materials.toml").is_file():
            return cand
    bundled = bundled_cells_dir()
    if bundled is None:
        raise InputError("no cells library found (pass --cells DIR)", job_path)
    return bundled


def _ref_file(el, path: Path, root: Path, what: str, mimes=None) -> Path:
    ref = caex.one_external_ref(el, path, mimes)
    return resolve_ref(ref.uri, base_dir=path.parent, root=root, source=path, what=what)


def _int_in(el, name, path, lo, hi, default):
    v = caex.attr_int(el, name, path, default=default)
    if not lo <= v <= hi:
        raise InputError(
            f"attribute '{name}' of {caex.describe(el)} = {v} outside [{lo}, {hi}]", path
        )
    return v


def _cell_element(p: Path):
    """The cell file's one top-level InternalElement and the cell's name."""
    root = read_xml(p, what="cell file")
    caex.check_caex_root(root, p)
    tops = caex.instance_elements(root)
    if len(tops) != 1:
        raise InputError(
            f"a cell file needs exactly one top-level InternalElement, has {len(tops)}", p
        )
    return tops[0], tops[0].get("Name") or p.parent.name


def _cutter(tool_ie, p: Path) -> Cutter | None:
    """The tool's optional ``Cutter`` attribute (Name, Diameter > 0, NrTeeth ≥ 1)."""
    cut = caex.attribute(tool_ie, "Cutter", p)
    if cut is None:
        return None
    dia = caex.attr_quantity(cut, "Diameter", "length", p, required=True)
    if not dia > 0:
        raise InputError(f"cutter diameter must be > 0 (got {dia:g})", p)
    teeth = caex.attr_int(cut, "NrTeeth", p)
    if teeth is not None and teeth < 1:
        raise InputError(f"cutter NrTeeth must be >= 1 (got {teeth})", p)
    return Cutter(caex.attr_str(cut, "Name", p, default="cutter"), dia, teeth)


def _gravity_base(cell_ie, p: Path, T_world_base: np.ndarray) -> np.ndarray:
    """The cell's ``Gravity`` (world frame, about 9.81 m/s²) in the robot base, mm/s², (3,)."""
    g_world = caex.vector_attr(cell_ie, "Gravity", "acceleration", p)
    g_world = DEFAULT_GRAVITY_MM_S2 if g_world is None else g_world
    g_norm = float(np.linalg.norm(g_world))
    if not 9000.0 <= g_norm <= 10500.0:
        raise InputError(f"Gravity has magnitude {g_norm / 1000:g} m/s^2 (expected about 9.81)", p)
    return T_world_base[:3, :3].T @ g_world


def _home_rad(ctrl, p: Path, robot) -> np.ndarray:
    """The controller's ``Home`` (A1..A6, rad; default the robot's), inside the joint limits."""
    home_deg = caex.vector_attr(ctrl, "Home", "angle", p, keys=("A1", "A2", "A3", "A4", "A5", "A6"))
    home = np.asarray(robot.home, float) if home_deg is None else np.radians(home_deg)
    q_min, q_max = np.asarray(robot.q_min), np.asarray(robot.q_max)
    outside = (home < q_min - HOME_LIMIT_TOL_RAD) | (home > q_max + HOME_LIMIT_TOL_RAD)
    if np.any(outside):
        bad = int(np.flatnonzero(outside)[0])
        raise InputError(
            f"Home A{bad + 1} = {np.degrees(home[bad]):g} deg is outside the robot's range "
            f"[{np.degrees(q_min[bad]):g}, {np.degrees(q_max[bad]):g}] deg",
            p,
        )
    return home


def _controller(cell_ie, p: Path, name: str, robot) -> dict:
    """The RobotController element's settings, as keyword arguments of :class:`Cell`."""
    ctrl = caex.one_with_role(cell_ie, "RobotController", p, f"cell '{name}'")
    tool_number = _int_in(ctrl, "ToolDataIndex", p, 1, 16, 1)
    base_number = _int_in(ctrl, "BaseDataIndex", p, 0, 32, 0)
    spindle_output = _int_in(ctrl, "SpindleOutput", p, 1, 4096, 1)
    dwell = caex.attr_quantity(ctrl, "SpindleDwell", "time", p, default=0.0)
    if not 0.0 <= dwell <= 600.0:
        raise InputError(f"SpindleDwell {dwell:g} s outside [0, 600] s", p)
    approach = caex.attr_quantity(ctrl, "SafeApproachHeight", "length", p, default=50.0)
    if not 0.0 < approach <= 2000.0:
        raise InputError(f"SafeApproachHeight {approach:g} mm outside (0, 2000] mm", p)
    T_base_krl = frame_pose(ctrl, p, name="BaseFrame")
    return dict(
        tool_number=tool_number,
        base_number=base_number,
        spindle_output=spindle_output,
        spindle_dwell_s=float(dwell),
        T_base_krlbase=_frozen(np.eye(4) if T_base_krl is None else T_base_krl),
        home_rad=_frozen(_home_rad(ctrl, p, robot)),
        approach_mm=float(approach),
        controller=caex.attr_str(ctrl, "ControllerType", p, default="KR C4"),
        deflection_compensation=_deflection_compensation(ctrl, p),
    )


def _deflection_compensation(ctrl, p: Path) -> str:
    """What the controller removes of the deflection itself (``DeflectionCompensation``)."""
    compensation = caex.attr_str(ctrl, "DeflectionCompensation", p, default="none").strip()
    if compensation not in CONTROLLER_COMPENSATION:
        raise InputError(
            f"DeflectionCompensation '{compensation}' is not one of "
            f"{', '.join(CONTROLLER_COMPENSATION)}",
            p,
        )
    return compensation


def _table(cell_ie, p: Path) -> Table | None:
    """The cell's optional table (role StaticObject): top-face frame and positive size."""
    tables = caex.descendants_with_role(cell_ie, "StaticObject")
    if len(tables) > 1:
        raise InputError("a cell may have one table (role StaticObject)", p)
    if not tables:
        return None
    t = tables[0]
    T_table = frame_pose(t, p)
    size = caex.vector_attr(t, "Size", "length", p)
    if size is not None and np.any(size <= 0):
        raise InputError("table Size must be positive", p)
    return Table(
        t.get("Name") or "table",
        np.eye(4) if T_table is None else T_table,
        np.zeros(3) if size is None else size,
    )


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def load_cell(path: str | PathLike, cells_root: str | PathLike) -> Cell:
    """Read a cell AML file and the robot and tool files it references.

    Raises
    ------
    InputError
        Hostile or malformed XML, missing elements or attributes, references outside the
        library, bad values, or a robot/tool file the resource loaders reject.
    """
    p = Path(path)
    root_dir = Path(cells_root).resolve()
    cell_ie, name = _cell_element(p)

    robot_ie = caex.one_with_role(cell_ie, "Robot", p, f"cell '{name}'")
    T_world_base = frame_pose(robot_ie, p)
    T_world_base = np.eye(4) if T_world_base is None else T_world_base
    robot_path = _ref_file(robot_ie, p, root_dir, "robot model", TOML_MIMES)
    robot = load_robot(robot_path)

    tool_ie = caex.one_with_role(robot_ie, "Tool", p, f"robot '{robot_ie.get('Name')}'")
    tool_path = _ref_file(tool_ie, p, root_dir, "tool model", TOML_MIMES)
    end_effector = load_end_effector(tool_path)
    cutter = _cutter(tool_ie, p)
    gravity_base = _gravity_base(cell_ie, p, T_world_base)
    controller = _controller(cell_ie, p, name, robot)
    table = _table(cell_ie, p)
    return Cell(
        name=name,
        path=p,
        robot=robot,
        end_effector=end_effector,
        T_world_base=_frozen(T_world_base),
        gravity_base_mm_s2=_frozen(gravity_base),
        cutter=cutter,
        robot_path=robot_path,
        end_effector_path=tool_path,
        table=table,
        **controller,
    )
