"""From a planned path to the robot motion: corner steps, wrist turns, arc offsets, LIN timing.

Each rule is checked against a direct computation: the step counts against a search for the
fewest steps that satisfy the 45° and 4 µm rules, the corner points against the geometry of the
vertex, the LIN speeds against a hand computation of the controller's timing model.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import JOBS, PAPER_JOB

from rmp import planning
from rmp.errors import InfeasibleTaskError
from rmp.job import load_job
from rmp.motion import (
    CORNER_CHORD_MM,
    CORNER_STEP_DEG,
    CUTTING,
    MotionKind,
    build_motion,
    centre_wrist_turns,
    corner_steps,
    lin_joint_speeds,
    orientation_change,
    rmp_states,
)
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap
from rmp.settings import PlanOptions, resolve_settings


def planned(job_path, planner="grid"):
    """A job planned on a 5 × 5 grid: job, space, cost map, planned path, motion."""
    job = load_job(job_path)
    space = RmpSpace.from_job(job)
    cm = build_costmap(job, space, GridSpec(dk=5.0, dalpha_step_deg=5.0))
    path = planning.plan(cm, planner=planner, objective="work", rate_deg_per_mm=2.0)
    settings = resolve_settings(job, PlanOptions(planner=planner, objective="work"))
    return job, space, cm, path, build_motion(job, space, cm, path, settings)


@pytest.fixture(scope="module")
def paper():
    return planned(PAPER_JOB)


@pytest.fixture(scope="module")
def hex_boss():  # a tool-radius offset of 4 mm: outside corners become arcs
    return planned(JOBS / "hex_boss" / "job.aml")


def fewest_steps(swept_deg, shift_deg, radius_mm):
    """Search: the fewest steps with orientation steps ≤ 45° and arc sagitta ≤ 4 µm."""
    for n in range(100_000):
        if n == 0:
            arc = radius_mm > 0 and shift_deg != 0
            if swept_deg == 0 and not arc:
                return 0
            continue
        sagitta = radius_mm * (1 - np.cos(np.radians(abs(shift_deg)) / (2 * n)))
        if abs(swept_deg) / n <= CORNER_STEP_DEG and sagitta <= CORNER_CHORD_MM * (1 + 1e-12):
            return n
    raise AssertionError("no step count found")


@pytest.mark.parametrize("swept", [0.0, 10.0, 45.0, 45.001, 90.0, -135.5, 179.0, 360.0])
def test_corner_steps_without_offset_follow_the_45_degree_rule(swept):
    n = corner_steps(swept, 90.0, 0.0)
    assert n == fewest_steps(swept, 90.0, 0.0) == int(np.ceil(abs(swept) / 45.0 - 1e-12))


@pytest.mark.parametrize(
    ("swept", "shift", "radius"),
    [(0.0, 60.0, 4.0), (0.0, 90.0, 10.0), (200.0, 30.0, 4.0), (-20.0, -120.0, 25.0), (0, 1, 1)],
)
def test_corner_steps_with_an_offset_keep_the_arc_within_4_microns(swept, shift, radius):
    assert corner_steps(swept, shift, radius) == fewest_steps(swept, shift, radius)


def test_rmp_states_insert_the_planned_turns_after_each_junction(paper):
    _, _, cm, path, _ = paper
    sweeps = (100.0, -30.0, 0.0)  # turns of 3, 1 and 0 steps in place of the planned ones
    corners = tuple(
        dataclasses.replace(c, swept_deg=w, to_deg=c.from_deg + w)
        for c, w in zip(path.corners, sweeps, strict=True)
    )
    st = rmp_states(cm, dataclasses.replace(path, corners=corners))
    assert len(st.k) == cm.n_k + 3 + 1 + 0
    on_path = st.kind == MotionKind.path
    np.testing.assert_array_equal(st.k[on_path], cm.k)
    np.testing.assert_array_equal(st.dalpha_deg[on_path], path.dalpha_deg)
    np.testing.assert_array_equal(st.arc_deg[on_path], 0.0)
    for c, n, shift in zip(corners, (3, 1, 0), cm.corner_shift_deg, strict=True):
        row = np.flatnonzero(on_path)[c.row]
        turn = slice(row + 1, row + 1 + n)
        assert (st.kind[turn] == MotionKind.corner).all() and st.kind[row + 1 + n] == "path"
        assert (st.k[turn] == cm.k[c.row]).all() and (st.edge[turn] == cm.edge[c.row]).all()
        t = np.arange(1, n + 1) / max(n, 1)
        np.testing.assert_allclose(st.arc_deg[turn], shift * t)  # the offset turns with ψ
        expected = c.from_deg + c.swept_deg * t
        wrapped = np.angle(np.exp(1j * np.radians(st.dalpha_deg[turn] - expected)))
        np.testing.assert_allclose(wrapped, 0.0, atol=1e-12)
        assert (np.abs(st.dalpha_deg[turn]) <= 180.0).all()


def test_outside_corners_are_arcs_of_the_path_and_turns_in_place_do_not_move(hex_boss):
    """The arcs round the outside corners are pieces of the tool-centre path: every corner turn
    is a turn in place (no shift between segments that meet tangentially)."""
    job, space, cm, _, motion = hex_boss
    np.testing.assert_allclose(cm.corner_shift_deg, 0.0, atol=1e-9)
    for row in cm.junction_rows:
        corner = (motion.kind == MotionKind.corner) & (motion.k == cm.k[row])
        vertex = space.product.frames(np.array([cm.k[row]]))[0, :3, 3]
        p = motion.T_base_tcp[corner, :3, 3]
        np.testing.assert_allclose(p, np.broadcast_to(vertex, p.shape), atol=1e-9)


def test_the_motion_is_the_states_at_eq7_with_approach_and_retract(paper):
    job, space, cm, path, motion = paper
    st = rmp_states(cm, path)
    cut = np.isin(motion.kind, CUTTING)
    assert motion.kind[0] == MotionKind.approach and motion.kind[-1] == MotionKind.retract
    np.testing.assert_allclose(motion.T_base_tcp[1:-1], space.transform(st.k, st.dalpha_deg))
    assert cut.sum() == len(st.k) and motion.kind[1] == MotionKind.plunge
    lift = motion.T_base_tcp[1, :3, 3] - motion.T_base_tcp[0, :3, 3]
    np.testing.assert_allclose(lift, job.cell.approach_mm * motion.T_base_tcp[1, :3, 2])


def test_wrist_turns_are_unwrapped_and_centred_in_their_range(robot):
    n = 200
    turn = np.radians(np.linspace(0.0, 300.0, n))  # most of a turn of A4 and of A6
    q = np.zeros((n, 6))
    q[:, 3] = np.angle(np.exp(1j * (turn + np.radians(100.0))))  # wrapped as IK returns it
    q[:, 5] = np.angle(np.exp(1j * (np.radians(170.0) - turn)))
    out = centre_wrist_turns(robot, q, np.arange(n, dtype=float), np.zeros(n, int))
    for axis in (3, 5):
        assert np.abs(np.diff(out[:, axis])).max() < np.radians(3.0)  # continuous
        np.testing.assert_allclose(np.cos(out[:, axis]), np.cos(q[:, axis]), atol=1e-12)
        np.testing.assert_allclose(np.sin(out[:, axis]), np.sin(q[:, axis]), atol=1e-12)
        mid = 0.5 * (robot.q_min[axis] + robot.q_max[axis])
        assert abs(0.5 * (out[:, axis].min() + out[:, axis].max()) - mid) <= np.pi
    np.testing.assert_array_equal(out[:, [0, 1, 2, 4]], q[:, [0, 1, 2, 4]])


def test_a_wrist_sweep_beyond_the_axis_range_is_infeasible(robot):
    n = 400
    q = np.zeros((n, 6))
    q[:, 5] = np.angle(np.exp(1j * np.radians(np.linspace(0.0, 720.0, n))))  # 2 turns > 700°
    with pytest.raises(InfeasibleTaskError, match="A6 would leave its range"):
        centre_wrist_turns(robot, q, np.arange(n, dtype=float), np.zeros(n, int))


def rotation(axis, angle_rad):
    """Rodrigues: the rotation by ``angle_rad`` about the unit ``axis`` (3, 3)."""
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle_rad) * K + (1 - np.cos(angle_rad)) * K @ K


def test_orientation_change_splits_a_swivel_and_a_turn_about_the_tool_axis():
    rng = np.random.default_rng(8)
    for _ in range(20):
        R0 = rotation(*_unit_and_angle(rng))
        u = np.cross(R0[:, 2], rng.normal(size=3))  # a swivel axis normal to the tool axis
        theta, psi = rng.uniform(0.01, 3.0), rng.uniform(-3.0, 3.0)
        R1 = rotation(u / np.linalg.norm(u), theta) @ R0 @ rotation(np.array([0, 0, 1.0]), psi)
        swivel, turn = orientation_change(R0[None], R1[None])
        assert swivel[0] == pytest.approx(theta, abs=1e-9)
        assert turn[0] == pytest.approx(abs(psi), abs=1e-9)


def _unit_and_angle(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v), rng.uniform(0, np.pi)


def test_lin_joint_speeds_by_hand():
    T0 = np.tile(np.eye(4), (4, 1, 1))
    T1 = T0.copy()
    T1[0, :3, 3] = [100.0, 0.0, 0.0]  # 100 mm at 50 mm/s: 2 s ...
    T1[0, :3, :3] = rotation(np.array([0, 0, 1.0]), np.radians(30.0))  # ... 30° at 10°/s: 3 s
    T1[1, :3, :3] = rotation(np.array([1.0, 0, 0]), np.radians(20.0))  # swivel 20° at 5°/s: 4 s
    dq = np.array(
        [
            [0.3, -0.6, 0.0, 0.0, 0.0, 0.9],
            [0.0, 0.0, 0.0, 0.4, -0.2, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 1e-3],  # no TCP motion, a joint moves: infinitely fast
            [0.0] * 6,  # no motion at all: at rest
        ]
    )
    speeds = lin_joint_speeds(T0, T1, dq, vel_mm_s=50.0, ori1_deg_s=5.0, ori2_deg_s=10.0)
    np.testing.assert_allclose(speeds[0], np.abs(dq[0]) / 3.0)
    np.testing.assert_allclose(speeds[1], np.abs(dq[1]) / 4.0)
    assert speeds[2, 5] == np.inf and (speeds[2, :5] == 0).all()
    np.testing.assert_array_equal(speeds[3], 0.0)
