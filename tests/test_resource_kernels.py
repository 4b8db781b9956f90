"""The vectorised kernels against the definitional chain FK and numpy, their structural zeros,
and the chunking layer."""

import numpy as np
import pytest
from conftest import random_joint_values

from rmp.resource import (
    GRAVITY_FLOOR_MM_S2,
    evaluate_tcp_poses,
    forward_kinematics,
    joint_deflection,
    status_turn,
    tcp_pose,
)
from rmp.resource.kernels import (
    CHUNK,
    Vec3,
    branch_signs,
    const_vec3,
    ik_branch,
    is_structural_zero,
    joint_trig_of_q,
    point_position,
    pose_chunk,
    tool_constants,
)
from rmp.resource.kernels.soa import cross, mat_vec, mul, weighted_sum

G = np.array(GRAVITY_FLOOR_MM_S2)


def _base_from_canonical(robot, p: Vec3) -> np.ndarray:
    """A B' position relative to joint 1 (Vec3 of arrays) in the robot base frame, (n, 3)."""
    return np.stack(p, axis=-1) @ robot.arm.c0.T + robot.arm.p1


@pytest.mark.parametrize("with_tool", [False, True])
def test_kernel_fk_equals_the_chain_fk(robot, ee, with_tool):
    q = random_joint_values(robot, 2000, 60)
    tool = ee if with_tool else None
    tc = tool_constants(robot, tool)
    p = point_position(robot.arm, joint_trig_of_q(robot.arm, list(q.T)), tc.tcp_in_k7)
    expected = (tcp_pose(robot, ee, q) if with_tool else forward_kinematics(robot, q))[:, :3, 3]
    err = np.abs(_base_from_canonical(robot, p) - expected).max()
    print(f"kernel FK vs chain FK: max {err:.2e} mm")
    assert err <= 1e-9


def test_ik_kernel_trig_is_that_of_its_joint_values(robot, ee):
    q = random_joint_values(robot, 1000, 61, margin_rad=0.02)
    s, _ = status_turn(robot, q)
    tc = tool_constants(robot, ee)
    poses = tcp_pose(robot, ee, q)
    q_ik, ok, trig = ik_branch(tc, pose_chunk(poses, slice(0, len(q))), branch_signs(robot.arm, s))
    assert ok.all()
    again = joint_trig_of_q(robot.arm, q_ik)
    for got, want in zip(trig, again, strict=True):
        np.testing.assert_allclose(got.cos, want.cos, atol=1e-12)
        np.testing.assert_allclose(got.sin, want.sin, atol=1e-12)


def test_only_a_python_float_zero_is_a_structural_zero():
    assert is_structural_zero(0.0) and is_structural_zero(-0.0)
    assert not is_structural_zero(np.float64(0.0))  # a float subclass, but from an array
    assert not is_structural_zero(np.zeros(3)) and not is_structural_zero(1.0)
    x = np.array([np.inf, 1.0])
    # An array-derived zero is multiplied out (inf · 0 = nan), a structural zero is skipped.
    with np.errstate(invalid="ignore"):
        assert np.isnan(mul(np.float64(0.0), x)[0])
    assert mul(0.0, x) == 0.0


def test_zero_skipping_algebra_equals_numpy():
    rng = np.random.default_rng(62)
    m = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.3, 0.0, -2.5]])
    arrays = rng.normal(size=(3, 50))
    v = Vec3(arrays[0], 0.0, arrays[2])  # a structural zero in y
    dense = np.stack([arrays[0], np.zeros(50), arrays[2]])
    mv = mat_vec(m, v)
    assert is_structural_zero(mv.x)  # row 0 only picks the zero y: no array is made
    np.testing.assert_allclose(
        np.stack([np.broadcast_to(x, (50,)) for x in mv]), m @ dense, rtol=1e-15
    )
    c = const_vec3([0.0, 4.0, -1.5])
    got = np.stack([np.broadcast_to(x, (50,)) for x in cross(c, v)])
    np.testing.assert_allclose(got, np.cross(c, dense.T).T, atol=1e-15)
    assert weighted_sum((0.0, 2.0), (np.ones(3), 0.0)) == 0.0


def test_chunk_boundaries_do_not_change_results(robot, ee):
    n = CHUNK + 7
    q = random_joint_values(robot, n, 63, margin_rad=0.02)
    poses = tcp_pose(robot, ee, q)
    force = np.random.default_rng(64).normal(scale=300.0, size=(n, 3))
    full = evaluate_tcp_poses(robot, ee, poses, force, G, 2)
    tail = evaluate_tcp_poses(robot, ee, poses[CHUNK - 3 :], force[CHUNK - 3 :], G, 2)
    for name in ("q", "tau_Nmm", "dq", "dx_mm", "cost_mm"):
        np.testing.assert_array_equal(getattr(full, name)[CHUNK - 3 :], getattr(tail, name))


def test_chain_uses_the_published_eq6(robot, ee):
    q = random_joint_values(robot, 500, 65, margin_rad=0.02)
    s, _ = status_turn(robot, q)
    ev = evaluate_tcp_poses(robot, ee, tcp_pose(robot, ee, q), [-60.0, 180.0, 25.0], G, s)
    assert ev.ok.all()
    # The same Eq. 6 function: equal to the last bit, not only within a tolerance.
    np.testing.assert_array_equal(ev.dq, joint_deflection(robot.compliance, ev.tau_Nmm))
