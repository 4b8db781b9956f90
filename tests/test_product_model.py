"""Algorithm 1 / Eq. 1: edge of k at junctions, continuity, frames, vectorisation."""

import numpy as np
import pytest

from rmp.product import ProductModel, build_product_model, edge_rotation
from rmp.product.selection import SelectedEdge
from rmp.resource import pose_from_xyzabc

SQUARE = np.array([[0, 0, 0], [86, 0, 0], [86, 86, 0], [0, 86, 0]], float)


def _square(l=100):
    S, E = SQUARE, np.roll(SQUARE, -1, axis=0)
    R = edge_rotation(E - S, np.tile([0, 0, -1.0], (4, 1)))
    return ProductModel(S, E, R, edge_ids=("E1", "E2", "E3", "E4"), l=l)


def test_bounds_and_edge_of_at_junctions():
    p = _square()
    assert p.n_edges == 4 and p.k_max == 400
    k = np.array([0, 1e-9, 50, 100, 100 + 1e-9, 200, 250, 300, 300.5, 400])
    np.testing.assert_array_equal(p.edge_of(k), [0, 0, 0, 0, 1, 1, 2, 2, 3, 3])
    # paper section 6.2: A-B [0, 100], B-C (100, 200], C-D (200, 300], D-A (300, 400]
    assert p.edge_of(100).item() == 0 and p.edge_of(200).item() == 1


def test_positions_are_continuous_at_junctions_and_linear_on_edges():
    p = _square()
    for m in range(1, 4):
        at = p.frames(m * 100.0)
        after = p.frames(m * 100.0 + 1e-7)
        np.testing.assert_allclose(at[:3, 3], SQUARE[m], atol=1e-12)  # end of edge m
        np.testing.assert_allclose(after[:3, 3], at[:3, 3], atol=1e-6)
        # the rotation jumps to the next edge's frame right after the junction
        np.testing.assert_allclose(after[:3, 0], p.directions[m], atol=1e-12)
    np.testing.assert_allclose(p.frames(0.0)[:3, 3], SQUARE[0])
    np.testing.assert_allclose(p.frames(150.0)[:3, 3], [86, 43, 0])
    np.testing.assert_allclose(p.frames(375.0)[:3, 3], [0, 21.5, 0])


def test_frames_are_x_along_edge_z_tool_axis_y_z_cross_x():
    p = _square()
    T = p.frames(np.array([[10.0, 120.0], [250.0, 399.0]]))
    assert T.shape == (2, 2, 4, 4)
    R = T[..., :3, :3]
    np.testing.assert_allclose(
        R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0)
    np.testing.assert_allclose(R[0, 0, :, 0], [1, 0, 0])
    np.testing.assert_allclose(R[0, 1, :, 0], [0, 1, 0])
    np.testing.assert_allclose(R[..., :, 2], np.broadcast_to([0, 0, -1.0], (2, 2, 3)))
    np.testing.assert_allclose(R[..., :, 1], np.cross(R[..., :, 2], R[..., :, 0]))
    np.testing.assert_array_equal(T[..., 3, :], np.broadcast_to([0, 0, 0, 1.0], (2, 2, 4)))


def test_l_is_configurable():
    p = _square(l=50)
    assert p.k_max == 200
    assert p.edge_of(50).item() == 0 and p.edge_of(50.01).item() == 1
    np.testing.assert_allclose(p.frames(25.0)[:3, 3], [43, 0, 0])


def test_k_out_of_range_and_bad_models():
    p = _square()
    with pytest.raises(ValueError):
        p.frames(-1.0)
    with pytest.raises(ValueError):
        p.edge_of(400.5)
    with pytest.raises(ValueError):
        ProductModel(SQUARE, SQUARE, np.tile(np.eye(3), (4, 1, 1)))  # zero length
    with pytest.raises(ValueError):
        ProductModel(SQUARE, SQUARE + 1, np.tile(np.eye(3), (4, 1, 1)), l=0)


def test_edge_rotation_orthogonalises_the_tool_axis():
    R = edge_rotation([1, 0, 0], [0.01, 0, -1])
    np.testing.assert_allclose(R[:, 2], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(R[:, 1], [0, -1, 0], atol=1e-12)  # (-z) x (+x) = -y


def test_build_product_model_places_edges_in_the_robot_base():
    sel = [
        SelectedEdge(
            "a", "E1", np.array([0.0, 0, 0]), np.array([10.0, 0, 0]), np.array([0.0, 0, 1])
        ),
        SelectedEdge(
            "b", "E2", np.array([10.0, 0, 0]), np.array([10.0, 5, 0]), np.array([0.0, 0, 1])
        ),
    ]
    T = pose_from_xyzabc([1000, -200, 700, 90, 0, 0])  # part turned 90 deg about z
    p = build_product_model(sel, T, l=20)
    np.testing.assert_allclose(p.starts_mm, [[1000, -200, 700], [1000, -190, 700]], atol=1e-9)
    np.testing.assert_allclose(p.ends_mm[1], [995, -190, 700], atol=1e-9)
    np.testing.assert_allclose(p.directions, [[0, 1, 0], [-1, 0, 0]], atol=1e-12)
    np.testing.assert_allclose(p.tool_axes, [[0, 0, -1], [0, 0, -1]], atol=1e-12)
    assert p.labels == ("a", "b") and p.edge_ids == ("E1", "E2") and p.k_max == 40
