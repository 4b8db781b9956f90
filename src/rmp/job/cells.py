"""The cells library, the cell AML file (robot, tool, controller settings, table, gravity) and
the tool files a job may select.

Library lookup for a job: ``--cells DIR`` if given; else the nearest folder named ``cells``
holding a ``materials.toml``, in the job's folder or above it; else the copy bundled with rmp
(``rmp/_cells``, or the source tree's ``cells/``). A cell and everything it references must lie
inside the library.

Cell file (CAEX 3.0): one top-level ``InternalElement`` (the cell, role Resource) with

* ``Gravity`` (x, y, z, acceleration unit; cell-world frame; default (0, 0, −9.81 m/s²));
* an element with role ``Robot``: ``Frame`` = robot base in the cell world (the controller's
  ``$ROBROOT``: the cell world is ``$WORLD``), an ``ExternalDataReference`` to the robot TOML,
  and below it an element with role ``Tool`` (the spindle end-effector) with an
  ``ExternalDataReference`` to the tool TOML and an optional ``Cutter`` attribute (Name,
  Diameter, NrTeeth, Length, ShankDiameter, ShankLength; default the tool file's ``[cutter]``);
* an element with role ``RobotController``: ``ToolDataIndex``, ``LoadDataIndex``,
  ``BaseDataIndex`` (the base that holds the job's workpiece frame), ``SpindleOutput``,
  ``SpindleDwell`` (time), the spindle speed interface (``SpindleSpeedOutput`` with
  ``SpindleMaxSpeed``: ``$ANOUT[n] = rpm / max``; or ``SpindleSpeedCall``: a subprogram
  ``NAME(rpm)``), ``Home`` (A1..A6, angles), ``SafeApproachHeight`` (length),
  ``ControllerType``, ``DeflectionCompensation`` (``none``, the default, or ``gravity``: the
  controller compensates the deflection under the robot's own weight and the programmed load
  data);
* optionally elements with role ``StaticObject``: the table (named ``Table``, else the first:
  ``Frame`` of the top-face centre in the world and ``Size`` (x, y, z)) and fixtures (boxes or
  STL meshes, :mod:`rmp.job.fixtures`);
* ``CollisionClearance`` (length, default 5 mm): the least distance of the robot's envelopes
  and the tool's solids to every obstacle.

Tool file: the end-effector TOML (:func:`rmp.resource.load_end_effector`) with optional
``[cutter]`` (``name``, ``diameter_mm``, ``teeth``, ``length_mm``, ``shank_diameter_mm``,
``shank_length_mm``), ``tool_data_index``, ``load_data_index`` and ``[[solids]]`` (collision
geometry in $FLANGE, :func:`rmp.resource.solids.read_solids`).
"""

from __future__ import annotations

from dataclasses import replace
from os import PathLike
from pathlib import Path

import numpy as np

from rmp.errors import InputError
from rmp.io import caex
from rmp.io.krlnames import KRL_NAME_MAX, is_krl_name
from rmp.io.safexml import read_xml, resolve_ref
from rmp.job.fixtures import read_static_objects
from rmp.job.frames import frame_pose
from rmp.job.model import CONTROLLER_COMPENSATION, Cell, Cutter, SpindleSpeed, Table, Tool
from rmp.resource import load_end_effector, load_robot
from rmp.resource.files import read_toml
from rmp.resource.solids import read_solids
from rmp.tolerances import HOME_LIMIT_TOL_RAD

TOML_MIMES = ("application/toml", "text/toml", "text/x-toml")
DEFAULT_GRAVITY_MM_S2 = np.array([0.0, 0.0, -9810.0])
#: Index ranges of the controller's data arrays ($config.dat of a KR C4) and outputs.
TOOL_DATA_RANGE = (1, 16)
LOAD_DATA_RANGE = (1, 16)
BASE_DATA_RANGE = (1, 32)
ANOUT_RANGE = (1, 32)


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


#: The lengths of a tool file's ``[cutter]`` (``diameter_mm`` required, the others optional).
_CUTTER_LENGTHS = ("diameter_mm", "length_mm", "shank_diameter_mm", "shank_length_mm")


