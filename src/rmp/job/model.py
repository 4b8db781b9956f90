"""The interpreted job: :class:`Cell` (resource and controller settings) and :class:`Job` (PPR).

Every pose is in the robot base frame unless its name says otherwise (``T_world_base`` maps
robot-base coordinates to cell-world coordinates). The cell world is the controller's
``$WORLD``: ``T_world_base`` is ``$ROBROOT``, and the workpiece frame ``Job.T_world_part`` is
the ``BASE_DATA`` the program's points are expressed in.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rmp.resource import EndEffector
from rmp.resource.solids import Solid

if TYPE_CHECKING:  # pragma: no cover - types only
    from rmp.process import Material, ProcessModel
    from rmp.product import FeatureEdge, ProductModel, SelectedEdge
    from rmp.product.mesh import Mesh
    from rmp.resource import Robot


#: What the controller compensates of the deflection (cell ``DeflectionCompensation``): nothing
#: (as in the paper), or the deflection under the robot's own weight and the programmed load
#: data (KUKA's absolutely accurate robot: gravity on the links and the tool, not the process
#: force).
CONTROLLER_COMPENSATION = ("none", "gravity")


@dataclass(frozen=True)
class Cutter:
    """The cutter mounted in the spindle, as the cell describes it.

    Its solid (the gouge check, :mod:`rmp.motion.gouge`): from the tip (the TCP) back along the
    tool axis, the fluted part of ``diameter_mm`` over ``flute_length_mm``, then the shank of
    ``shank_diameter_mm_or_default`` over ``shank_length_mm_or_default`` (its stick-out from the
    holder). Unset lengths default to 3 × and 2 × the diameter, the shank diameter to the
    cutter's.
    """

    name: str
    diameter_mm: float
    teeth: int | None = None
    length_mm: float | None = None
    shank_diameter_mm: float | None = None
    shank_length_mm: float | None = None

    @property
    def flute_length_mm(self) -> float:
        """The cutting length: ``length_mm``, default 3 × the diameter."""
        return float(self.length_mm if self.length_mm is not None else 3.0 * self.diameter_mm)

    @property
    def shank_diameter_mm_or_default(self) -> float:
        """The shank diameter, default the cutter's."""
        d = self.shank_diameter_mm
        return float(d if d is not None else self.diameter_mm)

    @property
    def shank_length_mm_or_default(self) -> float:
        """The shank's stick-out above the flutes, default 2 × the diameter."""
        s = self.shank_length_mm
        return float(s if s is not None else 2.0 * self.diameter_mm)


@dataclass(frozen=True)
class SpindleSpeed:
    """How the controller takes the spindle speed (a cell setting).

    ``kind`` ``"anout"``: ``$ANOUT[output] = rpm / max_rpm`` (a value in 0 … 1);
    ``kind`` ``"call"``: the integrator's subprogram ``subprogram(rpm)``.
    """

    kind: str
    output: int | None = None
    max_rpm: float | None = None
    subprogram: str | None = None

    def anout_value(self, rpm: float) -> float:
        """The ``$ANOUT`` value of ``rpm`` (analog interface only)."""
        return float(rpm) / float(self.max_rpm)


@dataclass(frozen=True, eq=False)
class Tool:
    """A tool file of the cells library: the end-effector with its cutter and controller numbers.

    ``tool_number``/``load_number`` None: the cell's ``ToolDataIndex``/``LoadDataIndex``.
    """

    end_effector: EndEffector
    path: Path
    cutter: Cutter | None = None
    tool_number: int | None = None
    load_number: int | None = None
    solids: tuple[Solid, ...] = ()


@dataclass(frozen=True, eq=False)
class Table:
    """The work table: ``T_world_table`` at the centre of its top face, size (x, y, z) mm."""

    name: str
    T_world_table: np.ndarray
    size_mm: np.ndarray

    @property
    def top_z_world_mm(self) -> float:
        return float(self.T_world_table[2, 3])


@dataclass(frozen=True, eq=False)
class StaticObject:
    """A fixed obstacle of the cell or the job (role ``StaticObject``): the table, a fixture, a
    clamp. A box of ``size_mm`` (x, y, z) hanging below ``T_world_object`` (the centre of its top
    face), or a mesh (``vertices (V, 3)``, ``faces (F, 3)`` in the frame ``T_world_object``)."""

    name: str
    T_world_object: np.ndarray
    size_mm: np.ndarray | None = None
    vertices: np.ndarray | None = field(default=None, repr=False)
    faces: np.ndarray | None = field(default=None, repr=False)


