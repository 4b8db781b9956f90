"""Forward/inverse kinematics of the KR 270 R2700 ultra: HOME, zero pose, Status/Turn, IK∘FK."""

import numpy as np
import pytest
from conftest import random_joint_values

from rmp.resource import (
    forward_kinematics,
    ik_for_status,
    ik_tcp_for_status,
    inverse_kinematics,
    jacobian,
    status_turn,
    tcp_pose,
    unwrap_joints,
    within_limits,
    wrap_angle,
    xyzabc_from_pose,
)


def _deg(*values):
    return np.deg2rad(np.array(values, dtype=float))


def test_home_flange_pose_and_status(robot):
    np.testing.assert_allclose(robot.home, _deg(0, -90, 90, 0, 0, 0))
    xyzabc = xyzabc_from_pose(forward_kinematics(robot, robot.home))
    np.testing.assert_allclose(xyzabc, [1790, 0, 1784, 0, 90, 0], atol=1e-9)
    s, t = status_turn(robot, robot.home)
    assert (int(s), int(t)) == (2, 2)


def test_zero_pose_flange_is_stretched_forward(robot):
    t = forward_kinematics(robot, np.zeros(6))
    np.testing.assert_allclose(t[:3, 3], [2940, 0, 634], atol=1e-9)
    np.testing.assert_allclose(t[:3, 2], [1, 0, 0], atol=1e-15)  # flange z forward


def test_elbow_boundary_is_derived_from_the_chain(robot):
    expected = -np.arctan2(41.0, 1200.0)
    assert robot.arm.q3_stretched == pytest.approx(expected, abs=1e-15)
    assert np.rad2deg(expected) == pytest.approx(-1.957, abs=1e-3)


@pytest.mark.parametrize(
    ("q_deg", "s", "t"),
    [
        ((0, -90, 90, 0, 0, 0), 2, 2),  # HOME
        ((10, -90, 90, 0, -30, 0), 6, 2 + 16),  # wrist flipped: A5 < 0
        ((0, -90, -10, 0, 30, 0), 0, 2 + 4),  # elbow down (A3 below -1.957°), wrist in front
        ((0, -90, -60, 0, 30, 0), 1, 2 + 4),  # forearm folded back: wrist point x = -669 mm
        ((0, -90, -1.9, 0, 30, 0), 2, 2 + 4),  # just above the elbow boundary
        ((0, -90, -2.0, 0, 30, 0), 0, 2 + 4),  # just below it
        ((180, -90, 90, 0, 0, 0), 2, 2),  # behind in the base frame, in front in A1's frame
        ((-30, -45, 100, -20, 40, -100), 2, 1 + 2 + 8 + 32),
    ],
)
def test_status_turn_hand_computed(robot, q_deg, s, t):
    got_s, got_t = status_turn(robot, _deg(*q_deg))
    assert (int(got_s), int(got_t)) == (s, t)


#: Random configurations keep this distance from the wrist and elbow singularities.
MARGIN = np.deg2rad(1.0)


def test_ik_fk_round_trip_all_branches(robot):
    q = random_joint_values(robot, 3000, 1, margin_rad=MARGIN)
    poses = forward_kinematics(robot, q)
    s, _ = status_turn(robot, q)
    q_all, ok = inverse_kinematics(robot, poses)
    assert q_all.shape == (len(q), 8, 6) and ok.shape == (len(q), 8)
    # The branch with the configuration's own Status reproduces it (A4/A6 up to 2π).
    own = q_all[np.arange(len(q)), s]
    assert ok[np.arange(len(q)), s].all()
    err = np.abs(wrap_angle(own - q))
    print(f"IK joint error, own branch: max {err.max():.2e} rad")
    assert err.max() <= 1e-9
    # Every reachable branch reproduces the pose and has the Status of its index.
    fk = forward_kinematics(robot, np.where(ok[..., None], q_all, 0.0))
    pose_err = np.abs(fk - poses[:, None])[ok]
    print(f"FK of all {ok.sum()} reachable branches: max pose error {pose_err.max():.2e}")
    assert pose_err[..., :3, 3].max() <= 1e-9  # mm
    assert pose_err[..., :3, :3].max() <= 1e-9
    s_all, _ = status_turn(robot, np.where(ok[..., None], q_all, 0.0))
    assert np.array_equal(s_all[ok], np.broadcast_to(np.arange(8), ok.shape)[ok])
    # All 8 branches occur, and joint values lie in (-180°, 180°].
    assert ok.any(axis=0).all()
    assert np.all((q_all[ok] > -np.pi) & (q_all[ok] <= np.pi))