def _cutter(tool_ie, path: Path) -> Cutter | None:
    """The ``Cutter`` attribute of the cell's Tool element (None if absent)."""
    cut = caex.attribute(tool_ie, "Cutter", path)
    if cut is None:
        return None
    dia = caex.attr_quantity(cut, "Diameter", "length", path, required=True)
    if not dia > 0:
        raise InputError(f"cutter diameter must be > 0 (got {dia:g})", path)
    teeth = caex.attr_int(cut, "NrTeeth", path)
    if teeth is not None and teeth < 1:
        raise InputError(f"cutter NrTeeth must be >= 1 (got {teeth})", path)
    lengths = {}
    for attr in ("Length", "ShankDiameter", "ShankLength"):
        value = caex.attr_quantity(cut, attr, "length", path)
        if value is not None and not value > 0:
            raise InputError(f"cutter {attr} must be > 0 (got {value:g})", path)
        lengths[attr] = value
    return Cutter(
        caex.attr_str(cut, "Name", path, default="cutter"),
        dia,
        teeth,
        lengths["Length"],
        lengths["ShankDiameter"],
        lengths["ShankLength"],
    )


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


def _spindle_speed(ctrl, path: Path) -> SpindleSpeed | None:
    """The spindle speed interface of the RobotController element (None: none given)."""
    has_out = caex.attribute(ctrl, "SpindleSpeedOutput", path) is not None
    call = caex.attr_str(ctrl, "SpindleSpeedCall", path)
    max_rpm = caex.attr_quantity(ctrl, "SpindleMaxSpeed", "speed", path)
    if has_out and call is not None:
        raise InputError("give SpindleSpeedOutput or SpindleSpeedCall, not both", path)
    if call is not None:
        if not is_krl_name(call):
            raise InputError(
                f"SpindleSpeedCall '{call[:40]}' is not a KRL name (letters, digits, '_', not "
                f"starting with a digit, at most {KRL_NAME_MAX} characters, no keyword)",
                path,
            )
        return SpindleSpeed("call", subprogram=call, max_rpm=max_rpm)
    if not has_out:
        if max_rpm is not None:
            raise InputError("SpindleMaxSpeed needs SpindleSpeedOutput ($ANOUT)", path)
        return None
    output = _int_in(ctrl, "SpindleSpeedOutput", path, *ANOUT_RANGE, None)
    if max_rpm is None:
        raise InputError("SpindleSpeedOutput needs SpindleMaxSpeed (the speed at 1.0)", path)
    if not 0.0 < max_rpm <= 1e6:
        raise InputError(f"SpindleMaxSpeed {max_rpm:g} 1/min outside (0, 1e6]", path)
    return SpindleSpeed("anout", output=output, max_rpm=float(max_rpm))


def _tool_int(doc: dict, key: str, path: Path, lo: int, hi: int) -> int | None:
    v = doc.get(key)
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise InputError(f"{key}: expected a whole number in [{lo}, {hi}], got {v!r}", path)
    return v


def load_tool(path: str | PathLike) -> Tool:
    """Read a tool file: the end-effector plus optional ``[cutter]`` and controller numbers.

    Raises
    ------
    InputError
        ``<field>: <what is wrong>`` naming the tool file.
    """
    p = Path(path)
    end_effector = load_end_effector(p)
    doc = read_toml(p)
    cutter = None
    if "cutter" in doc:
        c = doc["cutter"]
        if not isinstance(c, dict):
            raise InputError("cutter: expected a table", p)
        unknown = sorted(set(c) - {"name", "teeth", *_CUTTER_LENGTHS})
        if unknown:
            raise InputError(f"cutter.{unknown[0]}: unknown field", p)
        vals = {}
        for key in _CUTTER_LENGTHS:
            v = c.get(key)
            number = not isinstance(v, bool) and isinstance(v, int | float)
            if (v is not None or key == "diameter_mm") and not (number and 0 < v < 1e6):
                raise InputError(f"cutter.{key}: expected a positive number, got {v!r}", p)
            vals[key] = None if v is None else float(v)
        teeth = _tool_int(c, "teeth", p, 1, 1000)
        name = c.get("name", "cutter")
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"cutter.name: expected a non-empty string, got {name!r}", p)
        cutter = Cutter(name.strip(), teeth=teeth, **vals)
    return Tool(
        end_effector=end_effector,
        path=p,
        cutter=cutter,
        tool_number=_tool_int(doc, "tool_data_index", p, *TOOL_DATA_RANGE),
        load_number=_tool_int(doc, "load_data_index", p, *LOAD_DATA_RANGE),
        solids=read_solids(doc, "solids", p, links=False),
    )