@dataclass(frozen=True, eq=False)
class Cell:
    """A robot cell from the cells library (``cells/<name>/cell.aml``).

    Attributes
    ----------
    T_world_base : (4, 4)
        Robot base in the cell world.
    gravity_base_mm_s2 : (3,)
        Gravity in the robot base frame (floor mount: (0, 0, −9810)).
    tool_number, load_number, base_number : int
        KRL ``TOOL_DATA[tool_number]``, ``LOAD_DATA[load_number]`` and ``BASE_DATA[base_number]``
        (the base holds the job's workpiece frame, :attr:`Job.T_world_part`).
    spindle_output : int
        ``$OUT[spindle_output]`` switches the spindle.
    spindle_speed : SpindleSpeed or None
        How the spindle takes its speed (None: the program sets no speed).
    spindle_dwell_s : float
        Wait after switching the spindle on (run-up).
    home_rad : (6,)
        HOME joint position (rad).
    approach_mm : float
        Safe approach/retract distance along the tool axis above the path ends.
    cutter : Cutter or None
        The cutter the tool file's TCP is calibrated for.
    end_effector_path : Path or None
        The tool file (a job's own tool replaces the cell's, :func:`rmp.job.cells.with_tool`).
    deflection_compensation : str
        One of :data:`CONTROLLER_COMPENSATION`: what the controller already compensates.
    fixtures : tuple of StaticObject
        The cell's static objects besides the table.
    robot_envelopes, tool_solids : tuple of Solid
        Collision geometry: the robot file's ``[[envelopes]]`` and the tool file's ``[[solids]]``.
    clearance_mm : float
        ``CollisionClearance``: the least distance of robot and tool to every obstacle.
    """

    name: str
    path: Path
    robot: Robot
    end_effector: EndEffector
    T_world_base: np.ndarray
    gravity_base_mm_s2: np.ndarray
    tool_number: int
    base_number: int
    spindle_output: int
    spindle_dwell_s: float
    cutter: Cutter | None
    load_number: int = 1
    spindle_speed: SpindleSpeed | None = None
    home_rad: np.ndarray = field(default_factory=lambda: np.zeros(6))
    approach_mm: float = 50.0
    controller: str = "KR C4"
    robot_path: Path | None = None
    end_effector_path: Path | None = None
    table: Table | None = None
    deflection_compensation: str = "none"
    fixtures: tuple[StaticObject, ...] = ()
    robot_envelopes: tuple[Solid, ...] = ()
    tool_solids: tuple[Solid, ...] = ()
    clearance_mm: float = 5.0

    @property
    def controller_gravity(self) -> bool:
        """The controller compensates the deflection under the weights of robot and tool."""
        return self.deflection_compensation == "gravity"


@dataclass(frozen=True, eq=False)
class Job:
    """A milling job: product (Algorithm 1), process (Eq. 2, force) and the cell (resource).

    ``settings`` always has the keys ``l``, ``dk``, ``dalpha_step_deg``,
    ``max_rotation_rate_deg_per_mm``, ``status``, ``wrist_margin_deg``, ``corner_speed_deg_s``,
    ``blend_mm``, ``compensate``, ``smooth_angle_deg`` and ``chord_tol_mm``; a value is None when
    the job leaves it to the default (:func:`rmp.settings.resolve_settings`; ``l`` (default
    100), ``smooth_angle_deg`` (10) and ``chord_tol_mm`` (0.01) are always set: the product model
    is built with them).
    ``warnings`` are the job's own (cell, material, table, settings); the process XML's are in
    ``process.warnings``; :meth:`all_warnings` gives both. ``tool_path`` is the job's own tool
    file (None: the cell's tool); ``cell`` already carries it. ``fixtures`` are the job's own
    static objects (clamps), placed in the world. ``compensation_mm`` is the tool-radius offset
    (the process's Y) the product model's tool-centre path consumed (0: the path runs on the
    edges; also when ``rmp inspect`` could not follow the offset).
    """

    name: str
    path: Path
    cell: Cell
    product: ProductModel
    process: ProcessModel
    material: str
    settings: dict[str, Any]
    material_data: Material | None = None
    workpiece_path: Path | None = None
    process_path: Path | None = None
    cells_dir: Path | None = None
    T_base_part: np.ndarray = field(default_factory=lambda: np.eye(4))
    feature_angle_deg: float = 30.0
    snap_tol_mm: float = 0.1
    edges: tuple[FeatureEdge, ...] = field(default=(), repr=False)
    selected: tuple[SelectedEdge, ...] = field(default=(), repr=False)
    mesh: Mesh | None = field(default=None, repr=False)
    warnings: tuple[str, ...] = ()
    tool_path: Path | None = None
    fixtures: tuple[StaticObject, ...] = ()
    compensation_mm: float = 0.0

    @property
    def T_world_part(self) -> np.ndarray:
        """The workpiece frame (the STL's frame as placed) in ``$WORLD``: ``BASE_DATA``, (4, 4)."""
        return self.cell.T_world_base @ self.T_base_part

    def all_warnings(self) -> tuple[str, ...]:
        """Process warnings followed by the job's own."""
        return tuple(self.process.warnings) + tuple(self.warnings)
