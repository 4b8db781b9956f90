"""Invariants of every program rmp writes: it passes ``rmp verify``, and runs are reproducible.

* Every shipped job planned with the non-optimised baseline (``--planner none``) either is
  refused as infeasible (exit 3, one error line, nothing written) or gives a program that
  verifies.
* Every shipped job planned twice with the default planner and seed, in separate processes,
  gives identical bytes (.src, .dat, costmap.csv, path.csv), and the program verifies.
* Random valid variations of the shipped jobs (placement, process parameters, free-rotation
  range, grid steps) planned with the grid optimum: each plan is infeasible (InfeasibleTaskError,
  nothing written) or its program passes every check of ``verify_program``.
"""

from __future__ import annotations

import json
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from conftest import JOBS, KIND_JOBS, REPO, SHIPPED_JOBS, run_rmp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

from rmp.errors import InfeasibleTaskError
from rmp.job import load_job
from rmp.pipeline import plan_job
from rmp.settings import PlanOptions
from rmp.verify import verify_program

COMPARED = ("costmap.csv", "path.csv")


def _one_error_line(proc) -> str:
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    return lines[0]


def _verify_cli(run, out: Path, job: str) -> None:
    """``rmp verify`` (run by ``cli`` or ``run_rmp``) passes the program planned into ``out``."""
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    proc = run("verify", out / f"{summary['program']}.src", "--job", JOBS / job / "job.aml")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "✗" not in proc.stdout and "FAIL" not in proc.stdout, proc.stdout


@pytest.mark.parametrize(
    "job",
    SHIPPED_JOBS,
)
def test_baseline_planner_is_refused_as_infeasible_or_its_program_verifies(cli, job, tmp_path):
    out = tmp_path / "out"
    proc = cli(
        "plan", JOBS / job / "job.aml", "--out", out, "--planner", "none", "--quiet", "--no-plots"
    )
    if proc.returncode == 3:
        line = _one_error_line(proc)
        assert str(JOBS / job / "job.aml") in line
        assert not out.exists() or not any(out.iterdir())
        return
    assert proc.returncode == 0, proc.stderr
    _verify_cli(cli, out, job)


def _plan_cli(job: str, out: Path):
    return run_rmp("plan", JOBS / job / "job.aml", "--out", out, "--quiet", "--no-plots")


@pytest.mark.parametrize("job", KIND_JOBS)
def test_two_runs_in_separate_processes_give_identical_bytes_and_verify(cli, job, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    with ThreadPoolExecutor(max_workers=2) as pool:
        pa, pb = pool.map(lambda o: _plan_cli(job, o), (a, b))
    assert pa.returncode == 0 and pb.returncode == 0, pa.stderr + pb.stderr
    summary = json.loads((a / "summary.json").read_text(encoding="utf-8"))
    names = [f"{summary['program']}.src", f"{summary['program']}.dat", *COMPARED]
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), f"{job}: {name} differs"
    assert sorted(p.name for p in a.iterdir()) == sorted(p.name for p in b.iterdir())
    _verify_cli(cli, a, job)


# --------------------------------------------------------------------------------------------
# random valid variations of the shipped jobs, planned in-process with the grid optimum


def _attr_value(el, *names: str):
    """The ``Value`` element of the nested ``Attribute`` named ``names`` below ``el``."""
    for name in names:
        el = next(a for a in el if isinstance(a.tag, str) and a.get("Name") == name)
    return next(v for v in el if isinstance(v.tag, str) and etree.QName(v).localname == "Value")


def _element(root, name: str):
    return next(
        e
        for e in root.iter()
        if isinstance(e.tag, str)
        and etree.QName(e).localname == "InternalElement"
        and e.get("Name") == name
    )


def _set_setting(job_ie, name: str, text: str, unit: str | None) -> None:
    ns = etree.QName(job_ie).namespace
    q = (lambda t: f"{{{ns}}}{t}") if ns else (lambda t: t)
    block = next(
        a for a in job_ie if isinstance(a.tag, str) and a.get("Name") == "PlanningSettings"
    )
    for a in block:
        if isinstance(a.tag, str) and a.get("Name") == name:
            block.remove(a)
    a = etree.SubElement(block, q("Attribute"), Name=name)
    if unit is not None:
        a.set("Unit", unit)
    etree.SubElement(a, q("Value")).text = text


@st.composite
def job_variation(draw):
    return {
        "job": draw(st.sampled_from(SHIPPED_JOBS)),
        "dx": draw(st.floats(-150, 150)),
        "dy": draw(st.floats(-150, 150)),
        "rz": draw(st.sampled_from([0.0, 90.0, -90.0, 180.0])) + draw(st.floats(-20, 20)),
        "feed_scale": draw(st.floats(0.5, 2.0)),
        # a_p below the shipped slots' depth leaves material beyond the strip: a gouge (exit 2)
        "depth_scale": draw(st.floats(1.0, 2.0)),
        "a_min": -10.0 * draw(st.integers(3, 18)),
        "a_max": 10.0 * draw(st.integers(3, 18)),
        "dk": draw(st.sampled_from(["5", "10", "20"])),
        "dalpha": draw(st.sampled_from(["5", "10"])),
    }


