"""``scene.glb``: the cell, the workpiece, the planned TCP path and the collision geometry of
robot and tool at a few poses, as a glTF 2.0 binary any 3D viewer opens.

Named nodes: ``table``, ``fixture:<name>``, ``workpiece``, ``path`` (the TCP path, each segment
coloured by the TCP deviation from blue, the least, to red, the most) and ``robot@start``,
``robot@middle``, ``robot@end``, ``robot@closest`` (the pose of least clearance), each holding
one mesh per body (``robot@start/spindle body`` …). Everything hangs below the node ``cell``
(itself below the root ``world``), which turns the cell world (mm, z up) into glTF's metres
with y up.

:func:`scene_parts` gathers what the scene shows as plain arrays, which the plotting process
(:mod:`rmp.output.plot_worker`) can be sent; :func:`write_scene_glb` turns them into meshes
(:mod:`rmp.output.meshes`) and writes the glTF binary (:mod:`rmp.output.glb`), both in numpy.
Colours are per vertex (``COLOR_0``, every vertex of a body its body's colour), the path's
segments glTF lines with a colour per segment.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rmp.output import glb, meshes
from rmp.resource.collision import CollisionScene, parent_frames
from rmp.resource.solids import Solid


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


def solid_mesh(solid: Solid) -> tuple[np.ndarray, np.ndarray]:
    """A closed triangle mesh of ``solid`` in its parent frame: vertices (V, 3), faces (F, 3)
    (:mod:`rmp.output.meshes`: a cylinder a 32-gon prism, a capsule 16 × 16)."""
    d = np.asarray(solid.dims_mm, float)
    if solid.shape == "box":
        vertices, faces = meshes.box_mesh(d)
    elif solid.shape == "cylinder":
        vertices, faces = meshes.cylinder_mesh(d[0], d[1])
    elif solid.shape == "capsule":
        vertices, faces = meshes.capsule_mesh(d[0], d[1])
    else:
        vertices, faces = solid.vertices, solid.faces
    return meshes.transform_points(solid.T_parent_solid, vertices), np.asarray(faces, np.int64)


def _coloured(vertices: np.ndarray, faces: np.ndarray, rgba) -> glb.Primitive:
    """The triangles ``faces (F, 3)`` through ``vertices (V, 3)``, every vertex ``rgba``."""
    colours = np.broadcast_to(np.asarray(rgba, np.uint8), (len(vertices), 4))
    return glb.Primitive(vertices, colours, faces)


def path_colours(deviation: np.ndarray) -> np.ndarray:
    """RGBA (N, 4) uint8 of each path point by its ``deviation (N,)``: blue the least, red the
    most (linear in between; all blue when the deviation is constant)."""
    dev = np.asarray(deviation, float)
    lo, hi = float(np.nanmin(dev)), float(np.nanmax(dev))
    t = np.clip((dev - lo) / (hi - lo) if hi > lo else np.zeros_like(dev), 0.0, 1.0)
    return np.column_stack([255 * t, 60 + 0 * t, 255 * (1 - t), 255 + 0 * t]).astype(np.uint8)


def _path_lines(points: np.ndarray, deviation: np.ndarray) -> glb.Primitive:
    """The polyline through ``points (N, 3)`` as N − 1 line segments, segment i (vertices 2i,
    2i + 1) coloured by ``deviation[i + 1]``."""
    p = np.asarray(points, float)
    ends = np.stack([p[:-1], p[1:]], axis=1).reshape(-1, 3)
    return glb.Primitive(ends, np.repeat(path_colours(deviation)[1:], 2, axis=0))


def scene_tree(parts: SceneParts) -> glb.Node:
    """The node tree of ``parts`` (the nodes in the module docstring) below the root ``world``;
    vertices in the robot base frame (mm)."""
    children = [
        glb.Node(name, mesh=_coloured(*solid_mesh(solid), COLOURS[kind]))
        for name, kind, solid in parts.obstacles
    ]
    if len(parts.path_base_mm) > 1:
        children.append(glb.Node("path", mesh=_path_lines(parts.path_base_mm, parts.deviation_mm)))
    for pose in parts.poses:
        bodies = []
        for _, name, colour, body, T in (b for b in parts.bodies if b[0] == pose):
            vertices, faces = solid_mesh(body)
            vertices = meshes.transform_points(T, vertices)
            bodies.append(glb.Node(name, mesh=_coloured(vertices, faces, COLOURS[colour])))
        children.append(glb.Node(pose, children=tuple(bodies)))
    base = glb.Node("base", parts.T_world_base, tuple(children))
    return glb.Node("world", children=(glb.Node("cell", GLTF_FROM_WORLD, (base,)),))


def scene_glb(parts: SceneParts) -> bytes:
    """The bytes of ``scene.glb`` showing ``parts``."""
    return glb.glb_bytes((scene_tree(parts),))


def write_scene_glb(path, parts: SceneParts) -> Path:
    """Write the scene of ``parts`` to ``path`` (``scene.glb``)."""
    Path(path).write_bytes(scene_glb(parts))
    return Path(path)
