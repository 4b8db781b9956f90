"""The whole-motion collision check (all moves sampled at once, one IK call) against the
move-by-move oracle (``tests/oracles/collisions.py``): the same samples, the same first hit.

On the planned motions of shipped jobs (clear), on the clamped plate's motion checked against
the clamp moved onto the path (what ``rmp verify`` does with a moved fixture), on a PTP from home
through a fixture in the air, and on a LIN whose IK fails on the way (sampled in joint space).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import JOBS
from oracles import collisions as oracle
from test_collisions import _clamp_at, _with_box

from rmp.job import load_job
from rmp.motion import build_motion
from rmp.motion import collisions as fast
from rmp.motion.collisions import motion_hit_args
from rmp.pipeline import run_planners
from rmp.resource import forward_kinematics
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap
from rmp.settings import PlanOptions, resolve_settings


def _planned(job):
    s = resolve_settings(job, PlanOptions(planner="grid"))
    space = RmpSpace.from_job(job)
    spec = GridSpec(s.dk, s.dalpha_step_deg, s.wrist_margin_deg, s.corner_speed_deg_s)
    cm = build_costmap(job, space, spec, grid_source=s.grid_source, status=s.status)
    return build_motion(job, space, cm, run_planners(job, cm, s).planned, s)


@pytest.fixture(scope="module")
def clamped_motion():
    job = load_job(JOBS / "clamped_plate" / "job.aml")
    return job, _planned(job)


def _agree(args):
    """Fast and oracle give the same samples and moves and the same first hit; the hit."""
    a, am = oracle.move_samples(*args)
    b, bm = fast.move_samples(*args)
    assert np.array_equal(am, bm)
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
    want, got = oracle.first_move_hit(*args), fast.first_move_hit(*args)
    assert got == want
    return got


@pytest.mark.parametrize("name", ["paper_square", "pocket_wall"])
def test_shipped_motion_is_clear_in_both(name):
    job = load_job(JOBS / name / "job.aml")
    assert _agree(motion_hit_args(job, _planned(job))) is None


def test_clamped_plate_clear_and_the_moved_clamp_hit(clamped_motion, tmp_path):
    job, motion = clamped_motion
    assert _agree(motion_hit_args(job, motion)) is None
    moved = load_job(_clamp_at(tmp_path, 50.0, 30.0))
    hit = _agree(motion_hit_args(moved, motion))
    assert hit is not None and hit.pair.endswith("vs fixture 'clamp_1'")


def test_a_box_above_the_path_is_hit_in_a_lin(clamped_motion):
    """A small box 120–150 mm above a path point in the middle (the tool's solids pass there);
    home is the approach point, so that no PTP passes the box."""
    job, motion = clamped_motion
    mid = len(motion.q) // 2
    top = np.eye(4)
    top[:3, 3] = (job.cell.T_world_base @ motion.T_base_tcp[mid])[:3, 3] + [0.0, 0.0, 150.0]
    args = list(motion_hit_args(_with_box(job, "bar", top, [30.0, 30.0, 30.0]), motion))
    args[2] = motion.q[0]
    hit = _agree(tuple(args))
    assert hit is not None and 0 < hit.move <= mid and hit.pair.endswith("fixture 'bar'")


def test_ptp_from_home_through_a_fixture(clamped_motion):
    job, motion = clamped_motion
    cell = job.cell
    T_home = cell.T_world_base @ forward_kinematics(cell.robot, cell.home_rad)
    top = np.eye(4)
    top[:3, 3] = T_home[:3, 3] + [0.0, 0.0, 60.0]
    hit = _agree(motion_hit_args(_with_box(job, "crane hook", top, [120.0, 120.0, 120.0]), motion))
    assert hit is not None and hit.move == 0 and hit.pair.endswith("fixture 'crane hook'")


def test_lin_with_unreachable_waypoints_is_sampled_in_joint_space(clamped_motion):
    """A LIN between two far targets whose straight line leaves the workspace."""
    job, motion = clamped_motion
    args = list(motion_hit_args(job, motion))
    T = np.array(args[4][:3], float)
    T[1, :3, 3] += [0.0, 0.0, 5000.0]  # a target 5 m up: the line to it is out of reach
    q = np.array(args[3][:3], float)
    q[1] = q[0] + 0.3
    args[3], args[4], args[5] = q, T, np.array(["PTP", "LIN", "LIN"])
    _agree(tuple(args))
    _, moves = fast.move_samples(*args)
    assert np.count_nonzero(moves == 1) > 1


def test_a_motion_without_lin(clamped_motion):
    job, motion = clamped_motion
    args = list(motion_hit_args(job, motion))
    args[5] = np.full(len(args[3]), "PTP")
    _agree(tuple(args))
