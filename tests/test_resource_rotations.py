"""KUKA A, B, C angles (R = Rz(A)·Ry(B)·Rx(C)), angle wrapping and pose conversions."""

import numpy as np
import pytest

from rmp.resource import (
    abc_from_matrix,
    invert_pose,
    matrix_from_abc,
    pose_from_xyzabc,
    wrap_angle,
    xyzabc_from_pose,
)


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def test_matrix_from_abc_is_rz_ry_rx_built_by_hand():
    rng = np.random.default_rng(10)
    abc = rng.uniform(-180, 180, size=(50, 3))
    got = matrix_from_abc(abc)
    for (a, b, c), r in zip(np.deg2rad(abc), got, strict=True):
        np.testing.assert_allclose(r, _rz(a) @ _ry(b) @ _rx(c), atol=1e-15)


def test_known_kuka_orientations():
    # A = 90: tool x along base y.
    np.testing.assert_allclose(matrix_from_abc([90, 0, 0]) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    # B = 90: tool z along base x (the flange at HOME), tool x along base -z.
    r = matrix_from_abc([0, 90, 0])
    np.testing.assert_allclose(r[:, 2], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(r[:, 0], [0, 0, -1], atol=1e-15)
    # C = 180: tool z along base -z (pointing down).
    np.testing.assert_allclose(matrix_from_abc([0, 0, 180])[:, 2], [0, 0, -1], atol=1e-15)


def test_abc_round_trip_away_from_gimbal_lock():
    rng = np.random.default_rng(11)
    abc = np.column_stack(
        [
            rng.uniform(-179.9, 180, 500),
            rng.uniform(-89.9, 89.9, 500),
            rng.uniform(-179.9, 180, 500),
        ]
    )
    back = abc_from_matrix(matrix_from_abc(abc))
    np.testing.assert_allclose(back, abc, atol=1e-9)
    np.testing.assert_allclose(matrix_from_abc(back), matrix_from_abc(abc), atol=1e-14)


def test_abc_ranges_and_matrix_round_trip_for_any_rotation():
    rng = np.random.default_rng(12)
    quat = rng.normal(size=(300, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    w, x, y, z = quat.T
    r = np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=-2,
    )
    abc = abc_from_matrix(r)
    assert np.all((abc[:, [0, 2]] > -180) & (abc[:, [0, 2]] <= 180))
    assert np.all(np.abs(abc[:, 1]) <= 90)
    np.testing.assert_allclose(matrix_from_abc(abc), r, atol=1e-12)


@pytest.mark.parametrize("b", [90.0, -90.0])
def test_gimbal_lock_is_deterministic(b):
    for a, c in [(0, 0), (30, 0), (30, 40), (-170, 100), (0, -60)]:
        r = matrix_from_abc([a, b, c])
        abc = abc_from_matrix(r)
        assert abc[1] == b
        assert abc[2] == 0.0  # C carries nothing at gimbal lock
        expected_a = a - c if b > 0 else a + c
        assert np.isclose(wrap_angle(np.deg2rad(abc[0] - expected_a)), 0.0, atol=1e-9)
        np.testing.assert_allclose(matrix_from_abc(abc), r, atol=1e-12)


def test_wrap_angle_interval():
    x = np.array([-np.pi, np.pi, 3 * np.pi, -3 * np.pi, 0.1, 7.0, -7.0])
    w = wrap_angle(x)
    assert np.all((w > -np.pi) & (w <= np.pi))
    assert w[0] == np.pi and w[1] == np.pi
    np.testing.assert_allclose(np.sin(w), np.sin(x), atol=1e-12)
    np.testing.assert_allclose(np.cos(w), np.cos(x), atol=1e-12)


def test_pose_round_trip_and_inverse():
    v = np.array([[1790.0, 0.0, 1784.0, 0.0, 90.0, 0.0], [100.0, -20.0, 5.0, 10.0, -30.0, 170.0]])
    t = pose_from_xyzabc(v)
    np.testing.assert_allclose(xyzabc_from_pose(t), v, atol=1e-9)
    np.testing.assert_allclose(invert_pose(t) @ t, np.broadcast_to(np.eye(4), t.shape), atol=1e-12)
