"""The process force follows the feed, the deviation split by cause, and what the controller
compensates: checked with independent computations (Jacobian transpose, per-cause chains)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from rmp import planning
from rmp.errors import InputError
from rmp.job import load_job
from rmp.motion import CUTTING, MotionKind, build_motion, is_kind, path_loads
from rmp.output import path_csv_text
from rmp.process import feed_frame
from rmp.resource import (
    deviation_by_cause,
    ik_for_status,
    jacobian,
    joint_deflection,
    joint_torques,
    tcp_deviation,
)
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap, feed_frames
from rmp.settings import PlanOptions, resolve_settings

ROOT = Path(__file__).resolve().parents[1]


def _planned(name: str, grid: GridSpec):
    job = load_job(ROOT / "jobs" / name / "job.aml")
    space = RmpSpace.from_job(job)
    costmap = build_costmap(job, space, grid)
    planned = planning.plan(costmap, planner="grid", objective="work", rate_deg_per_mm=2.0)
    settings = resolve_settings(job, PlanOptions(planner="grid"))
    motion = build_motion(job, space, costmap, planned, settings)
    return dict(job=job, space=space, costmap=costmap, planned=planned, motion=motion)


@pytest.fixture(scope="module")
def square():
    return _planned("paper_square", GridSpec(dk=5.0, dalpha_step_deg=3.0))


@pytest.fixture(scope="module")
def hexagon():
    return _planned("hex_boss", GridSpec(dk=5.0, dalpha_step_deg=3.0))


def test_feed_frame_keeps_the_tool_axis_and_the_feed_plane():
    rng = np.random.default_rng(3)
    feed, axis = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    R = feed_frame(feed, axis)
    assert np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(R), 1.0)
    z = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    assert np.allclose(R[:, :, 2], z)
    # x lies in the plane of the feed and the tool axis, on the feed's side
    assert np.allclose(np.einsum("ij,ij->i", np.cross(feed, z), R[:, :, 0]), 0.0, atol=1e-12)
    assert np.all(np.einsum("ij,ij->i", feed, R[:, :, 0]) > 0)


def test_world_force_at_fixed_k_is_the_same_for_every_tool_rotation(square):
    space, job = square["space"], square["job"]
    k = np.array([10.0, 150.0, 399.0])
    dalpha = np.linspace(-180.0, 180.0, 37)
    T = space.grid_transform(k, dalpha)  # (3, 37, 4, 4)
    F = feed_frames(space, k[:, None], T) @ job.process.force_vector_N  # (3, 37, 3)
    assert np.ptp(F, axis=1).max() < 1e-9
    # ... and it is the path frame T_W^p(k) of Algorithm 1 applied to the process-frame force
    R_path = space.product.frames(k)[:, :3, :3]
    assert np.allclose(F[:, 0], R_path @ job.process.force_vector_N, atol=1e-9)
    # the commanded TCP frames do turn with δα
    assert np.ptp(T[0, :, 0, 0]) > 1.0


def test_force_turns_with_the_feed_across_the_corners(square):
    job, motion = square["job"], square["motion"]
    loads = path_loads(job, motion)
    on_path = motion.kind == MotionKind.path
    dirs = job.product.directions
    for e in range(job.product.n_edges):
        f = loads.force_N[on_path & (motion.edge == e)]
        assert np.ptp(f, axis=0).max() < 1e-9  # one force per straight edge
        # the component along the feed is the process-frame x component (the feed resistance)
        assert np.allclose(f @ dirs[e], job.process.force_vector_N[0], atol=1e-9)
    f0 = loads.force_N[on_path & (motion.edge == 0)][0]
    f1 = loads.force_N[on_path & (motion.edge == 1)][0]
    turn = np.degrees(np.arccos(np.clip(dirs[0] @ dirs[1], -1, 1)))
    got = np.degrees(np.arccos(np.clip(f0[:2] @ f1[:2] / np.linalg.norm(f0[:2]) ** 2, -1, 1)))
    assert got == pytest.approx(turn, abs=1e-6)  # 90° on the square
    assert np.allclose(loads.force_N[~is_kind(motion.kind, CUTTING)], 0.0)


def test_feed_on_an_arc_follows_the_tangent_of_the_arc(hexagon):
    """Round an outside corner the tool centre is on an arc of the tool-centre path: the feed
    turns with it, a full turn round the closed contour, and never strays from the direction of
    motion by more than half an arc step (the chords of 4 mm arcs within 0.01 mm: 8.1 deg)."""
    motion = hexagon["motion"]
    path = np.flatnonzero(motion.kind == MotionKind.path)
    p = motion.T_base_tcp[path, :3, 3]
    x = motion.R_base_feed[path, :, 0]
    z = motion.R_base_feed[path, :, 2]
    chord = np.diff(p, axis=0)
    moving = np.linalg.norm(chord, axis=1) > 1e-9
    chord = chord[moving] / np.linalg.norm(chord[moving], axis=1, keepdims=True)
    for xs in (x[:-1][moving], x[1:][moving]):
        off = np.degrees(np.arccos(np.clip(np.sum(chord * xs, axis=1), -1, 1)))
        assert off.max() <= 0.5 * np.degrees(2 * np.arccos(1 - 0.01 / 4.0)) + 1e-6
    turn = np.arctan2(np.sum(np.cross(x[:-1], x[1:]) * z[1:], axis=1), np.sum(x[:-1] * x[1:], 1))
    assert abs(np.degrees(turn.sum())) == pytest.approx(360.0, abs=1e-6)


def test_path_csv_torques_are_gravity_plus_jacobian_transpose_force(square):
    job, motion = square["job"], square["motion"]
    cell = job.cell
    robot, ee = cell.robot, cell.end_effector
    loads = path_loads(job, motion)
    cut = is_kind(motion.kind, CUTTING)
    text = path_csv_text(
        k=motion.k[cut], dalpha_deg=motion.dalpha_deg[cut], T_base_tcp=motion.T_base_tcp[cut],
        q=motion.q[cut], status=np.zeros(cut.sum(), int), turn=np.zeros(cut.sum(), int),
        tau_Nmm=loads.tau_Nmm[cut], dq_rad=loads.dq_rad[cut], dx_mm=loads.dx_mm[cut],
    )  # fmt: skip
    lines = text.splitlines()
    head = lines[0].split(",")
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    tau_csv = rows[:, [head.index(f"tau{i}_Nm") for i in range(1, 7)]]
    # independent: weights alone, plus Jᵀ·F with F = T_W^p(k) · F_proc (the feed frame)
    q = motion.q[cut]
    on_edge = motion.edge[cut]
    F = job.product.rotations[on_edge] @ job.process.force_vector_N
    J = jacobian(robot, q, np.asarray(ee.T_flange_tcp)[:3, 3])
    tau = joint_torques(robot, ee, q, cell.gravity_base_mm_s2, np.zeros(3))
    tau = tau + np.einsum("nji,nj->ni", J[:, :3, :], F)
    path_rows = motion.kind[cut] != MotionKind.corner  # the square turns in place: same feed
    assert np.abs(tau_csv - tau / 1000.0)[path_rows].max() < 1e-3  # 4 decimals in N·m
    assert np.abs(tau_csv - tau / 1000.0).max() < 1e-3


def test_deviation_split_by_cause_is_each_load_alone(square):
    job, motion = square["job"], square["motion"]
    cell = job.cell
    robot, ee, g = cell.robot, cell.end_effector, cell.gravity_base_mm_s2
    loads = path_loads(job, motion)
    q = motion.q

    def alone(gravity, force):
        dq = joint_deflection(robot.compliance, joint_torques(robot, ee, q, gravity, force))
        return tcp_deviation(robot, ee, q, dq)

    assert np.allclose(loads.dx_gravity_mm, alone(g, np.zeros(3)), atol=1e-12)
    assert np.allclose(loads.dx_process_mm, alone(np.zeros(3), loads.force_N), atol=1e-12)
    assert np.allclose(loads.dx_both_mm, alone(g, loads.force_N), atol=1e-12)
    assert np.allclose(loads.dx_mm, loads.dx_both_mm)  # the shipped cell compensates nothing
    # the sag is gravity's: it dominates the process force's share on every cutting point
    cut = is_kind(motion.kind, CUTTING)
    grav = np.linalg.norm(loads.dx_gravity_mm[cut], axis=1)
    proc = np.linalg.norm(loads.dx_process_mm[cut], axis=1)
    assert np.all(grav > 3 * proc)


def test_a_gravity_compensating_controller_leaves_only_the_rest(square):
    job = square["job"]
    cell = dataclasses.replace(job.cell, deflection_compensation="gravity")
    comp_job = dataclasses.replace(job, cell=cell)
    space = RmpSpace.from_job(comp_job)
    cm = build_costmap(comp_job, space, GridSpec(dk=50.0, dalpha_step_deg=30.0))
    T = space.grid_transform(cm.k, cm.dalpha_deg)
    R_feed = feed_frames(space, cm.k[:, None], T)
    T, R_feed = T.reshape(-1, 4, 4), R_feed.reshape(-1, 3, 3)
    q, ok = ik_for_status(cell.robot, T @ np.linalg.inv(cell.end_effector.T_flange_tcp), cm.status)
    split = deviation_by_cause(
        cell.robot, cell.end_effector, np.where(ok[:, None], q, 0.0), cell.gravity_base_mm_s2,
        R_feed @ job.process.force_vector_N,
    )  # fmt: skip
    expect = np.linalg.norm(split.both_mm - split.gravity_mm, axis=1)
    got = cm.cost_mm.reshape(-1)
    assert np.allclose(got[ok], expect[ok], atol=1e-9)
    full = np.linalg.norm(split.both_mm, axis=1)
    assert np.all(got[ok] < full[ok])


def test_bad_controller_compensation_is_bad_input(tmp_path):
    import shutil

    cells = tmp_path / "cells"
    shutil.copytree(ROOT / "cells", cells)
    cell = cells / "kr270_milling" / "cell.aml"
    cell.write_text(cell.read_text().replace("<Value>none</Value>", "<Value>some</Value>"))
    with pytest.raises(InputError) as err:
        load_job(ROOT / "jobs/paper_square/job.aml", cells_dir=cells)
    assert "DeflectionCompensation 'some'" in err.value.message
    cell.write_text(cell.read_text().replace("<Value>some</Value>", "<Value>gravity</Value>"))
    job = load_job(ROOT / "jobs/paper_square/job.aml", cells_dir=cells)
    assert job.cell.controller_gravity
