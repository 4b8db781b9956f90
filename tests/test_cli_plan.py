"""End-to-end runs of ``rmp plan`` and ``rmp verify`` on the shipped jobs.

Grid-planner runs and bad options go through :func:`rmp.cli.main` in this process (the ``cli``
fixture); T-RRT runs, whose OMPL random generator is one per process, run in fresh interpreters.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import JOBS, SHIPPED_JOBS, run_rmp

DETERMINISTIC = ("costmap.csv", "path.csv")


def _plan(run, job: str, out, *extra) -> dict:
    """Plan a shipped job with ``run`` (``cli`` or ``run_rmp``) and ``rmp verify`` its program."""
    proc = run("plan", JOBS / job / "job.aml", "--out", out, "--json", "--quiet", *extra)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    summary = json.loads(proc.stdout)
    _verify(run, out, summary, job)
    return summary


def _verify(run, out, summary, job: str) -> None:
    src = out / f"{summary['program']}.src"
    proc = run("verify", src, "--job", JOBS / job / "job.aml")
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.parametrize("job", SHIPPED_JOBS)
def test_every_shipped_job_plans_and_verifies_with_the_grid_optimum(cli, job, tmp_path):
    out = tmp_path / job
    summary = _plan(cli, job, out, "--planner", "grid", "--no-plots")
    files = sorted(p.name for p in out.iterdir())
    assert files == sorted(summary["files"])
    assert {f"{summary['program']}.src", f"{summary['program']}.dat"} <= set(files)
    assert summary["plan"]["mean_dev_mm"] <= summary["plan"]["max_dev_mm"]
    # the grid optimum of the default objective (work) is its own optimum
    assert summary["optimum"]["gap"] == pytest.approx(0.0, abs=1e-12)
    executable = summary["executable_baseline"]  # a constant orientation the robot can run
    assert executable is not None and executable["mean_dev_mm"] > 0
    versus = "baseline" if summary["baseline"]["valid"] else "executable_baseline"
    assert summary["improvement_vs"] == versus
    reference = summary[versus]["mean_dev_mm"]
    expected = 100 * (reference - summary["plan"]["mean_dev_mm"]) / reference
    assert summary["improvement_pct"] == pytest.approx(expected, abs=1e-6)


@pytest.mark.ompl
def test_paper_square_default_plan_is_trrt_and_reports_baseline_and_optimum(tmp_path):
    out = tmp_path / "paper"
    summary = _plan(run_rmp, "paper_square", out)
    assert summary["planner"] == "trrt" and summary["objective"] == "work"
    assert summary["seed"] is not None
    assert summary["optimum"]["gap"] >= -1e-9  # T-RRT is never better than the grid optimum
    assert summary["plan"]["mechanical_work"] <= summary["baseline"]["mechanical_work"] + 1e-9
    assert {"costmap.png", "deviation.png", "summary.json"} <= {p.name for p in out.iterdir()}


def test_a_trrt_miss_on_a_feasible_job_writes_the_grid_optimum_with_a_warning(cli, tmp_path):
    out = tmp_path / "miss"
    proc = run_rmp(
        "plan", JOBS / "hex_boss" / "job.aml", "--out", out, "--time-limit", "1e-6", "--no-plots"
    )
    assert proc.returncode == 0, proc.stderr
    warning = "warning: T-RRT found no path within 1e-06 s (a feasible path exists); wrote the "
    assert warning + "grid optimum instead" in proc.stderr.splitlines()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["plan"]["fallback"].startswith("T-RRT found no path within 1e-06 s")
    assert summary["optimum"]["gap"] == 0.0  # the program is the grid optimum's
    assert summary["planner"] == "grid" and summary["planner_requested"] == "auto"
    _verify(cli, out, summary, "hex_boss")
    grid = _plan(cli, "hex_boss", tmp_path / "grid", "--planner", "grid", "--no-plots")
    assert grid["plan"]["fallback"] is None
    for name in ("path.csv", f"{grid['program']}.src", f"{grid['program']}.dat"):
        assert (out / name).read_bytes() == (tmp_path / "grid" / name).read_bytes(), name


def test_mean_objective_beats_the_baseline_on_paper_square(tmp_path):
    summary = _plan(run_rmp, "paper_square", tmp_path / "o", "--objective", "mean", "--no-plots")
    assert summary["plan"]["mean_dev_mm"] < summary["baseline"]["mean_dev_mm"]
    assert summary["improvement_pct"] > 0


def test_same_inputs_and_seed_give_identical_bytes_in_separate_processes(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    s1 = _plan(run_rmp, "paper_square", a, "--seed", "7", "--no-plots")
    s2 = _plan(run_rmp, "paper_square", b, "--seed", "7", "--no-plots")
    names = [f"{s1['program']}.src", f"{s1['program']}.dat", *DETERMINISTIC]
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert s1["plan"]["objective_value"] == s2["plan"]["objective_value"]


def test_path_csv_matches_the_summary(cli, tmp_path):
    out = tmp_path / "o"
    summary = _plan(cli, "paper_square", out, "--planner", "grid", "--no-plots")
    lines = (out / "path.csv").read_text().splitlines()
    header = lines[0].split(",")
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    dev = rows[:, header.index("dev_mm")]
    dxyz = rows[:, [header.index(c) for c in ("dev_x_mm", "dev_y_mm", "dev_z_mm")]]
    np.testing.assert_allclose(np.linalg.norm(dxyz, axis=1), dev, atol=2e-6)
    # one row per program point along the path: every map row (plus corner steps), no approach
    assert summary["costmap"]["n_k"] <= len(rows) < summary["plan"]["points"]
    np.testing.assert_allclose(np.unique(rows[:, header.index("k")]), np.arange(401.0))


def test_failed_run_leaves_the_output_folder_as_it_was(cli, tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    bad = tmp_path / "job.aml"
    bad.write_text("<CAEXFile")
    proc = cli("plan", bad, "--out", out)
    assert proc.returncode == 2
    lines = [s for s in proc.stderr.splitlines() if not s.startswith("warning: T-RRT")]
    assert len(lines) == 1 and lines[0].startswith("error: ")  # (the notice where no OMPL)
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


@pytest.mark.parametrize(
    ("option", "value"), [("--time-limit", "0"), ("--time-limit", "-1"), ("--rate", "0")]
)
def test_non_positive_options_are_bad_input(cli, option, value, tmp_path):
    proc = cli("plan", JOBS / "paper_square" / "job.aml", "--out", tmp_path / "o", option, value)
    assert proc.returncode == 2
    assert (
        proc.stderr.strip() == f"error: {option}: must be a positive number, got {float(value):g}"
    )
    assert not (tmp_path / "o").exists()


def test_version_and_help(cli):
    proc = cli("--version")
    assert proc.returncode == 0 and proc.stdout.startswith("rmp ")
    proc = cli("plan", "--help")
    assert proc.returncode == 0 and "--planner" in proc.stdout
