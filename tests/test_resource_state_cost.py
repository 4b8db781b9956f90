"""TCP deviation (Eq. 9), state cost (Eq. 10) and the fused state-cost chain."""

import numpy as np
import pytest
from conftest import random_joint_values

from rmp.resource import (
    GRAVITY_FLOOR_MM_S2,
    evaluate_tcp_poses,
    ik_tcp_for_status,
    jacobian,
    joint_deflection,
    joint_torques,
    state_cost,
    status_turn,
    tcp_deviation,
    tcp_pose,
    within_limits,
    wrap_angle,
)

G = np.array(GRAVITY_FLOOR_MM_S2)


#: Random configurations keep this distance from the wrist and elbow singularities, rad.
MARGIN = 0.02


def test_deviation_is_jacobian_times_dq_for_small_dq(robot, ee):
    q = random_joint_values(robot, 100, 40, margin_rad=MARGIN)
    rng = np.random.default_rng(41)
    dq = rng.normal(scale=2e-5, size=q.shape)
    dx = tcp_deviation(robot, ee, q, dq)
    lin = np.einsum("nij,nj->ni", jacobian(robot, q, ee.T_flange_tcp[:3, 3])[:, :3], dq)
    rel = np.linalg.norm(dx - lin, axis=1) / np.linalg.norm(lin, axis=1)
    print(f"|δx - J·δq| / |J·δq|: max {rel.max():.2e} for |δq| ~ 2e-5 rad")
    assert rel.max() < 1e-3


def test_deviation_equals_difference_of_chain_fk(robot, ee):
    q = random_joint_values(robot, 100, 42, margin_rad=MARGIN)
    rng = np.random.default_rng(43)
    for scale in (1e-4, 0.05, 1.0):  # series and trigonometric paths of the angle addition
        dq = rng.normal(scale=scale, size=q.shape)
        expected = tcp_pose(robot, ee, q + dq)[:, :3, 3] - tcp_pose(robot, ee, q)[:, :3, 3]
        np.testing.assert_allclose(tcp_deviation(robot, ee, q, dq), expected, atol=1e-9)


def test_state_cost_is_euclidean_norm():
    assert state_cost([3.0, 4.0, 12.0]) == pytest.approx(13.0)
    np.testing.assert_allclose(state_cost(np.zeros((2, 3))), [0.0, 0.0])


def test_evaluate_matches_the_chain_of_public_functions(robot, ee):
    q_true = random_joint_values(robot, 600, 44, margin_rad=MARGIN)
    poses = tcp_pose(robot, ee, q_true)
    rng = np.random.default_rng(45)
    force = rng.normal(scale=300.0, size=(len(q_true), 3))
    status = 3  # behind axis 1, elbow up: reaches only part of the poses
    ev = evaluate_tcp_poses(robot, ee, poses, force, G, status)
    q, ok = ik_tcp_for_status(robot, ee, poses, status)
    np.testing.assert_array_equal(ev.ok, ok)
    assert ok.any() and not ok.all()
    np.testing.assert_allclose(ev.q[ok], q[ok], atol=1e-12)
    tau = joint_torques(robot, ee, q[ok], G, force[ok])
    np.testing.assert_allclose(ev.tau_Nmm[ok], tau, rtol=1e-9, atol=1e-6)
    dq = joint_deflection(robot.compliance, tau)
    np.testing.assert_allclose(ev.dq[ok], dq, rtol=1e-9, atol=1e-15)
    dx = tcp_pose(robot, ee, q[ok] + dq)[:, :3, 3] - tcp_pose(robot, ee, q[ok])[:, :3, 3]
    np.testing.assert_allclose(ev.dx_mm[ok], dx, atol=1e-9)
    np.testing.assert_allclose(ev.cost_mm[ok], np.linalg.norm(dx, axis=1), atol=1e-9)
    np.testing.assert_array_equal(ev.within_limits, ok & within_limits(robot, ev.q))
    # Where the Status cannot reach the pose every result is NaN.
    bad = ~ok
    assert np.isnan(ev.q[bad]).all() and np.isnan(ev.cost_mm[bad]).all()
    assert not ev.within_limits[bad].any()
    cost = ev.cost_mm[ok]
    print(f"state cost over {ok.sum()} poses: {cost.min():.3f}..{cost.max():.3f} mm")


def test_evaluate_with_a_status_per_pose_and_a_constant_force(robot, ee):
    q_true = random_joint_values(robot, 300, 46, margin_rad=MARGIN)
    s, _ = status_turn(robot, q_true)
    poses = tcp_pose(robot, ee, q_true)
    force = np.array([-60.0, 180.0, 25.0])
    ev = evaluate_tcp_poses(robot, ee, poses, force, G, s)
    assert ev.ok.all()
    assert np.abs(wrap_angle(ev.q - q_true)).max() < 1e-9  # A4/A6 up to 2π
    ev2 = evaluate_tcp_poses(robot, ee, poses, np.broadcast_to(force, (len(s), 3)), G, s)
    np.testing.assert_allclose(ev.cost_mm, ev2.cost_mm, rtol=1e-13)


def test_upward_cutting_force_reduces_the_gravity_sag(robot, ee):
    q = robot.home
    pose = tcp_pose(robot, ee, q)[None]
    f = np.array([[0.0, 0.0, 200.0]])  # pushing the cutter up
    e0 = evaluate_tcp_poses(robot, ee, pose, np.zeros((1, 3)), G, 2)
    e1 = evaluate_tcp_poses(robot, ee, pose, f, G, 2)
    # Gravity bends the arm down; the upward cutting force reduces the sag.
    assert e0.dx_mm[0, 2] < 0 and e1.dx_mm[0, 2] > e0.dx_mm[0, 2]
    np.testing.assert_allclose(e0.q[0], q, atol=1e-12)
