"""The workpiece mesh against trimesh as an oracle: merged vertices, faces, normals, edge
adjacency, watertightness and the point containment test; containment also against the exact
answer for a box where rays run through its corners."""

import numpy as np
import pytest
import trimesh
from conftest import JOBS

from rmp.product import Mesh, feature_edges, load_stl

SHIPPED_STLS = sorted(JOBS.glob("*/*.stl"))


def _trimesh_of_file(path) -> trimesh.Trimesh:
    """trimesh's reading of the same STL: its triangles, merged as trimesh merges them."""
    soup = trimesh.load(path, process=False)
    return trimesh.Trimesh(
        soup.triangles.reshape(-1, 3), np.arange(3 * len(soup.faces)).reshape(-1, 3)
    )


def _export(tmp_path, mesh: trimesh.Trimesh, name="m.stl"):
    f = tmp_path / name
    f.write_bytes(trimesh.exchange.stl.export_stl(mesh))
    return f


@pytest.mark.parametrize("stl", SHIPPED_STLS, ids=lambda p: p.parent.name)
def test_shipped_stls_read_as_trimesh_reads_them(stl):
    m, t = load_stl(stl), _trimesh_of_file(stl)
    assert t.volume > 0  # the shipped parts are outward already: no flip on either side
    np.testing.assert_array_equal(m.vertices, t.vertices)
    np.testing.assert_array_equal(m.faces, t.faces)
    np.testing.assert_array_equal(m.face_normals, t.face_normals)
    np.testing.assert_array_equal(m.edges_unique, t.edges_unique)
    np.testing.assert_array_equal(m.edges_unique_inverse, t.edges_unique_inverse)
    np.testing.assert_array_equal(m.bounds, t.bounds)
    np.testing.assert_allclose(m.triangles_center, t.triangles_center, rtol=0, atol=1e-12)
    assert m.is_watertight == t.is_watertight
    assert m.volume == pytest.approx(t.volume, rel=1e-12)
    assert m.source == str(stl)


def _solids():
    yield "box", trimesh.creation.box((10, 20, 30))
    yield "sphere", trimesh.creation.icosphere(3, radius=7.3)
    yield "annulus", trimesh.creation.annulus(r_min=3, r_max=8, height=4, sections=40)
    yield "cylinder", trimesh.creation.cylinder(radius=5, height=9, sections=48)


@pytest.mark.parametrize(("name", "solid"), list(_solids()), ids=[n for n, _ in _solids()])
def test_contains_agrees_with_trimesh(tmp_path, name, solid):
    m = load_stl(_export(tmp_path, solid))
    lo, hi = solid.bounds
    rng = np.random.default_rng(7)
    P = rng.uniform(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo), (4000, 3))
    d = np.abs(trimesh.proximity.signed_distance(solid, P))
    P = P[d > 1e-6]  # on the surface the answer is undefined for both
    inside = m.contains(P)
    np.testing.assert_array_equal(inside, solid.contains(P))
    assert 0 < inside.sum() < len(P)


@pytest.mark.parametrize("stl", SHIPPED_STLS, ids=lambda p: p.parent.name)
def test_contains_on_the_shipped_parts_agrees_with_trimesh(stl):
    m, t = load_stl(stl), _trimesh_of_file(stl)
    lo, hi = m.bounds
    rng = np.random.default_rng(3)
    P = rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), (3000, 3))
    np.testing.assert_array_equal(m.contains(P), t.contains(P))


def test_contains_where_rays_run_through_corners_and_edges(tmp_path):
    """Points whose first rays pass exactly through a corner or along an edge of a box: the
    grazing rays are recognised and another direction decides (exact answer: inside the box)."""
    box = trimesh.creation.box(bounds=[[0.0, 0.0, 0.0], [4.0, 2.0, 1.0]])
    m = load_stl(_export(tmp_path, box))
    from rmp.tolerances import CONTAINS_DIRECTIONS

    d = np.asarray(CONTAINS_DIRECTIONS[0])
    corners = np.array(box.vertices)
    s = np.linspace(-3.0, 3.0, 61)
    P = (corners[:, None, :] + s[None, :, None] * d).reshape(-1, 3)
    mid = np.array([[2.0, 0.0, 0.5], [0.0, 1.0, 0.5], [2.0, 1.0, 1.0]])  # on edge lines
    P = np.vstack([P, (mid[:, None, :] + s[None, :, None] * d).reshape(-1, 3)])
    gap = np.minimum(P - box.bounds[0], box.bounds[1] - P).min(axis=1)
    P = P[np.abs(gap) > 1e-9]
    exact = np.all((P > box.bounds[0]) & (P < box.bounds[1]), axis=1)
    np.testing.assert_array_equal(m.contains(P), exact)
    assert exact.any() and not exact.all()


def test_feature_edges_of_a_trimesh_and_of_the_mesh_are_the_same(tmp_path):
    ring = trimesh.creation.annulus(r_min=3, r_max=8, height=4, sections=40)
    f = _export(tmp_path, ring)
    a, b = feature_edges(load_stl(f)), feature_edges(_trimesh_of_file(f))
    assert len(a) == len(b) > 0
    for x, y in zip(a, b, strict=True):
        assert (x.id, x.kind, x.faces) == (y.id, y.kind, y.faces)
        np.testing.assert_array_equal(np.stack([x.start, x.end]), np.stack([y.start, y.end]))
        np.testing.assert_array_equal(x.normals, y.normals)


def test_an_open_mesh_wound_against_its_stored_normals_is_flipped_with_its_normals(tmp_path):
    box = trimesh.creation.box((10, 20, 30))
    open_box = trimesh.Trimesh(box.vertices, box.faces[:10], process=False)
    data = bytearray(trimesh.exchange.stl.export_stl(open_box))
    rec = np.frombuffer(
        bytes(data[84:]), dtype=[("n", "<f4", (3,)), ("v", "<f4", (3, 3)), ("a", "<u2")]
    )
    rec = rec.copy()
    rec["n"] *= -1.0  # the file's normals disagree with its windings
    f = tmp_path / "open.stl"
    f.write_bytes(bytes(data[:84]) + rec.tobytes())
    m = load_stl(f)
    assert not m.is_watertight
    agree = np.einsum("ij,ij->i", m.face_normals, rec["n"])
    np.testing.assert_allclose(agree, 1.0, atol=1e-6)
    np.testing.assert_array_equal(m.face_normals, Mesh.from_faces(m.vertices, m.faces).face_normals)


def test_an_inside_out_solid_is_flipped(tmp_path):
    box = trimesh.creation.box((10, 20, 30))
    box.invert()
    m = load_stl(_export(tmp_path, box))
    assert m.volume == pytest.approx(6000.0)
    assert np.all(np.einsum("ij,ij->i", m.face_normals, m.triangles_center) > 0)  # outward
