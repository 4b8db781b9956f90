"""scene.glb written in numpy: its primitives against trimesh's, the scene of shipped jobs against
the scene trimesh built and exported (``tests/oracles/scene.py``), the glTF binary's structure
read back byte by byte, and its determinism."""

from __future__ import annotations

import json
import pickle
import struct

import numpy as np
import pytest
import trimesh
from conftest import JOBS
from oracles import scene as oracle

from rmp.output import glb, meshes, scene
from rmp.resource.rotations import pose_from_xyzabc
from rmp.resource.solids import Solid, box_solid, mesh_solid

#: World-space bounds of a node agree to this (m): float32 positions of a cell a few m wide.
BOUNDS_TOL_M = 1e-6
_COMPONENTS = {5126: "<f4", 5121: "u1", 5125: "<u4"}
_WIDTH = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}


def read_glb(data: bytes) -> tuple[dict, dict[int, np.ndarray]]:
    """The JSON document and every accessor's array of a ``.glb``, checking the container: the
    header, the chunks and their 4-byte padding, the buffer views inside the BIN chunk and
    4-byte aligned, each accessor inside its view with the min/max of its data."""
    magic, version, length = struct.unpack_from("<4sII", data)
    assert (magic, version, length) == (b"glTF", 2, len(data))
    json_len, json_type = struct.unpack_from("<I4s", data, 12)
    assert json_type == b"JSON" and json_len % 4 == 0
    doc = json.loads(data[20 : 20 + json_len])
    assert doc["asset"]["version"] == "2.0"
    accessors = doc.get("accessors", [])
    if not accessors:
        assert len(data) == 20 + json_len
        return doc, {}
    bin_len, bin_type = struct.unpack_from("<I4s", data, 20 + json_len)
    assert bin_type == b"BIN\x00" and bin_len % 4 == 0
    assert len(data) == 28 + json_len + bin_len
    binary = data[28 + json_len :]
    assert bin_len - 3 <= doc["buffers"][0]["byteLength"] <= bin_len
    arrays = {}
    for i, acc in enumerate(accessors):
        view = doc["bufferViews"][acc["bufferView"]]
        start = view["byteOffset"] + acc.get("byteOffset", 0)
        assert start % 4 == 0 and view["byteOffset"] + view["byteLength"] <= bin_len
        dtype = np.dtype(_COMPONENTS[acc["componentType"]])
        width = _WIDTH[acc["type"]]
        assert acc["count"] * width * dtype.itemsize <= view["byteLength"]
        a = np.frombuffer(binary, dtype, acc["count"] * width, start).reshape(-1, width)
        assert acc["min"] == a.min(axis=0).tolist() and acc["max"] == a.max(axis=0).tolist()
        arrays[i] = a
    return doc, arrays


