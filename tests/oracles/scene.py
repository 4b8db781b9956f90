"""``scene.glb`` as it was first written: the scene built with trimesh (its primitives, its
path entities, its glTF exporter). Test oracle of :mod:`rmp.output.scene`, which writes the
same scene in numpy; what the scene shows (:class:`~rmp.output.scene.SceneParts`, the colours,
the world→glTF transform) is the module's own, shared."""

from __future__ import annotations

import numpy as np
import trimesh

from rmp.output.scene import COLOURS, GLTF_FROM_WORLD, SceneParts
from rmp.resource.solids import Solid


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


def build_scene(parts: SceneParts) -> trimesh.Scene:
    """The trimesh scene of ``parts`` (the nodes in rmp.output.scene's docstring)."""
    scene = trimesh.Scene()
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


def scene_glb(parts: SceneParts) -> bytes:
    """The old ``scene.glb`` of ``parts``: trimesh's glTF binary of :func:`build_scene`."""
    return build_scene(parts).export(file_type="glb")
