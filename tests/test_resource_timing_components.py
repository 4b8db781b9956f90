"""The LIN timing model's orientation change, computed component by component, against the
rotation it describes: a matrix swivel (Rodrigues) that turns the old tool axis into the new
one, then the turn of the x axis about the new tool axis."""

from __future__ import annotations

import math

import numpy as np

from rmp.resource.timing import lin_joint_speeds, orientation_change


def _frames(rng, n):
    q, _ = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    return q * np.sign(np.linalg.det(q))[:, None, None]


def _rodrigues(axis, angle):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def test_swivel_turns_the_tool_axis_and_rotation_is_the_turn_about_it():
    rng = np.random.default_rng(7)
    R0, R1 = _frames(rng, 300), _frames(rng, 300)
    R1[:50] = R0[:50] @ np.diag([1.0, -1.0, -1.0])  # antiparallel tool axes (swivel π)
    R1[50:100] = R0[50:100]  # no change at all
    swivel, rotation = orientation_change(R0, R1)
    for i in range(300):
        z0, z1, x0, x1 = R0[i][:, 2], R1[i][:, 2], R0[i][:, 0], R1[i][:, 0]
        assert math.isclose(swivel[i], math.acos(np.clip(z0 @ z1, -1, 1)), abs_tol=1e-7)
        axis = np.cross(z0, z1)
        if np.linalg.norm(axis) < 1e-9:  # any perpendicular of z0
            axis = np.cross(z0, [1.0, 0, 0] if abs(z0[0]) < 0.9 else [0, 1.0, 0])
        R_sw = _rodrigues(axis / np.linalg.norm(axis), swivel[i])
        np.testing.assert_allclose(R_sw @ z0, z1, atol=1e-9)
        x0r = R_sw @ x0
        turn = math.atan2(np.cross(x0r, x1) @ z1, x0r @ x1)
        assert math.isclose(rotation[i], abs(turn), abs_tol=1e-9)
    assert np.all(swivel[:50] > math.pi - 1e-9) and np.all(rotation[50:100] == 0)


def test_lin_time_is_the_longest_of_length_swivel_and_rotation():
    rng = np.random.default_rng(8)
    n = 200
    T0, T1 = np.tile(np.eye(4), (n, 1, 1)), np.tile(np.eye(4), (n, 1, 1))
    T0[:, :3, :3], T1[:, :3, :3] = _frames(rng, n), _frames(rng, n)
    T0[:, :3, 3] = rng.normal(0, 100, (n, 3))
    T1[:, :3, 3] = T0[:, :3, 3] + rng.normal(0, 5, (n, 3))
    dq = rng.normal(0, 0.05, (n, 6))
    speed = lin_joint_speeds(T0, T1, dq, 20.0, 30.0, 45.0)
    swivel, rotation = orientation_change(T0[:, :3, :3], T1[:, :3, :3])
    for i in range(n):
        t = max(
            math.dist(T0[i, :3, 3], T1[i, :3, 3]) / 20.0,
            math.degrees(swivel[i]) / 30.0,
            math.degrees(rotation[i]) / 45.0,
        )
        np.testing.assert_allclose(speed[i], np.abs(dq[i]) / t, rtol=1e-12)
