"""Feature edges: threshold, boundary, collinear merging, convex/concave, stable ids."""

import numpy as np
import pytest
import trimesh
from conftest import JOBS

from rmp.product import feature_edges, load_stl
from rmp.product.features import FeatureEdge


def _roundtrip(mesh, tmp_path, name="m.stl"):
    """Through a binary STL file, as rmp reads parts."""
    f = tmp_path / name
    f.write_bytes(trimesh.exchange.stl.export_stl(mesh))
    return load_stl(f)


def _keyset(edges):
    return {(e.id, tuple(np.round(e.start, 6)), tuple(np.round(e.end, 6))) for e in edges}


def test_box_has_its_twelve_edges_even_when_split_like_a_cad_export(tmp_path):
    box = trimesh.creation.box((10, 20, 30))
    fine = box.subdivide().subdivide()  # every box edge split into 4 collinear pieces
    a = feature_edges(_roundtrip(box, tmp_path, "a.stl"))
    b = feature_edges(_roundtrip(fine, tmp_path, "b.stl"))
    assert len(a) == len(b) == 12
    assert _keyset(a) == _keyset(b)
    lengths = sorted(round(e.length_mm, 9) for e in b)
    assert lengths == [10.0] * 4 + [20.0] * 4 + [30.0] * 4
    for e in b:
        assert e.kind == "convex" and len(e.normals) == 2
        assert e.dihedral_deg == pytest.approx(90.0)
        np.testing.assert_allclose(e.normals @ e.direction, 0.0, atol=1e-12)


def test_ids_are_sorted_by_rounded_endpoints_start_smaller():
    mesh = load_stl(JOBS / "paper_square" / "block.stl")
    edges = feature_edges(mesh)
    keys = [(tuple(np.round(e.start, 3)), tuple(np.round(e.end, 3))) for e in edges]
    assert keys == sorted(keys)
    assert all(k[0] < k[1] for k in keys)
    assert [e.id for e in edges] == [f"E{i + 1}" for i in range(len(edges))]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ids_do_not_depend_on_triangle_or_vertex_order(tmp_path, seed):
    mesh = load_stl(JOBS / "hex_boss" / "plate.stl")
    rng = np.random.default_rng(seed)
    faces = mesh.faces[rng.permutation(len(mesh.faces))]
    faces = np.array([np.roll(f, rng.integers(3)) for f in faces])  # same winding, other start
    perm = rng.permutation(len(mesh.vertices))
    inv = np.argsort(perm)
    shuffled = trimesh.Trimesh(mesh.vertices[perm], inv[faces], process=False)
    assert _keyset(feature_edges(_roundtrip(shuffled, tmp_path))) == _keyset(feature_edges(mesh))


def test_feature_angle_threshold(tmp_path):
    # a plate folded by 20 degrees along y: the fold is an edge only below a 20 degree threshold
    a = np.radians(20)
    v = np.array(
        [
            [0, 0, 0],
            [10, 0, 0],
            [10, 10, 0],
            [0, 10, 0],
            [10 + 10 * np.cos(a), 0, 10 * np.sin(a)],
            [10 + 10 * np.cos(a), 10, 10 * np.sin(a)],
        ]
    )
    f = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]])
    mesh = _roundtrip(trimesh.Trimesh(v, f, process=False), tmp_path)
    coarse = feature_edges(mesh, 30.0)
    fine = feature_edges(mesh, 15.0)
    assert all(e.kind == "boundary" for e in coarse)
    fold = [e for e in fine if e.kind != "boundary"]
    assert len(fold) == 1 and fold[0].dihedral_deg == pytest.approx(20.0)
    np.testing.assert_allclose([fold[0].start, fold[0].end], [[10, 0, 0], [10, 10, 0]])
    # boundary: the plate outline, merged where straight: 2 + 2 + 1 + 1 sides
    assert len(coarse) == 6


def test_convex_and_concave_edges_of_the_pocket():
    edges = feature_edges(load_stl(JOBS / "paper_square" / "block.stl"))
    by_end = {(tuple(e.start), tuple(e.end)): e for e in edges}
    floor = by_end[((-43.0, -43.0, 59.0), (43.0, -43.0, 59.0))]  # pocket floor edge
    rim = by_end[((-43.0, -43.0, 60.0), (43.0, -43.0, 60.0))]  # pocket rim edge
    outer = by_end[((-80.0, -80.0, 60.0), (80.0, -80.0, 60.0))]
    assert floor.kind == "concave" and rim.kind == "convex" and outer.kind == "convex"
    np.testing.assert_allclose(floor.normals, [[0, 0, 1], [0, 1, 0]], atol=1e-12)
    assert len(edges) == 24  # 12 block edges + 12 pocket edges


def test_featureedge_properties():
    e = FeatureEdge(
        "E1", np.zeros(3), np.array([3.0, 4.0, 0.0]), np.array([[0, 0, 1.0]]), "boundary"
    )
    assert e.length_mm == 5.0 and e.dihedral_deg is None
    np.testing.assert_allclose(e.direction, [0.6, 0.8, 0])


def test_a_slowly_curving_edge_is_not_merged_into_a_chord():
    # a flat strip whose outline turns by 0.04 deg per segment (below the 0.05 deg collinearity
    # tolerance between neighbours) over 16 deg of arc, radius 1000 mm
    t = np.radians(np.arange(401) * 0.04)
    inner = np.column_stack([1000 * np.cos(t), 1000 * np.sin(t), np.zeros_like(t)])
    outer = inner * 1.01
    v = np.vstack([inner, outer])
    n = len(t)
    f = [(i, n + i, n + i + 1) for i in range(n - 1)] + [
        (i, n + i + 1, i + 1) for i in range(n - 1)
    ]
    edges = feature_edges(trimesh.Trimesh(v, np.array(f), process=True))
    rim = [e for e in edges if max(np.linalg.norm(e.start[:2]), np.linalg.norm(e.end[:2])) < 1001]
    assert len(rim) > 100
    for e in rim:  # every merged piece stays on the arc: its midpoint is off by < 1 um
        assert np.linalg.norm((e.start + e.end)[:2] / 2) == pytest.approx(1000.0, abs=1e-3)
    assert sum(e.length_mm for e in rim) == pytest.approx(1000 * t[-1], rel=1e-6)