def _write_variation(v: dict, folder: Path) -> Path:
    """The shipped job ``v["job"]`` in ``folder`` with the variation applied; returns job.aml."""
    shutil.copytree(JOBS / v["job"], folder)
    tree = etree.parse(str(folder / "job.aml"))
    root = tree.getroot()
    work = _element(root, "Workpiece")
    for key, delta in (("x", v["dx"]), ("y", v["dy"]), ("rz", v["rz"])):
        value = _attr_value(work, "Frame", key)
        value.text = repr(float(value.text) + delta)
    job_ie = next(e for e in root.iter() if isinstance(e.tag, str) and e.get("ID") == "job")
    _set_setting(job_ie, "dk", v["dk"], None)
    _set_setting(job_ie, "DalphaStep", v["dalpha"], "deg")
    tree.write(str(folder / "job.aml"), xml_declaration=True, encoding="UTF-8")

    proc = etree.parse(str(folder / "process.xml"))
    for p in proc.getroot().iter("Parameter"):
        scale = {"FeedRate": v["feed_scale"], "DeepCut": v["depth_scale"]}.get(p.get("name"))
        if scale is not None:
            p.set("default", repr(float(p.get("default")) * scale))
            for bound in ("min", "max"):
                p.attrib.pop(bound, None)
    for g in proc.getroot().iter("GeoParameter"):
        if g.get("name") == "A_FrameConstraint":
            g.set("unit", "deg")
            g.set("min", repr(v["a_min"]))
            g.set("max", repr(v["a_max"]))
    proc.write(str(folder / "process.xml"), xml_declaration=True, encoding="UTF-8")
    return folder / "job.aml"


def test_fuzz_every_planned_program_passes_verify(tmp_path_factory):
    outcomes = {"verified": 0, "infeasible": 0}

    @settings(
        max_examples=20,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )
    @given(job_variation())
    def run(v):
        folder = tmp_path_factory.mktemp("variation")
        job_file = _write_variation(v, folder / "job")
        out = folder / "out"
        options = PlanOptions(planner="grid", plots=False, cells_dir=REPO / "cells")
        try:
            summary, written = plan_job(job_file, out, options)
        except InfeasibleTaskError as exc:
            assert "\n" not in exc.one_line()
            assert not out.exists() or not any(out.iterdir())
            outcomes["infeasible"] += 1
            return
        job = load_job(job_file, cells_dir=REPO / "cells")
        report = verify_program(written / f"{summary['program']}.src", job)
        assert report.ok, "\n".join(report.lines())
        np.testing.assert_allclose(summary["optimum"]["gap"], 0.0, atol=1e-12)
        outcomes["verified"] += 1

    run()
    assert outcomes["verified"] >= 3, outcomes  # the variations do reach the writer


def test_job_variation_writer_changes_only_what_it_says(tmp_path):
    v = {
        "job": "paper_square",
        "dx": 10.0,
        "dy": -20.0,
        "rz": 90.0,
        "feed_scale": 2.0,
        "depth_scale": 0.5,
        "a_min": -90.0,
        "a_max": 45.0,
        "dk": "10",
        "dalpha": "5",
    }
    base = load_job(JOBS / "paper_square" / "job.aml", cells_dir=REPO / "cells")
    job = load_job(_write_variation(v, tmp_path / "job"), cells_dir=REPO / "cells")
    np.testing.assert_allclose(job.T_base_part[:3, 3] - base.T_base_part[:3, 3], [10, -20, 0])
    np.testing.assert_allclose(job.T_base_part[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    assert job.process.feed_mm_min == pytest.approx(2 * base.process.feed_mm_min)
    assert job.process.depth_mm == pytest.approx(0.5 * base.process.depth_mm)
    assert (job.process.dalpha_min_deg, job.process.dalpha_max_deg) == (-90.0, 45.0)
    assert job.settings["dk"] == 10 and job.settings["dalpha_step_deg"] == 5
    assert job.product.k_max == base.product.k_max


#: a variation found by this fuzzer (default grid steps): the grid optimum runs A4 at 233 deg/s
#: (limit 122) where the wrist is near its singularity (A5 about 9 deg)
JOINT_SPEED_CASE = {
    "job": "inclined_pocket",
    "dx": 52.47077325548074,
    "dy": 91.0156540302466,
    "rz": 162.35140464825966,
    "feed_scale": 0.94790892443452,
    "depth_scale": 1.9518549652263337,
    "a_min": -40.0,
    "a_max": 120.0,
    "dk": "1",
    "dalpha": "1",
}


def test_grid_plan_near_the_wrist_singularity_respects_joint_speeds(tmp_path):
    """Near the wrist singularity a 1 deg tool step turns A4 by ~9 deg: such a plan is refused
    as infeasible at the feed (exit 3, nothing written) — never a program beyond the speeds."""
    job_file = _write_variation(JOINT_SPEED_CASE, tmp_path / "job")
    options = PlanOptions(planner="grid", plots=False, cells_dir=REPO / "cells")
    try:
        summary, written = plan_job(job_file, tmp_path / "out", options)
    except InfeasibleTaskError as exc:
        assert "deg/s" in exc.message and "edge" in exc.message
        assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
        return
    report = verify_program(
        written / f"{summary['program']}.src", load_job(job_file, cells_dir=REPO / "cells")
    )
    assert report.check("joint speed").ok, "\n".join(report.lines())
