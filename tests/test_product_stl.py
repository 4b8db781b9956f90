"""STL loading: binary and ASCII agree, outward normals, and every kind of bad file is rejected."""

import numpy as np
import pytest
import trimesh

from rmp.errors import InputError
from rmp.product import load_stl


def _binary(mesh) -> bytes:
    return trimesh.exchange.stl.export_stl(mesh)


def _write(tmp_path, data: bytes, name="p.stl"):
    f = tmp_path / name
    f.write_bytes(data)
    return f


def _err(path, **kw) -> InputError:
    with pytest.raises(InputError) as exc:
        load_stl(path, **kw)
    assert exc.value.path == str(path) and "\n" not in exc.value.one_line()
    return exc.value


def test_binary_and_ascii_give_the_same_closed_mesh(tmp_path):
    box = trimesh.creation.box((10, 20, 30))
    a = load_stl(_write(tmp_path, _binary(box), "b.stl"))
    b = load_stl(_write(tmp_path, trimesh.exchange.stl.export_stl_ascii(box).encode(), "a.stl"))
    for m in (a, b):
        assert len(m.faces) == 12 and len(m.vertices) == 8 and m.is_watertight
        assert m.volume == pytest.approx(6000.0)
    np.testing.assert_allclose(np.sort(a.vertices, axis=0), np.sort(b.vertices, axis=0))


def test_unit_scaling(tmp_path):
    box = trimesh.creation.box((0.01, 0.02, 0.03))  # metres
    m = load_stl(_write(tmp_path, _binary(box)), unit="m")
    np.testing.assert_allclose(m.extents, [10, 20, 30])


def test_inside_out_mesh_is_flipped_to_outward_normals(tmp_path):
    box = trimesh.creation.box((10, 10, 10))
    box.invert()
    assert box.volume < 0
    m = load_stl(_write(tmp_path, _binary(box)))
    assert m.volume == pytest.approx(1000.0)
    top = np.argmax(m.triangles_center[:, 2])
    np.testing.assert_allclose(m.face_normals[top], [0, 0, 1], atol=1e-12)


def test_zero_area_slivers_are_dropped_but_not_all(tmp_path):
    box = trimesh.creation.box((10, 10, 10))
    tri = np.vstack([box.triangles, [[[0, 0, 0], [1, 1, 1], [2, 2, 2]]]])  # a collinear sliver
    data = _binary(trimesh.Trimesh(tri.reshape(-1, 3), np.arange(39).reshape(-1, 3), process=False))
    m = load_stl(_write(tmp_path, data))
    assert len(m.faces) == 12


def test_missing_empty_and_not_stl(tmp_path):
    assert "not found" in _err(tmp_path / "nope.stl").message
    assert "empty" in _err(_write(tmp_path, b"")).message
    assert "not an STL" in _err(_write(tmp_path, b"hello world, this is not a mesh")).message
    rng = np.random.default_rng(0)
    assert "not an STL" in _err(_write(tmp_path, rng.bytes(1000))).message


@pytest.mark.parametrize("seed", range(8))
def test_binary_garbage_with_a_matching_header_is_rejected(tmp_path, seed):
    rng = np.random.default_rng(seed)
    data = rng.bytes(80) + np.array([20], "<u4").tobytes() + rng.bytes(50 * 20)
    _err(_write(tmp_path, data))


def test_triangle_soup_and_far_coordinates(tmp_path):
    tri = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[5, 5, 5], [6, 5, 5], [5, 6, 5]]], float)
    m = trimesh.Trimesh(tri.reshape(-1, 3), np.arange(6).reshape(-1, 3), process=False)
    assert "soup" in _err(_write(tmp_path, _binary(m))).message
    box = trimesh.creation.box((10, 10, 10))
    box.apply_translation([2e6, 0, 0])
    assert "beyond" in _err(_write(tmp_path, _binary(box), "far.stl")).message
    box = trimesh.creation.box((3000, 10, 10))  # 3 km in metres
    assert "beyond" in _err(_write(tmp_path, _binary(box), "m.stl"), unit="m").message


def test_binary_with_zero_triangles_and_broken_ascii(tmp_path):
    assert "no triangles" in _err(_write(tmp_path, b"\0" * 80 + b"\0\0\0\0")).message
    broken = b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n"
    broken += b"endfacet\nendsolid x\n"
    assert "ASCII STL" in _err(_write(tmp_path, broken)).message


def test_nan_coordinates(tmp_path):
    box = trimesh.creation.box((10, 10, 10))
    data = bytearray(_binary(box))
    data[84 + 12 : 84 + 16] = np.array([np.nan], "<f4").tobytes()  # first vertex x of triangle 1
    assert "NaN" in _err(_write(tmp_path, bytes(data))).message
    lines = trimesh.exchange.stl.export_stl_ascii(box).splitlines()
    i = next(i for i, ln in enumerate(lines) if ln.strip().startswith("vertex"))
    lines[i] = "vertex nan 0 0"
    assert "NaN" in _err(_write(tmp_path, "\n".join(lines).encode(), "n.stl")).message


def test_all_degenerate(tmp_path):
    tri = np.array([[[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 0, 0], [0, 1, 0], [0, 2, 0]]], float)
    m = trimesh.Trimesh(tri.reshape(-1, 3), np.arange(6).reshape(-1, 3), process=False)
    assert "zero area" in _err(_write(tmp_path, _binary(m))).message
    same = np.zeros((1, 3, 3))
    m = trimesh.Trimesh(same.reshape(-1, 3), np.arange(3).reshape(-1, 3), process=False)
    assert "coincide" in _err(_write(tmp_path, _binary(m), "s.stl")).message


def test_triangle_cap(tmp_path):
    f = _write(tmp_path, _binary(trimesh.creation.box((1, 1, 1))))
    assert "limit" in _err(f, max_triangles=11).message
    assert len(load_stl(f, max_triangles=12).faces) == 12


def test_size_cap(tmp_path):
    f = _write(tmp_path, _binary(trimesh.creation.box((1, 1, 1))))
    assert "larger than" in _err(f, max_bytes=500).message


def test_inconsistent_winding_is_rejected(tmp_path):
    box = trimesh.creation.box((10, 10, 10))
    faces = box.faces.copy()
    faces[0] = faces[0][::-1]
    bad = trimesh.Trimesh(box.vertices, faces, process=False)
    assert "consistently oriented" in _err(_write(tmp_path, _binary(bad))).message


def test_unknown_unit(tmp_path):
    f = _write(tmp_path, _binary(trimesh.creation.box((1, 1, 1))))
    assert "unit" in _err(f, unit="parsec").message
