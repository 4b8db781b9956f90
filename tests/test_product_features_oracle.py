"""Feature edges found for all segments and vertices at once are those of the segment-by-segment
oracle (tests/oracles/features.py): the same ids, endpoints, normals (and their order), kinds
and faces, on every shipped part, a generated pocket of many edges and shuffled meshes."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from conftest import JOBS, REPO
from oracles import features as oracle

from rmp.product import feature_edges, load_stl
from rmp.product.mesh import Mesh, face_normals_of

PARTS = sorted(JOBS.glob("*/*.stl"))


def _assert_same(found, expected):
    assert len(found) == len(expected)
    for a, b in zip(found, expected, strict=True):
        assert (a.id, a.kind, a.faces) == (b.id, b.kind, b.faces)
        np.testing.assert_array_equal(a.start, b.start)
        np.testing.assert_array_equal(a.end, b.end)
        np.testing.assert_array_equal(a.normals, b.normals)


@pytest.mark.parametrize("part", PARTS, ids=[p.parent.name for p in PARTS])
@pytest.mark.parametrize("angle", [10.0, 30.0, 60.0])
def test_shipped_parts(part, angle):
    mesh = load_stl(part)
    _assert_same(feature_edges(mesh, angle), oracle.feature_edges(mesh, angle))


def test_generated_pocket_of_forty_edges(tmp_path):
    sys.path.insert(0, str(REPO / "benchmarks"))
    from _jobgen import write_polygon_job

    job = write_polygon_job(tmp_path / "poly", "poly", 40)
    mesh = load_stl(job.parent / "pocket.stl")
    edges = feature_edges(mesh)
    assert len(edges) > 40
    _assert_same(edges, oracle.feature_edges(mesh))


@pytest.mark.parametrize("seed", range(6))
def test_shuffled_triangles_and_flipped_normals(seed):
    """Triangles in another order and some reversed (their normals flipped): boundary and
    non-manifold segments and both orders of a segment's faces occur."""
    mesh = load_stl(next((JOBS / "tessellated_arcs").glob("*.stl")))
    rng = np.random.default_rng(seed)
    faces = np.asarray(mesh.faces)[rng.permutation(len(mesh.faces))]
    flip = rng.random(len(faces)) < 0.1
    faces[flip] = faces[flip][:, ::-1]
    faces = np.concatenate([faces, faces[:5]])[rng.permutation(len(faces) + 5)][20:]  # holes
    vertices = np.asarray(mesh.vertices)
    shuffled = Mesh(vertices, faces, face_normals_of(vertices, faces))
    _assert_same(feature_edges(shuffled), oracle.feature_edges(shuffled))
