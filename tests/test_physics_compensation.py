"""Offline deflection compensation: pre-deflected targets whose loaded TCP is the nominal path,
checked by solving the programmed poses again as the controller would, and by ``rmp verify``."""

from __future__ import annotations

import csv
import dataclasses
import functools
import json
import re

import numpy as np
import pytest
from conftest import JOBS, SHIPPED_JOBS, run_rmp

from rmp import planning
from rmp.errors import InfeasibleTaskError
from rmp.job import load_job
from rmp.motion import CUTTING, build_motion, is_kind
from rmp.motion import compensation as mc
from rmp.motion.loads import process_forces
from rmp.pipeline import Plans, write_outputs
from rmp.pipeline_passes import join_motions, pass_job
from rmp.resource import compensate, ik_for_status, loaded_tcp_pose, pose_error
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap
from rmp.settings import PlanOptions, resolve_settings
from rmp.verify import verify_program


@functools.cache
def _plan(name: str):
    """Plan every depth pass of a shipped job on a coarse grid; the first pass's map and plans."""
    job = load_job(JOBS / name / "job.aml")
    settings = resolve_settings(job, PlanOptions(planner="grid", compensate=True))
    common = dict(objective="work", rate_deg_per_mm=2.0)
    motions, first = [], None
    for i in range(job.process.n_passes):
        job_i = pass_job(job, i)
        space = RmpSpace.from_job(job_i)
        l_units = job.settings["l"]
        costmap = build_costmap(job_i, space, GridSpec(dk=l_units / 20, dalpha_step_deg=3.0))
        planned = planning.plan(costmap, planner="grid", **common)
        baseline = planning.plan(costmap, planner="none", **common)
        motions.append(build_motion(job_i, space, costmap, planned, settings))
        first = first or (space, costmap, planned, baseline)
    space, costmap, planned, baseline = first
    motion = join_motions(motions)
    return dict(
        job=job, space=space, costmap=costmap, settings=settings, motion=motion,
        plans=Plans(planned, planned, baseline),
        compensated=mc.compensate_motion(job, motion, settings),
    )  # fmt: skip


@pytest.fixture(scope="module", params=SHIPPED_JOBS)
def shipped(request):
    return _plan(request.param)


@pytest.fixture(scope="module")
def square():
    return _plan("paper_square")


def test_loaded_tcp_of_the_programmed_poses_lands_on_the_nominal_path(shipped):
    job, motion, comp = shipped["job"], shipped["motion"], shipped["compensated"]
    cell = job.cell
    robot, ee = cell.robot, cell.end_effector
    # as the controller does it: plain inverse kinematics of the programmed poses
    T_prog = comp.motion.T_base_tcp
    q, ok = ik_for_status(robot, T_prog @ np.linalg.inv(ee.T_flange_tcp), shipped["costmap"].status)
    assert np.all(ok)
    q = np.asarray(q)
    q[:, 3::2] = comp.motion.q[:, 3::2]  # A4/A6 as unwrapped along the motion (same angles)
    T_loaded = loaded_tcp_pose(robot, ee, q, cell.gravity_base_mm_s2, process_forces(job, motion))
    dp, w = pose_error(comp.T_nominal, T_loaded)
    cut = is_kind(motion.kind, CUTTING)
    assert np.linalg.norm(dp, axis=1)[cut].max() <= 0.01
    assert np.linalg.norm(dp, axis=1).max() <= 1e-3  # 1 µm at every point
    assert np.degrees(np.linalg.norm(w, axis=1)).max() <= 1e-3
    # the uncompensated program misses by the deflection the targets now anticipate
    miss = np.linalg.norm(T_prog[:, :3, 3] - comp.T_nominal[:, :3, 3], axis=1)
    assert miss[cut].min() > 0.5
    assert np.array_equal(comp.motion.kind, motion.kind)


def test_a_stiff_plan_is_less_sensitive_to_force_error_than_the_baseline(square):
    job, space, cm, plans = square["job"], square["space"], square["costmap"], square["plans"]
    plan = mc.force_error_residual(job, space, cm, plans.planned)
    base = mc.force_error_residual(job, space, cm, plans.baseline)
    exact = mc.force_error_residual(job, space, cm, plans.planned, scale=1.0)
    assert exact["max_mm"] <= 1e-3  # with the modelled force the residual vanishes
    assert 0.0 < plan["mean_mm"] < base["mean_mm"]
    assert plan["max_mm"] < base["max_mm"]


def test_a_point_that_cannot_be_compensated_is_infeasible(square, monkeypatch):
    real = mc.compensate
    monkeypatch.setattr(mc, "compensate", lambda *a, **kw: real(*a, max_iter=0, **kw))
    with pytest.raises(InfeasibleTaskError) as err:
        mc.compensate_motion(square["job"], square["motion"], square["settings"])
    assert re.search(r"cannot compensate the deflection at the \w+ point", err.value.message)