def test_ik_for_status_equals_that_branch_of_full_ik(robot):
    q = random_joint_values(robot, 500, 2, margin_rad=MARGIN)
    poses = forward_kinematics(robot, q)
    q_all, ok_all = inverse_kinematics(robot, poses)
    for status in range(8):
        q1, ok1 = ik_for_status(robot, poses, status)
        assert np.array_equal(ok1, ok_all[:, status])
        np.testing.assert_array_equal(q1[ok1], q_all[ok1, status])
    # A Status per pose.
    s, _ = status_turn(robot, q)
    q2, ok2 = ik_for_status(robot, poses, s)
    assert ok2.all()
    assert np.abs(wrap_angle(q2 - q)).max() <= 1e-9


def test_ik_for_tcp_poses_of_the_off_axis_tool(robot, ee):
    q = random_joint_values(robot, 500, 3, margin_rad=MARGIN)
    s, _ = status_turn(robot, q)
    q2, ok = ik_tcp_for_status(robot, ee, tcp_pose(robot, ee, q), s)
    assert ok.all()
    assert np.abs(wrap_angle(q2 - q)).max() <= 1e-9


def test_unreachable_poses_are_not_ok(robot):
    far = np.eye(4)
    far[:3, 3] = [5000.0, 0.0, 600.0]
    q, ok = inverse_kinematics(robot, far)
    assert not ok.any()
    assert np.isnan(q).all()
    assert not within_limits(robot, q).any()


def test_ik_at_wrist_singularity_is_deterministic(robot):
    q = _deg(20, -70, 80, 35, 0, -50)
    pose = forward_kinematics(robot, q)
    q_all, ok = inverse_kinematics(robot, pose)
    assert ok[[0, 2, 4, 6]].all()
    np.testing.assert_allclose(
        forward_kinematics(robot, q_all[ok]), np.broadcast_to(pose, (ok.sum(), 4, 4)), atol=1e-9
    )
    # A4 takes no part of the rotation at the singularity: it is 0 (or π in the flipped branch).
    assert np.allclose(np.sin(q_all[ok, 3]), 0.0, atol=1e-12)
    # q4 + q6 is the physical rotation.
    assert np.isclose(wrap_angle(q_all[2, 3] + q_all[2, 5] - (q[3] + q[5])), 0.0, atol=1e-9)


def test_within_limits(robot):
    assert within_limits(robot, robot.home)
    q = np.tile(robot.home, (4, 1))
    q[1, 1] = np.deg2rad(-2.0)  # A2 above -5°
    q[2, 4] = np.deg2rad(123.0)  # A5 beyond 122.5°
    q[3, 0] = np.nan
    assert within_limits(robot, q).tolist() == [True, False, False, False]
    edge = robot.q_max.copy()
    assert within_limits(robot, edge)


def test_unwrap_joints_makes_a4_a6_continuous():
    n = 50
    a6 = np.linspace(3.0, 3.6, n)  # crosses +180°
    a4 = np.linspace(-2.9, -3.5, n)  # crosses -180°
    q = np.zeros((n, 6))
    q[:, 0] = np.linspace(-1, 1, n)
    q[:, 3], q[:, 5] = wrap_angle(a4), wrap_angle(a6)
    u = unwrap_joints(q)
    np.testing.assert_allclose(u[:, 3], a4, atol=1e-12)
    np.testing.assert_allclose(u[:, 5], a6, atol=1e-12)
    np.testing.assert_array_equal(u[:, :3], q[:, :3])
    assert np.abs(np.diff(u[:, [3, 5]], axis=0)).max() < 0.1


def test_jacobian_matches_finite_differences(robot, ee):
    q = random_joint_values(robot, 20, 4, margin_rad=MARGIN)
    point = ee.T_flange_tcp[:3, 3]
    jac = jacobian(robot, q, point)
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        tp, tm = tcp_pose(robot, ee, q + dq), tcp_pose(robot, ee, q - dq)
        lin = (tp[:, :3, 3] - tm[:, :3, 3]) / (2 * h)
        np.testing.assert_allclose(jac[:, :3, i], lin, atol=1e-5)
        # Angular velocity: skew part of dR·Rᵀ.
        dr = (tp[:, :3, :3] - tm[:, :3, :3]) / (2 * h)
        w = dr @ np.swapaxes(tcp_pose(robot, ee, q)[:, :3, :3], 1, 2)
        omega = np.stack([w[:, 2, 1], w[:, 0, 2], w[:, 1, 0]], axis=-1)
        np.testing.assert_allclose(jac[:, 3:, i], omega, atol=1e-8)


def test_wrist_point_on_axis_1_takes_a1_zero(robot):
    # Flange z along base z (up) with the wrist point 1500 mm up the A1 axis.
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, 1500.0 + 240.0]
    q, ok = ik_for_status(robot, pose, 2)
    assert ok
    assert q[0] == 0.0
    np.testing.assert_allclose(forward_kinematics(robot, q), pose, atol=1e-9)
