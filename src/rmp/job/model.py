"""The interpreted job: :class:`Cell` (resource and controller settings) and :class:`Job` (PPR).

Every pose is in the robot base frame unless its name says otherwise (``T_world_base`` maps
robot-base coordinates to cell-world coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover - types only
    import trimesh

    from rmp.process import Material, ProcessModel
    from rmp.product import FeatureEdge, ProductModel, SelectedEdge
    from rmp.resource import EndEffector, Robot


#: What the controller compensates of the deflection (cell ``DeflectionCompensation``): nothing
#: (as in the paper), or the deflection under the robot's own weight and the programmed load
#: data (KUKA's absolutely accurate robot: gravity on the links and the tool, not the process
#: force).
CONTROLLER_COMPENSATION = ("none", "gravity")


@dataclass(frozen=True)
class Cutter:
    """The cutter mounted in the spindle, as the cell describes it."""

    name: str
    diameter_mm: float
    teeth: int | None = None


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
class Cell:
    """A robot cell from the cells library (``cells/<name>/cell.aml``).

    Attributes
    ----------
    T_world_base : (4, 4)
        Robot base in the cell world.
    gravity_base_mm_s2 : (3,)
        Gravity in the robot base frame (floor mount: (0, 0, −9810)).
    tool_number, base_number : int
        KRL ``TOOL_DATA[tool_number]`` and ``BASE_DATA[base_number]``.
    T_base_krlbase : (4, 4)
        The frame ``BASE_DATA[base_number]`` holds, in the robot base (identity = robot base).
    spindle_output : int
        ``$OUT[spindle_output]`` switches the spindle.
    spindle_dwell_s : float
        Wait after switching the spindle on (run-up).
    home_rad : (6,)
        HOME joint position (rad).
    approach_mm : float
        Safe approach/retract distance along the tool axis above the path ends.
    cutter : Cutter or None
        The cutter the tool file's TCP is calibrated for.
    deflection_compensation : str
        One of :data:`CONTROLLER_COMPENSATION`: what the controller already compensates.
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
    T_base_krlbase: np.ndarray = field(default_factory=lambda: np.eye(4))
    home_rad: np.ndarray = field(default_factory=lambda: np.zeros(6))
    approach_mm: float = 50.0
    controller: str = "KR C4"
    robot_path: Path | None = None
    end_effector_path: Path | None = None
    table: Table | None = None
    deflection_compensation: str = "none"

    @property
    def controller_gravity(self) -> bool:
        """The controller compensates the deflection under the weights of robot and tool."""
        return self.deflection_compensation == "gravity"


@dataclass(frozen=True, eq=False)
class Job:
    """A milling job: product (Algorithm 1), process (Eq. 2, force) and the cell (resource).

    ``settings`` always has the keys ``l``, ``dk``, ``dalpha_step_deg``,
    ``max_rotation_rate_deg_per_mm``, ``status``, ``wrist_margin_deg``, ``corner_speed_deg_s``,
    ``blend_mm`` and ``compensate``; a value is None when the job leaves it to the default
    (:func:`rmp.settings.resolve_settings`; ``l`` is always set, default 100).
    ``warnings`` are the job's own (cell, material, table, settings); the process XML's are in
    ``process.warnings``; :meth:`all_warnings` gives both.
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
    mesh: trimesh.Trimesh | None = field(default=None, repr=False)
    warnings: tuple[str, ...] = ()

    def all_warnings(self) -> tuple[str, ...]:
        """Process warnings followed by the job's own."""
        return tuple(self.process.warnings) + tuple(self.warnings)