def test_verify_accepts_a_compensated_program_and_rejects_a_perturbed_one(square, tmp_path):
    out = tmp_path / "ps"
    kwargs = {k: square[k] for k in ("job", "settings", "costmap", "plans", "motion", "space")}
    summary = write_outputs(out_dir=out, costmap_seconds=0.1, compensated=square["compensated"],
                            **kwargs)  # fmt: skip
    src, dat = out / "paper_square.src", out / "paper_square.dat"
    report = verify_program(src, square["job"])
    assert report.ok, "\n".join(report.lines())
    assert report.check("path position").worst <= 0.01
    comp = summary["compensation"]
    assert comp["after"]["max_mm"] <= 0.01 < comp["before"]["max_mm"]
    # one target moved by 0.05 mm: its loaded TCP leaves the path
    text = dat.read_text()
    m = re.search(r"(DECL E6POS XP40=\{X )(-?\d+\.\d+)", text)
    dat.write_text(text[: m.start(2)] + f"{float(m.group(2)) + 0.05:.4f}" + text[m.end(2) :])
    bad = verify_program(src, square["job"])
    assert not bad.check("path position").ok
    # path.csv: nominal pose, the programmed one beside it, and the residual
    with (out / "path.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    res = np.array([float(r["residual_mm"]) for r in rows])
    dz = np.array([float(r["z_cmd_mm"]) - float(r["z_mm"]) for r in rows])
    assert res.max() <= 0.01 and np.abs(dz).min() > 0.5


def test_an_uncompensated_program_claiming_compensation_fails_verify(square, tmp_path):
    out = tmp_path / "plain"
    kwargs = {k: square[k] for k in ("job", "settings", "costmap", "plans", "motion")}
    write_outputs(out_dir=out, costmap_seconds=0.1, **kwargs)
    src = out / "paper_square.src"
    assert verify_program(src, square["job"]).ok
    text = src.read_text()
    src.write_text(text.replace(";ENDFOLD", "; deflection compensation: offline, targets "
                                "pre-deflected\r\n;ENDFOLD", 1))  # fmt: skip
    report = verify_program(src, square["job"])
    assert not report.check("path position").ok  # its loaded TCP sags by about 1 mm


def test_the_job_setting_and_the_option(square):
    job = square["job"]
    settings = dict(job.settings, compensate=True)
    on = dataclasses.replace(job, settings=settings)
    assert resolve_settings(on, PlanOptions()).compensate
    assert not resolve_settings(on, PlanOptions(compensate=False)).compensate
    assert not resolve_settings(job, PlanOptions()).compensate


def test_plan_compensate_end_to_end(tmp_path):
    out = tmp_path / "ps"
    res = run_rmp("plan", JOBS / "paper_square/job.aml", "--compensate", "--planner", "grid",
                  "--out", out, "--quiet")  # fmt: skip
    assert res.returncode == 0, res.stderr
    doc = json.loads((out / "summary.json").read_text())
    comp = doc["compensation"]
    assert comp["after"]["max_mm"] <= 0.01 and comp["iterations"] >= 1
    plus20 = comp["residual_force_plus20_mm"]
    assert plus20["plan"]["mean_mm"] < plus20["baseline"]["mean_mm"]
    dev = doc["deviation"]
    assert dev["gravity"]["mean_mm"] > dev["process"]["mean_mm"] > 0
    assert "deflection compensation: offline" in (out / "paper_square.src").read_text()
    assert (out / "deviation.png").stat().st_size > 0
    check = run_rmp("verify", out / "paper_square.src", "--job", JOBS / "paper_square/job.aml")
    assert check.returncode == 0, check.stdout


def test_every_shipped_compensated_program_verifies(shipped, tmp_path):
    kwargs = {k: shipped[k] for k in ("job", "costmap", "plans", "motion", "space")}
    settings = dataclasses.replace(shipped["settings"], plots=False)
    out = tmp_path / "out"
    write_outputs(out_dir=out, costmap_seconds=0.1, settings=settings,
                  compensated=shipped["compensated"], **kwargs)  # fmt: skip
    src = next(out.glob("*.src"))
    report = verify_program(src, shipped["job"])
    assert report.ok, "\n".join(report.lines())
    assert report.check("path position").worst <= 0.01


def test_with_a_gravity_compensating_controller_only_the_rest_is_pre_deflected(square):
    job = square["job"]
    cell = dataclasses.replace(job.cell, deflection_compensation="gravity")
    gjob = dataclasses.replace(job, cell=cell)
    motion = square["motion"]
    comp = mc.compensate_motion(gjob, motion, square["settings"])
    robot, ee, g = cell.robot, cell.end_effector, cell.gravity_base_mm_s2
    # the controller: the joints whose TCP under the weights is the programmed pose ...
    ctrl = compensate(robot, ee, comp.motion.T_base_tcp, motion.q, g, np.zeros(3))
    assert ctrl.converged.all()
    # ... loaded with weights and process force put the TCP on the nominal path
    T = loaded_tcp_pose(robot, ee, ctrl.q, g, process_forces(job, motion))
    dp, w = pose_error(comp.T_nominal, T)
    assert np.linalg.norm(dp, axis=1).max() <= 1e-3
    # what is left to pre-deflect is the process force's share: far less than the gravity sag
    shift = np.linalg.norm(comp.motion.T_base_tcp[:, :3, 3] - comp.T_nominal[:, :3, 3], axis=1)
    full = square["compensated"]
    full_shift = np.linalg.norm(full.motion.T_base_tcp[:, :3, 3] - full.T_nominal[:, :3, 3], axis=1)
    cut = is_kind(motion.kind, CUTTING)
    assert shift[cut].max() < 0.5 * full_shift[cut].min()
    assert shift[~cut].max() < 1e-3  # no process force outside the material: nothing left
