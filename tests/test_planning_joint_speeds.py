"""Axis speed limits inside planning: the cost map's ``joint_speed`` layer.

The layer marks a state invalid when the LIN of a same-column row step into or out of it, at the
programmed feed, overruns an axis speed limit. It is checked against the LIN timing model applied
directly to the joint solutions (wrist axes unwrapped along each column), and end to end on a
robot with a slow A4: the plan the map without the layer gives is refused after planning (exit
3 in the old pipeline), the map with it plans around the fast band and the program verifies.
"""

from __future__ import annotations

import dataclasses
import re
import shutil

import numpy as np
import pytest
from conftest import CELLS, JOBS, run_rmp

from rmp.errors import InfeasibleTaskError
from rmp.job.loader import load_job
from rmp.motion import build_motion, lin_joint_speeds
from rmp.pipeline import run_planners
from rmp.resource import evaluate_tcp_poses, unwrap_joints
from rmp.rmpspace import RmpSpace, build
from rmp.rmpspace.build import GridSpec, build_costmap
from rmp.settings import Planner, PlanOptions, resolve_settings

JOB = "inclined_pocket"
#: A4 speed limit of the slow-wrist robot, deg/s: about a quarter of the same-column steps of
#: the inclined pocket at its feed turn A4 faster (median 0.34, 90th percentile 0.58 deg/s).
SLOW_A4_DEG_S = 0.45
#: Corner turns slow enough for that robot (the job's CornerSpeed, deg/s).
SLOW_CORNER_DEG_S = 0.1


def _slow_a4(job):
    """The job on a robot whose A4 turns at most ``SLOW_A4_DEG_S``."""
    qdot = np.array(job.cell.robot.qdot_max, float)
    qdot[3] = np.deg2rad(SLOW_A4_DEG_S)
    robot = dataclasses.replace(job.cell.robot, qdot_max=qdot)
    return dataclasses.replace(job, cell=dataclasses.replace(job.cell, robot=robot))


def _expected_layer(job, space, cm, ori_deg_s):
    """The layer from first principles: each column's joint path unwrapped, timed as LINs."""
    T = space.grid_transform(cm.k, cm.dalpha_deg)  # (n_k, n_a, 4, 4)
    zero = np.zeros((cm.n_k, 3))
    cell = job.cell
    fast = np.zeros((cm.n_k - 1, cm.n_alpha), bool)
    for j in range(cm.n_alpha):
        ev = evaluate_tcp_poses(
            cell.robot, cell.end_effector, T[:, j], zero, cell.gravity_base_mm_s2, cm.status
        )
        q = unwrap_joints(ev.q)
        speed = lin_joint_speeds(
            T[:-1, j], T[1:, j], np.diff(q, axis=0), job.process.feed_mm_min / 60.0,
            ori_deg_s, ori_deg_s,
        )  # fmt: skip
        ok = ev.ok[:-1] & ev.ok[1:]
        fast[:, j] = ok & np.any(speed > cell.robot.qdot_max, axis=-1)
    fast[cm.junction_rows] = False  # corner turns, not row steps
    bad = np.zeros((cm.n_k, cm.n_alpha), bool)
    bad[1:] |= fast
    bad[:-1] |= fast
    return cm.layers["reachable"] & ~bad


@pytest.mark.parametrize(
    "slow, block_states",
    [(False, build.BLOCK_STATES), (True, build.BLOCK_STATES), (True, 100)],
    ids=["kr270", "slow_a4", "slow_a4_row_blocks"],
)
def test_speed_layer_is_the_lin_timing_of_each_row_step(slow, block_states, monkeypatch):
    # 100 states per block: every row its own block, each step across a block boundary
    monkeypatch.setattr(build, "BLOCK_STATES", block_states)
    job = load_job(JOBS / JOB / "job.aml")
    job = _slow_a4(job) if slow else job
    space = RmpSpace.from_job(job)
    grid = GridSpec(dk=5.0, dalpha_step_deg=5.0, corner_speed_deg_s=30.0)
    cm = build_costmap(job, space, grid)
    layer = cm.layers["joint_speed"]
    np.testing.assert_array_equal(layer, _expected_layer(job, space, cm, 30.0))
    np.testing.assert_array_equal(cm.valid, cm.layers["joint_limits"] & cm.layers["wrist"] & layer)
    within = cm.layers["joint_limits"] & cm.layers["wrist"]
    removed = np.count_nonzero(within & ~layer)
    if slow:  # a band of the map, not all of it
        assert 0 < removed < np.count_nonzero(within)
    else:  # the KR 270 at the shipped feed: no row step near its limits
        assert removed == 0


def test_a_slow_wrist_band_is_planned_around():
    job = _slow_a4(load_job(JOBS / JOB / "job.aml"))
    settings = resolve_settings(job, PlanOptions(planner=Planner.grid.value))
    settings = dataclasses.replace(settings, corner_speed_deg_s=SLOW_CORNER_DEG_S)
    space = RmpSpace.from_job(job)
    grid = GridSpec(settings.dk, settings.dalpha_step_deg, settings.wrist_margin_deg,
                    settings.corner_speed_deg_s)  # fmt: skip
    cm = build_costmap(job, space, grid, status=settings.status)
    # without the layer (the old map) the stiffest plan turns A4 too fast: refused after planning
    old = dataclasses.replace(cm, valid=cm.layers["joint_limits"] & cm.layers["wrist"])
    with pytest.raises(InfeasibleTaskError, match=r"turns A4 at .* above its"):
        build_motion(job, space, old, run_planners(job, old, settings).planned, settings)
    plans = run_planners(job, cm, settings)
    motion = build_motion(job, space, cm, plans.planned, settings)
    assert len(motion.q) > 0 and plans.planned.valid


def _slow_wrist_job(tmp_path):
    """A copy of the inclined pocket job and the cells with a slow A4 and slow corner turns."""
    shutil.copytree(JOBS / JOB, tmp_path / "job")
    shutil.copytree(CELLS, tmp_path / "cells")
    robot = tmp_path / "cells" / "robots" / "kuka_kr270_r2700_ultra.toml"
    text, n = re.subn(
        r"max_speed_deg_s = \[([^,]+), ([^,]+), ([^,]+), ([^,]+),",
        rf"max_speed_deg_s = [\1, \2, \3, {SLOW_A4_DEG_S},",
        robot.read_text(encoding="utf-8"),
    )
    assert n == 1
    robot.write_text(text, encoding="utf-8")
    job = tmp_path / "job" / "job.aml"
    corner = (
        '<Attribute Name="CornerSpeed" Unit="deg/s" AttributeDataType="xs:double">'
        f"<Value>{SLOW_CORNER_DEG_S}</Value></Attribute>"
    )
    text = job.read_text(encoding="utf-8")
    assert '<Attribute Name="PlanningSettings">' in text
    text = text.replace(
        '<Attribute Name="PlanningSettings">', '<Attribute Name="PlanningSettings">' + corner
    )
    job.write_text(text, encoding="utf-8")
    return job


@pytest.mark.ompl
def test_slow_wrist_job_plans_and_verifies(tmp_path):
    job = _slow_wrist_job(tmp_path)
    assert np.isclose(np.degrees(load_job(job).cell.robot.qdot_max[3]), SLOW_A4_DEG_S)
    out = tmp_path / "out"
    res = run_rmp("plan", job, "--out", out, "--quiet", "--no-plots")
    assert res.returncode == 0, res.stderr
    src = out / "inclined_pocket.src"
    res = run_rmp("verify", src, "--job", job)
    assert res.returncode == 0, res.stdout + res.stderr