def _rigid(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return pose_from_xyzabc(np.r_[rng.uniform(-500, 500, 3), rng.uniform(-180, 180, 3)])


SOLIDS = [
    box_solid("box", [40.0, 25.0, 310.0], _rigid(1)),
    Solid("cylinder", "cylinder", np.array([35.0, 120.0, 0.0]), _rigid(2)),
    Solid("thin cylinder", "cylinder", np.array([4.0, 30.0, 0.0]), _rigid(3)),
    Solid("capsule", "capsule", np.array([230.0, 1150.0, 0.0]), _rigid(4)),
    Solid("ball-ish capsule", "capsule", np.array([50.0, 5.0, 0.0]), _rigid(5)),
]


def _volume_bounds(solid: Solid) -> tuple[float, float]:
    """The volume of ``solid`` and a lower bound of its inscribed mesh's: the solid with its
    radius shrunk to the nearest face plane of the polygon (cos of half a step per direction)."""
    r, h = solid.dims_mm[:2]
    if solid.shape == "box":
        v = float(np.prod(solid.dims_mm))
        return v, v
    if solid.shape == "cylinder":
        c = np.cos(np.pi / meshes.CYLINDER_SECTIONS)
        return np.pi * r**2 * h, np.pi * (c * r) ** 2 * h
    c = np.cos(np.pi / meshes.CAPSULE_SECTIONS) * np.cos(
        np.pi / (2 * (meshes.CAPSULE_LATITUDES - 1))
    )

    def capsule(rad):
        return np.pi * rad**2 * h + 4.0 / 3.0 * np.pi * rad**3

    return capsule(r), capsule(c * r)


@pytest.mark.parametrize("solid", SOLIDS, ids=lambda s: s.name)
def test_primitives_are_closed_outward_and_agree_with_trimesh(solid):
    vertices, faces = scene.solid_mesh(solid)
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    ref = oracle.solid_mesh(solid)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert np.isclose(mesh.volume, ref.volume, rtol=1e-9)
    assert np.allclose(mesh.bounds, ref.bounds, rtol=0, atol=1e-9)
    true, lower = _volume_bounds(solid)
    assert lower * (1 - 1e-12) <= mesh.volume <= true * (1 + 1e-12)
    # outward: each face's normal points away from the solid's centre (all are convex)
    centre = solid.T_parent_solid[:3, 3]
    assert np.all(np.einsum("ij,ij->i", mesh.face_normals, mesh.triangles_center - centre) > 0)


def test_mesh_solids_keep_their_triangles_in_the_parent_frame():
    box = trimesh.creation.icosphere(subdivisions=1, radius=20.0)
    solid = mesh_solid("ball", box.vertices, box.faces, _rigid(6))
    vertices, faces = scene.solid_mesh(solid)
    ref = oracle.solid_mesh(solid)
    assert np.array_equal(faces, ref.faces) and np.allclose(vertices, ref.vertices, atol=1e-9)


def test_box_corners_are_the_extents():
    v, f = meshes.box_mesh([2.0, 4.0, 6.0])
    assert np.array_equal(np.unique(np.abs(v), axis=0), [[1.0, 2.0, 3.0]])
    assert len(f) == 12 and trimesh.Trimesh(v, f, process=False).volume == pytest.approx(48.0)


@pytest.fixture(scope="module")
def shipped_parts(tmp_path_factory):
    """The scene parts of paper_square and clamped_plate (it has a fixture), from real runs."""
    from rmp.cli import main

    got = {}
    real = scene.scene_glb
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RMP_THREADS", "1")  # no plotting process: the parts are written here
        for name in ("paper_square", "clamped_plate"):

            def capture(parts, name=name):
                got[name] = parts
                return real(parts)

            mp.setattr(scene, "scene_glb", capture)
            out = tmp_path_factory.mktemp(name)
            job = JOBS / name / "job.aml"
            assert main(["plan", str(job), "--planner", "grid", "-q", "-o", str(out)]) == 0
            assert (out / "scene.glb").read_bytes() == glb.glb_bytes((scene.scene_tree(got[name]),))
    return got


def _load(data: bytes) -> trimesh.Scene:
    return trimesh.load(trimesh.util.wrap_as_stream(data), file_type="glb")


def _world(loaded: trimesh.Scene, node: str) -> np.ndarray:
    T, geom = loaded.graph[node]
    return trimesh.transform_points(loaded.geometry[geom].vertices, T)


def _path_arrays(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """The path's vertices (2S, 3) and colours (2S, 4) as stored in the file."""
    doc, arrays = read_glb(data)
    node = next(n for n in doc["nodes"] if n["name"] == "path")
    (prim,) = doc["meshes"][node["mesh"]]["primitives"]
    assert prim["mode"] == glb.LINES and "indices" not in prim
    return arrays[prim["attributes"]["POSITION"]], arrays[prim["attributes"]["COLOR_0"]]


@pytest.mark.parametrize("name", ["paper_square", "clamped_plate"])
def test_the_scene_reloads_as_the_trimesh_built_scene(shipped_parts, name):
    parts = shipped_parts[name]
    new_bytes, old_bytes = glb.glb_bytes((scene.scene_tree(parts),)), oracle.scene_glb(parts)
    new, old = _load(new_bytes), _load(old_bytes)
    assert set(new.graph.nodes) == set(old.graph.nodes)
    assert new.graph.transforms.parents == old.graph.transforms.parents
    assert new.graph.nodes_geometry == old.graph.nodes_geometry
    if name == "clamped_plate":
        assert "fixture:clamp_1" in new.graph.nodes_geometry
    for node in old.graph.nodes_geometry:
        a, b = _world(new, node), _world(old, node)
        assert np.allclose([a.min(0), a.max(0)], [b.min(0), b.max(0)], atol=BOUNDS_TOL_M), node
        if node == "path":
            continue
        mesh, ref = new.geometry[new.graph[node][1]], old.geometry[old.graph[node][1]]
        assert np.array_equal(np.unique(mesh.visual.face_colors, axis=0),
                              np.unique(ref.visual.face_colors, axis=0)), node  # fmt: skip
        assert mesh.is_watertight == ref.is_watertight, node
        assert np.isclose(mesh.volume, ref.volume, rtol=1e-6), node
    # the path: the same segments and segment colours as trimesh's lines
    (pv, pc), (ov, oc) = _path_arrays(new_bytes), _path_arrays(old_bytes)
    assert np.array_equal(pv, ov) and np.array_equal(pc, oc)


def test_path_segments_are_the_points_coloured_by_deviation(shipped_parts):
    parts = shipped_parts["paper_square"]
    v, c = _path_arrays(glb.glb_bytes((scene.scene_tree(parts),)))
    p = parts.path_base_mm.astype(np.float32)
    assert np.array_equal(v[0::2], p[:-1]) and np.array_equal(v[1::2], p[1:])
    assert np.array_equal(c[0::2], c[1::2])  # one colour per segment
    dev = parts.deviation_mm[1:]  # segment i: the deviation at its end point i + 1
    assert np.array_equal(c[np.argmin(dev) * 2], [0, 60, 255, 255])  # blue the least
    assert np.array_equal(c[np.argmax(dev) * 2], [255, 60, 0, 255])  # red the most
    order = np.argsort(dev, kind="stable")
    assert np.all(np.diff(c[order * 2, 0].astype(int)) >= 0)  # redder with more deviation
    assert np.all(np.diff(c[order * 2, 2].astype(int)) <= 0)


def _small_parts(points, deviation) -> scene.SceneParts:
    table = box_solid("table", [100.0, 200.0, 50.0], _rigid(7))
    return scene.SceneParts(
        pose_from_xyzabc([500.0, 1500.0, 0.0, 90.0, 0.0, 0.0]),
        (("table", "table", table),),
        (),
        np.asarray(points, float),
        np.asarray(deviation, float),
    )


def test_segments_take_the_colour_of_their_end_point():
    parts = _small_parts([[0, 0, 0], [10, 0, 0], [10, 10, 0]], [5.0, 0.0, 10.0])
    _, c = _path_arrays(glb.glb_bytes((scene.scene_tree(parts),)))
    assert c.tolist() == [[0, 60, 255, 255]] * 2 + [[255, 60, 0, 255]] * 2
    flat = _small_parts([[0, 0, 0], [10, 0, 0], [10, 10, 0]], [3.0, 3.0, 3.0])
    _, c = _path_arrays(glb.glb_bytes((scene.scene_tree(flat),)))
    assert c.tolist() == [[0, 60, 255, 255]] * 4


def test_a_path_of_one_point_has_no_path_node():
    parts = _small_parts([[0, 0, 0]], [1.0])
    doc, _ = read_glb(glb.glb_bytes((scene.scene_tree(parts),)))
    assert [n["name"] for n in doc["nodes"]] == ["world", "cell", "base", "table"]
    assert "materials" not in doc
    assert set(_load(glb.glb_bytes((scene.scene_tree(parts),))).graph.nodes) >= {"table", "cell"}


def test_the_glb_structure_is_consistent(shipped_parts):
    data = glb.glb_bytes((scene.scene_tree(shipped_parts["clamped_plate"]),))
    doc, arrays = read_glb(data)
    names = [n["name"] for n in doc["nodes"]]
    assert len(set(names)) == len(names) and doc["scenes"] == [{"nodes": [0]}]
    for mesh in doc["meshes"]:
        (prim,) = mesh["primitives"]
        attrs = prim["attributes"]
        pos, col = arrays[attrs["POSITION"]], arrays[attrs["COLOR_0"]]
        assert pos.dtype == np.float32 and pos.shape[1] == 3 and col.shape == (len(pos), 4)
        assert doc["accessors"][attrs["COLOR_0"]]["normalized"] is True
        if prim["mode"] == glb.TRIANGLES:
            idx = arrays[prim["indices"]]
            assert len(idx) % 3 == 0 and idx.max() < len(pos)
    cell = next(n for n in doc["nodes"] if n["name"] == "cell")
    assert np.allclose(np.reshape(cell["matrix"], (4, 4)).T, scene.GLTF_FROM_WORLD)


def test_same_parts_give_the_same_bytes(shipped_parts, tmp_path):
    parts = shipped_parts["clamped_plate"]
    a = scene.write_scene_glb(tmp_path / "a.glb", parts).read_bytes()
    b = scene.write_scene_glb(tmp_path / "b.glb", pickle.loads(pickle.dumps(parts))).read_bytes()
    assert a == b  # the plotting process is sent the parts pickled


def test_bad_primitives_are_refused():
    with pytest.raises(ValueError, match="colours"):
        glb.Primitive(np.zeros((3, 3)), np.zeros((2, 4)), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match="indices"):
        glb.Primitive(np.zeros((3, 3)), np.zeros((3, 4)), np.array([[0, 1, 3]]))
    with pytest.raises(ValueError, match="even"):
        glb.Primitive(np.zeros((3, 3)), np.zeros((3, 4)))
