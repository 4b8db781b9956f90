"""``scene.glb``: the cell, the workpiece, the planned TCP path and the collision geometry of
robot and tool at a few poses, as a glTF 2.0 binary any 3D viewer opens.

Named nodes: ``table``, ``fixture:<name>``, ``workpiece``, ``path`` (the TCP path, each segment
coloured by the TCP deviation from blue, the least, to red, the most) and ``robot@start``,
``robot@middle``, ``robot@end``, ``robot@closest`` (the pose of least clearance), each holding
one mesh per body (``robot@start/spindle body`` …). Everything hangs below the node ``cell``,
which turns the cell world (mm, z up) into glTF's metres with y up.

:func:`scene_parts` gathers what the scene shows as plain arrays (no trimesh), so that
:func:`write_scene_glb` can run in the plotting process (:mod:`rmp.output.plot_worker`), which
imports trimesh while the run computes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rmp.resource.collision import CollisionScene, parent_frames
from rmp.resource.solids import Solid

if TYPE_CHECKING:  # pragma: no cover - types only
    import trimesh


def import_trimesh():
    """trimesh, imported when a scene is built (its import, scipy's included, is slow)."""
    import trimesh

    return trimesh


@dataclass(frozen=True)
class SceneParts:
    """What ``scene.glb`` shows, as plain data.

    ``obstacles``: (node name, colour key, solid in the robot base frame); ``bodies``: (pose
    node, node name, colour key, solid, its parent frame in the robot base (4, 4)); the TCP path
    ``path_base_mm (N, 3)`` with ``deviation_mm (N,)``; ``T_world_base (4, 4)``.
    """

    T_world_base: np.ndarray
    obstacles: tuple[tuple[str, str, Solid], ...]
    bodies: tuple[tuple[str, str, str, Solid, np.ndarray], ...]
    path_base_mm: np.ndarray
    deviation_mm: np.ndarray
    poses: tuple[str, ...] = ()


def scene_parts(
    collision: CollisionScene,
    T_world_base: np.ndarray,
    poses: dict[str, np.ndarray],
    path_base_mm: np.ndarray,
    deviation_mm: np.ndarray,
) -> SceneParts:
    """The parts of the scene: obstacles (in the robot base frame of ``collision``), the TCP
    path ``path_base_mm (N, 3)`` with its ``deviation_mm (N,)``, and the bodies at the joint
    values ``poses`` (node name → q (6,))."""
    obstacles = tuple(
        (o.kind if o.kind != "fixture" else f"fixture:{o.solid.name}", o.kind, o.solid)
        for o in collision.obstacles
    )
    bodies = []
    for pose, q in poses.items():
        frames = parent_frames(collision.robot, np.asarray(q, float)[None])[0]
        for body in collision.bodies:
            colour = "robot" if body.link <= 6 else "tool"
            bodies.append((pose, f"{pose}/{body.name}", colour, body, frames[body.link]))
    return SceneParts(
        np.asarray(T_world_base, float),
        obstacles,
        tuple(bodies),
        np.asarray(path_base_mm, float),
        np.asarray(deviation_mm, float),
        tuple(poses),
    )


#: The cell world (mm, z up) in glTF (m, y up).
GLTF_FROM_WORLD = np.diag([1e-3, 1e-3, 1e-3, 1.0]) @ np.array(
    [[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]]
)
#: Colours (RGBA 0-255) of the obstacles and the bodies.
COLOURS = {
    "table": (150, 120, 90, 255),
    "fixture": (220, 140, 30, 255),
    "workpiece": (170, 175, 185, 255),
    "robot": (240, 110, 20, 160),
    "tool": (60, 60, 70, 160),
}


def solid_mesh(solid: Solid) -> trimesh.Trimesh:
    """A triangle mesh of ``solid`` in its parent frame."""
    trimesh = import_trimesh()
    d = np.asarray(solid.dims_mm, float)
    T = np.asarray(solid.T_parent_solid, float)
    if solid.shape == "box":
        return trimesh.creation.box(extents=d, transform=T)
    if solid.shape == "cylinder":
        return trimesh.creation.cylinder(radius=d[0], height=d[1], transform=T, sections=32)
    if solid.shape == "capsule":
        mesh = trimesh.creation.capsule(height=d[1], radius=d[0], count=[16, 16])
        return mesh.apply_transform(T)
    return trimesh.Trimesh(solid.vertices, solid.faces, process=False).apply_transform(T)


def _coloured(mesh: trimesh.Trimesh, rgba) -> trimesh.Trimesh:
    mesh.visual.face_colors = np.broadcast_to(np.asarray(rgba, np.uint8), (len(mesh.faces), 4))
    return mesh


def _path_geometry(points: np.ndarray, deviation: np.ndarray) -> trimesh.path.Path3D:
    """The polyline through ``points (N, 3)``, segment i coloured by ``deviation[i + 1]``."""
    trimesh = import_trimesh()
    dev = np.asarray(deviation, float)
    lo, hi = float(np.nanmin(dev)), float(np.nanmax(dev))
    t = np.clip((dev - lo) / (hi - lo) if hi > lo else np.zeros_like(dev), 0.0, 1.0)
    colours = np.column_stack([255 * t, 60 + 0 * t, 255 * (1 - t), 255 + 0 * t]).astype(np.uint8)
    entities = [
        trimesh.path.entities.Line([i, i + 1], color=colours[i + 1]) for i in range(len(points) - 1)
    ]
    return trimesh.path.Path3D(entities=entities, vertices=np.asarray(points, float))


def build_scene(parts: SceneParts) -> trimesh.Scene:
    """The trimesh scene of ``parts`` (the nodes in the module docstring)."""
    scene = import_trimesh().Scene()
    scene.graph.update(frame_to="cell", frame_from=scene.graph.base_frame, matrix=GLTF_FROM_WORLD)
    scene.graph.update(frame_to="base", frame_from="cell", matrix=parts.T_world_base)
    for name, kind, solid in parts.obstacles:
        mesh = _coloured(solid_mesh(solid), COLOURS[kind])
        scene.add_geometry(mesh, node_name=name, geom_name=name, parent_node_name="base")
    if len(parts.path_base_mm) > 1:
        path = _path_geometry(parts.path_base_mm, parts.deviation_mm)
        scene.add_geometry(path, node_name="path", geom_name="path", parent_node_name="base")
    for pose in parts.poses:
        scene.graph.update(frame_to=pose, frame_from="base", matrix=np.eye(4))
        for _, name, colour, body, T in (b for b in parts.bodies if b[0] == pose):
            mesh = solid_mesh(body).apply_transform(T)
            scene.add_geometry(
                _coloured(mesh, COLOURS[colour]), node_name=name, geom_name=name,
                parent_node_name=pose,
            )  # fmt: skip
    return scene


def write_scene(path: Path, scene: trimesh.Scene) -> None:
    """Write ``scene`` as a binary glTF (``.glb``)."""
    Path(path).write_bytes(scene.export(file_type="glb"))


def scene_glb(parts: SceneParts) -> bytes:
    """The bytes of ``scene.glb`` showing ``parts``."""
    return build_scene(parts).export(file_type="glb")


def write_scene_glb(path, parts: SceneParts) -> Path:
    """Write the scene of ``parts`` to ``path`` (``scene.glb``)."""
    Path(path).write_bytes(scene_glb(parts))
    return Path(path)
