"""Joint torques (Eq. 3-5) against independent computations: Jᵀ·wrench and -∂V/∂q."""

import numpy as np
import pytest
from conftest import random_joint_values

from rmp.resource import (
    GRAVITY_FLOOR_MM_S2,
    forward_kinematics,
    jacobian,
    joint_torques,
    link_com_positions,
    tcp_pose,
)

G = np.array(GRAVITY_FLOOR_MM_S2)


def test_tcp_wrench_torques_equal_jacobian_transpose(robot, ee):
    rng = np.random.default_rng(20)
    q = random_joint_values(robot, 200, 21)
    force = rng.normal(scale=400.0, size=(200, 3))
    moment = rng.normal(scale=2e4, size=(200, 3))
    tau = joint_torques(robot, ee, q, np.zeros(3), force, moment)
    jac = jacobian(robot, q, ee.T_flange_tcp[:3, 3])
    expected = np.einsum("nij,ni->nj", jac, np.concatenate([force, moment], axis=1))
    scale = np.abs(expected).max()
    print(f"max |τ - Jᵀw| = {np.abs(tau - expected).max():.2e} N·mm (|τ| up to {scale:.2e})")
    np.testing.assert_allclose(tau, expected, atol=1e-9 * scale)


def _potential_Nmm(robot, ee, q, gravity):
    """Potential energy of all link and end-effector weights, N·mm (kg·mm/s² · mm · 1e-3)."""
    coms = link_com_positions(robot, q)
    flange = forward_kinematics(robot, q)
    com_ee = np.einsum("...ij,j->...i", flange[..., :3, :3], ee.com_mm) + flange[..., :3, 3]
    v_links = -np.einsum("...lk,k,l->...", coms, gravity, robot.link_mass_kg)
    v_ee = -ee.mass_kg * (com_ee @ gravity)
    return (v_links + v_ee) * 1e-3


@pytest.mark.parametrize(
    "gravity", [G, np.array([0.0, 9810.0, 0.0]), np.array([3000.0, -2000.0, -9000.0])]
)
def test_gravity_torques_equal_minus_potential_gradient(robot, ee, gravity):
    q = random_joint_values(robot, 100, 22)
    tau = joint_torques(robot, ee, q, gravity, np.zeros(3))
    h = 1e-5
    grad = np.empty_like(q)
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        grad[:, i] = (
            _potential_Nmm(robot, ee, q + dq, gravity) - _potential_Nmm(robot, ee, q - dq, gravity)
        ) / (2 * h)
    err = np.abs(tau + grad).max()
    print(f"max |τ + ∂V/∂q| = {err:.2e} N·mm (|τ| up to {np.abs(tau).max():.2e})")
    np.testing.assert_allclose(tau, -grad, atol=1e-7 * np.abs(tau).max())


def test_hand_computed_vertical_force_at_home(robot, ee):
    # HOME: TCP at (1970, 0, 1464); A2 at x 350, A3 at (350, 0, 1825), wrist point (1550, 0, 1784).
    np.testing.assert_allclose(tcp_pose(robot, ee, robot.home)[:3, 3], [1970, 0, 1464], atol=1e-9)
    tau = joint_torques(robot, ee, robot.home, np.zeros(3), [0.0, 0.0, -1000.0])
    # A force pulling the tool down turns A2, A3, A5 (axes +y) positively; A1, A4, A6 not at all.
    expected = [0.0, 1620.0e3, 1620.0e3, 0.0, 420.0e3, 0.0]
    np.testing.assert_allclose(tau, expected, atol=1e-6)


def test_moment_about_base_z_loads_only_a1_at_home(robot, ee):
    tau = joint_torques(robot, ee, robot.home, np.zeros(3), np.zeros(3), [0.0, 0.0, 5.0e4])
    # A1 turns about -z; every other axis is horizontal at HOME: only A1 carries it.
    assert tau[0] == pytest.approx(-5.0e4)
    np.testing.assert_allclose(tau[1:], 0.0, atol=1e-9)


def test_gravity_alone_at_home(robot, ee):
    tau = joint_torques(robot, ee, robot.home, G, np.zeros(3))
    assert tau[0] == pytest.approx(0.0, abs=1e-6)  # A1 is vertical
    # The forearm, wrist and tool hang in front of A2/A3: both carry ~1.9e6 N·mm, positive.
    assert 1.5e6 < tau[2] < 2.5e6 and 1.5e6 < tau[1] < 2.5e6
    # Hand sum for A3: weights of links 3..6 and the tool times their lever arm in x.
    coms = link_com_positions(robot, robot.home)
    flange = forward_kinematics(robot, robot.home)
    com_ee = flange[:3, :3] @ ee.com_mm + flange[:3, 3]
    x_a3 = 350.0
    lever = np.append(coms[2:, 0] - x_a3, com_ee[0] - x_a3)
    mass = np.append(robot.link_mass_kg[2:], ee.mass_kg)
    assert tau[2] == pytest.approx(np.sum(mass * 9.81 * lever), rel=1e-12)


def test_torques_broadcast_over_poses_and_loads(robot, ee):
    q = random_joint_values(robot, 6, 23).reshape(2, 3, 6)
    force = np.array([100.0, -50.0, 20.0])
    tau = joint_torques(robot, ee, q, G, force)
    assert tau.shape == (2, 3, 6)
    for idx in np.ndindex(2, 3):
        np.testing.assert_allclose(tau[idx], joint_torques(robot, ee, q[idx], G, force), rtol=1e-13)


def test_centre_of_mass_frames_place_the_masses_in_the_links(robot, ee):
    """The CoM frame mapping of the robot file puts every Table A1 centre inside its link."""
    c = link_com_positions(robot, np.zeros(6))  # arm stretched forward
    # Link 1 (rotating column): on the A1 axis, between the mounting face and the A2 axis.
    assert np.hypot(c[0, 0], c[0, 1]) < 10 and 400 < c[0, 2] < 675
    # Link 2 (1150 mm link arm from x 350 to x 1500): roughly half-way along it.
    assert 350 + 0.3 * 1150 < c[1, 0] < 350 + 0.6 * 1150 and abs(c[1, 2] - 675) < 10
    # Link 3: in front of A3 (x 1500), near the forearm line.
    assert 1500 < c[2, 0] < 1500 + 600 and abs(c[2, 2] - 634) < 50
    # Link 4: behind the wrist point (x 2700); link 5: just in front; link 6: behind the flange.
    assert 2500 < c[3, 0] < 2700 and 2700 < c[4, 0] < 2940 and 2900 < c[5, 0] < 2940
    # End-effector: in front of the flange face, 104 mm out along flange z.
    flange = forward_kinematics(robot, np.zeros(6))
    com_ee = flange[:3, :3] @ ee.com_mm + flange[:3, 3]
    assert com_ee[0] == pytest.approx(2940 + 104.41)
