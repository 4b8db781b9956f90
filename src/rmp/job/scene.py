"""The collision scene of a job: the robot's envelopes, the tool's solids and the cutter against
the table, the cell's and the job's fixtures and the workpiece (all in the robot base frame).

The cutter is a cylinder of the cutter's diameter from the TCP back along the tool axis for its
``length_mm`` (3 × the diameter when the tool file gives none); it may touch the workpiece (it
cuts it) but not the table or a fixture.
"""

from __future__ import annotations

import numpy as np

from rmp.job.model import Job, StaticObject
from rmp.resource.collision import CollisionScene, Obstacle
from rmp.resource.rotations import invert_pose
from rmp.resource.solids import Solid, box_solid, mesh_solid

CUTTER = "cutter"
#: Cutter length assumed when the tool gives none, in cutter diameters.
DEFAULT_CUTTER_LENGTHS = 3.0


def _shift_z(dz: float) -> np.ndarray:
    T = np.eye(4)
    T[2, 3] = dz
    return T


def cutter_solid(job: Job) -> Solid | None:
    """The cutter as a cylinder in $FLANGE (None when the cell names no cutter)."""
    cutter = job.cell.cutter
    if cutter is None:
        return None
    d = float(cutter.diameter_mm)
    length = float(cutter.length_mm or DEFAULT_CUTTER_LENGTHS * d)
    T = np.asarray(job.cell.end_effector.T_flange_tcp, float) @ _shift_z(-length / 2.0)
    return Solid(CUTTER, "cylinder", np.array([d / 2.0, length, 0.0]), T, 7)


def _obstacle(obj: StaticObject, T_base_world: np.ndarray, label: str, kind: str) -> Obstacle:
    T = T_base_world @ obj.T_world_object
    if obj.size_mm is None:
        return Obstacle(mesh_solid(obj.name, obj.vertices, obj.faces, T), label, kind)
    size = np.asarray(obj.size_mm, float)
    return Obstacle(box_solid(obj.name, size, T @ _shift_z(-size[2] / 2.0)), label, kind)


def obstacles(job: Job) -> tuple[Obstacle, ...]:
    """Table, fixtures (cell's, then job's) and the workpiece, in the robot base frame."""
    cell = job.cell
    T_base_world = invert_pose(cell.T_world_base)
    out = []
    if cell.table is not None and np.all(np.asarray(cell.table.size_mm) > 0):
        table = StaticObject(cell.table.name, cell.table.T_world_table, cell.table.size_mm)
        out.append(_obstacle(table, T_base_world, f"table '{table.name}'", "table"))
    for obj in (*cell.fixtures, *job.fixtures):
        out.append(_obstacle(obj, T_base_world, f"fixture '{obj.name}'", "fixture"))
    if job.mesh is not None:
        mesh = mesh_solid("workpiece", job.mesh.vertices, job.mesh.faces, job.T_base_part)
        out.append(Obstacle(mesh, "workpiece", "workpiece"))
    return tuple(out)


def collision_scene(job: Job, clearance_mm: float | None = None) -> CollisionScene:
    """The job's collision scene with ``clearance_mm`` (default: the cell's)."""
    cell = job.cell
    cutter = cutter_solid(job)
    bodies = (*cell.robot_envelopes, *cell.tool_solids, *(() if cutter is None else (cutter,)))
    clearance = cell.clearance_mm if clearance_mm is None else float(clearance_mm)
    T_flange_tcp = np.asarray(cell.end_effector.T_flange_tcp, float)
    return CollisionScene(cell.robot, bodies, obstacles(job), clearance, CUTTER, T_flange_tcp)
