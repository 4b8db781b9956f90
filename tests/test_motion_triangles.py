"""The gouge check's surface clipping and subdivision (``rmp.motion.triangles``) against
trimesh's ``slice_faces_plane`` and ``subdivide_to_size`` as oracles: the same triangles, with
the same corners, in the same order, to the bit (the gouge oracle tests rely on it)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
import trimesh.intersections
import trimesh.remesh

from rmp.motion.triangles import clip_to_box, clip_to_half_space, subdivide_to_size


def _trimesh_clip(V, F, lo, hi):
    v, f = V, F
    for i in range(3):
        for sign, at in ((1.0, lo), (-1.0, hi)):
            if len(f) == 0:
                return np.zeros((0, 3, 3))
            normal = np.zeros(3)
            normal[i] = sign
            v, f = trimesh.intersections.slice_faces_plane(v, f, normal, at)[:2]
    return np.asarray(v, float)[f] if len(f) else np.zeros((0, 3, 3))


def _random_soup(rng, snapped: bool):
    n = int(rng.integers(1, 40))
    V = rng.uniform(-10.0, 10.0, (2 * n + 3, 3))
    lo, hi = rng.uniform(-6.0, 0.0, 3), rng.uniform(0.0, 6.0, 3)
    if snapped:  # vertices and faces on the clipping planes
        V, lo, hi = np.round(V), np.round(lo), np.round(hi)
    F = rng.integers(0, len(V), (n, 3))
    F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])]
    return V, F, lo, hi


@pytest.mark.parametrize("snapped", [False, True])
def test_clip_and_subdivide_give_trimesh_triangles_bit_for_bit(snapped):
    rng = np.random.default_rng(7 + snapped)
    clipped = cut = 0
    for _ in range(150):
        V, F, lo, hi = _random_soup(rng, snapped)
        if len(F) == 0:
            continue
        ref = _trimesh_clip(V, F, lo, hi)
        mine = clip_to_box(V[F], lo, hi)
        assert mine.shape == ref.shape and np.array_equal(mine, ref)
        clipped += len(mine) > 0
        cut += len(mine) != len(F)
        if len(mine) == 0:
            continue
        max_edge = float(rng.uniform(0.5, 4.0))
        v, f = trimesh.remesh.subdivide_to_size(
            trimesh.Trimesh(mine.reshape(-1, 3), process=False).vertices,
            np.arange(mine.shape[0] * 3).reshape(-1, 3),
            max_edge=max_edge,
            max_iter=60,
        )
        small = subdivide_to_size(mine, max_edge, max_iter=60)
        assert np.array_equal(small, np.asarray(v, float)[f])
        assert ((np.diff(small[:, [0, 1, 2, 0]], axis=1) ** 2).sum(axis=2) ** 0.5).max() <= max_edge
    assert clipped > 50 and cut > 50  # the cases were exercised


def test_faces_in_a_clipping_plane_are_kept_when_they_face_away():
    up = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]])  # normal +z
    down = up[:, [0, 2, 1]]  # normal -z
    flat = np.array([[[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]])  # degenerate
    normal, origin = np.array([0.0, 0, 1]), np.zeros(3)
    for T in (up, down, flat):
        ref_v, ref_f = trimesh.intersections.slice_faces_plane(
            T.reshape(-1, 3), np.arange(3).reshape(1, 3), normal, origin
        )[:2]
        ref = np.asarray(ref_v, float)[ref_f] if len(ref_f) else np.zeros((0, 3, 3))
        assert np.array_equal(clip_to_half_space(T, normal, origin), ref)
    assert len(clip_to_half_space(down, normal, origin)) == 1
    assert len(clip_to_half_space(up, normal, origin)) == 0


def test_subdivision_keeps_the_area_and_refuses_endless_rounds():
    T = np.array([[[0.0, 0, 0], [8, 0, 0], [0, 8, 0]]])
    small = subdivide_to_size(T, 1.0)
    area = 0.5 * np.linalg.norm(
        np.cross(small[:, 1] - small[:, 0], small[:, 2] - small[:, 0]), axis=1
    )
    assert np.isclose(area.sum(), 32.0) and len(small) == 4**4
    with pytest.raises(ValueError):
        subdivide_to_size(T, 1.0, max_iter=2)
