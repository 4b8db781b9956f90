"""``scene.glb``: the cell, the workpiece, the planned TCP path and the collision geometry of
robot and tool at a few poses, as a glTF 2.0 binary any 3D viewer opens.

Named nodes: ``table``, ``fixture:<name>``, ``workpiece``, ``path`` (the TCP path, each segment
coloured by the TCP deviation from blue, the least, to red, the most) and ``robot@start``,
``robot@middle``, ``robot@end``, ``robot@closest`` (the pose of least clearance), each holding
one mesh per body (``robot@start/spindle body`` …). Everything hangs below the node ``cell``,
which turns the cell world (mm, z up) into glTF's metres with y up.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from rmp.resource.collision import CollisionScene, parent_frames
from rmp.resource.solids import Solid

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
    dev = np.asarray(deviation, float)
    lo, hi = float(np.nanmin(dev)), float(np.nanmax(dev))
    t = np.clip((dev - lo) / (hi - lo) if hi > lo else np.zeros_like(dev), 0.0, 1.0)
    colours = np.column_stack([255 * t, 60 + 0 * t, 255 * (1 - t), 255 + 0 * t]).astype(np.uint8)
    entities = [
        trimesh.path.entities.Line([i, i + 1], color=colours[i + 1]) for i in range(len(points) - 1)
    ]
    return trimesh.path.Path3D(entities=entities, vertices=np.asarray(points, float))


def build_scene(
    collision: CollisionScene,
    T_world_base: np.ndarray,
    poses: dict[str, np.ndarray],
    path_base_mm: np.ndarray,
    deviation_mm: np.ndarray,
) -> trimesh.Scene:
    """The scene: obstacles (in the robot base frame of ``collision``), the TCP path
    ``path_base_mm (N, 3)`` with its ``deviation_mm (N,)``, and the bodies at the joint values
    ``poses`` (node name → q (6,))."""
    scene = trimesh.Scene()
    scene.graph.update(frame_to="cell", frame_from=scene.graph.base_frame, matrix=GLTF_FROM_WORLD)
    scene.graph.update(frame_to="base", frame_from="cell", matrix=np.asarray(T_world_base, float))
    for o in collision.obstacles:
        name = o.kind if o.kind != "fixture" else f"fixture:{o.solid.name}"
        mesh = _coloured(solid_mesh(o.solid), COLOURS[o.kind])
        scene.add_geometry(mesh, node_name=name, geom_name=name, parent_node_name="base")
    if len(path_base_mm) > 1:
        path = _path_geometry(path_base_mm, deviation_mm)
        scene.add_geometry(path, node_name="path", geom_name="path", parent_node_name="base")
    for pose, q in poses.items():
        scene.graph.update(frame_to=pose, frame_from="base", matrix=np.eye(4))
        frames = parent_frames(collision.robot, np.asarray(q, float)[None])[0]
        for body in collision.bodies:
            mesh = solid_mesh(body).apply_transform(frames[body.link])
            colour = COLOURS["robot" if body.link <= 6 else "tool"]
            name = f"{pose}/{body.name}"
            scene.add_geometry(
                _coloured(mesh, colour), node_name=name, geom_name=name, parent_node_name=pose
            )
    return scene


def write_scene(path: Path, scene: trimesh.Scene) -> None:
    """Write ``scene`` as a binary glTF (``.glb``)."""
    Path(path).write_bytes(scene.export(file_type="glb"))