def with_tool(cell: Cell, tool: Tool) -> Cell:
    """The cell with a job's own tool mounted: end-effector, cutter and its controller numbers.

    A tool file without ``tool_data_index``/``load_data_index`` keeps the cell's numbers.
    """
    return replace(
        cell,
        end_effector=tool.end_effector,
        end_effector_path=tool.path,
        cutter=tool.cutter,
        tool_number=tool.tool_number or cell.tool_number,
        load_number=tool.load_number or cell.load_number,
        tool_solids=tool.solids,
    )


def _controller(cell_ie, p: Path, name: str, robot) -> dict:
    """The RobotController element's settings, as keyword arguments of :class:`Cell`."""
    ctrl = caex.one_with_role(cell_ie, "RobotController", p, f"cell '{name}'")
    tool_number = _int_in(ctrl, "ToolDataIndex", p, *TOOL_DATA_RANGE, 1)
    load_number = _int_in(ctrl, "LoadDataIndex", p, *LOAD_DATA_RANGE, tool_number)
    base_number = _int_in(ctrl, "BaseDataIndex", p, *BASE_DATA_RANGE, 1)
    if caex.attribute(ctrl, "BaseFrame", p) is not None:
        raise InputError(
            "RobotController attribute BaseFrame is no longer read: BASE_DATA holds the job's "
            "workpiece frame (docs/job-format.md); remove it",
            p,
        )
    spindle_output = _int_in(ctrl, "SpindleOutput", p, 1, 4096, 1)
    dwell = caex.attr_quantity(ctrl, "SpindleDwell", "time", p, default=0.0)
    if not 0.0 <= dwell <= 600.0:
        raise InputError(f"SpindleDwell {dwell:g} s outside [0, 600] s", p)
    approach = caex.attr_quantity(ctrl, "SafeApproachHeight", "length", p, default=50.0)
    if not 0.0 < approach <= 2000.0:
        raise InputError(f"SafeApproachHeight {approach:g} mm outside (0, 2000] mm", p)
    return dict(
        tool_number=tool_number,
        load_number=load_number,
        base_number=base_number,
        spindle_output=spindle_output,
        spindle_speed=_spindle_speed(ctrl, p),
        spindle_dwell_s=float(dwell),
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


def _table_and_fixtures(cell_ie, p: Path, root: Path) -> tuple[Table | None, tuple]:
    """The cell's static objects: the table (the one named ``Table``, else the first) and the
    fixtures (the others), see :mod:`rmp.job.fixtures`."""
    objects = read_static_objects(cell_ie, p, root)
    if not objects:
        return None, ()
    named = [i for i, o in enumerate(objects) if o.name.lower() == "table"]
    i = named[0] if named else 0
    t = objects[i]
    if t.size_mm is None:
        raise InputError(f"the table '{t.name}' must be a box (Frame and Size)", p)
    return Table(t.name, t.T_world_object, t.size_mm), objects[:i] + objects[i + 1 :]


def _clearance(cell_ie, p: Path) -> float:
    """``CollisionClearance`` (length, default 5 mm) of the cell element."""
    c = caex.attr_quantity(cell_ie, "CollisionClearance", "length", p, default=5.0)
    if not 0.0 <= c <= 500.0:
        raise InputError(f"CollisionClearance {c:g} mm outside [0, 500] mm", p)
    return float(c)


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
    tool = load_tool(_ref_file(tool_ie, p, root_dir, "tool model", TOML_MIMES))
    cutter = _cutter(tool_ie, p) or tool.cutter
    gravity_base = _gravity_base(cell_ie, p, T_world_base)
    controller = _controller(cell_ie, p, name, robot)
    table, fixtures = _table_and_fixtures(cell_ie, p, root_dir)
    cell = Cell(
        name=name,
        path=p,
        robot=robot,
        end_effector=tool.end_effector,
        T_world_base=_frozen(T_world_base),
        gravity_base_mm_s2=_frozen(gravity_base),
        cutter=cutter,
        robot_path=robot_path,
        end_effector_path=tool.path,
        table=table,
        fixtures=fixtures,
        robot_envelopes=read_solids(read_toml(robot_path), "envelopes", robot_path, links=True),
        clearance_mm=_clearance(cell_ie, p),
        **controller,
    )
    # the tool file's own TOOL_DATA/LOAD_DATA numbers, if it gives them, win over the cell's
    return with_tool(cell, replace(tool, cutter=cutter))
