"""rmp where OMPL cannot be imported: the grid optimum by default, T-RRT refused, choice recorded.

Each run is a fresh interpreter whose ``import ompl`` fails as on a platform without OMPL wheels
(``sys.modules["ompl"] = None``, or ``RMP_NO_OMPL=1`` where worker processes must inherit it).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import JOBS, run_rmp

from rmp.errors import EXIT_BAD_INPUT, InputError
from rmp.planner_choice import AUTO, choose_planner

#: Python code that makes ``import ompl`` fail, then runs the rmp command line.
BLOCKED = "import sys; sys.modules['ompl'] = None; from rmp.cli import main; main()"
JOB = JOBS / "paper_square" / "job.aml"


def _run(*args, code: str = BLOCKED, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        env=None if env is None else {**os.environ, **env},
    )


def run_rmp_env(*args, env: dict) -> subprocess.CompletedProcess:
    """``rmp ARGS`` in a fresh interpreter with ``env`` added (inherited by worker processes)."""
    return _run(*args, code="from rmp.cli import main; main()", env=env)


def _notices(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "T-RRT is not available" in line]


# ---------------------------------------------------------------------------------------------
# the choice (pure logic)


def test_auto_is_trrt_with_ompl_and_the_grid_optimum_without():
    with_ompl = choose_planner(AUTO, available=True)
    assert (with_ompl.planner, with_ompl.fallback, with_ompl.notice()) == ("trrt", None, None)
    without = choose_planner(AUTO, available=False, reason="OMPL is not installed (X)")
    assert (without.requested, without.planner) == ("auto", "grid")
    assert without.fallback == "OMPL is not installed (X)"
    notice = without.notice()
    assert "\n" not in notice and "OMPL is not installed (X)" in notice
    assert "Linux" in notice and "3.11-3.12" in notice and "--planner grid" in notice
    assert without.header_note().startswith("planner auto -> grid:")


@pytest.mark.parametrize("name", ["grid", "none", "bogus"])
def test_other_planners_pass_through_whatever_the_availability(name):
    for available in (True, False):
        choice = choose_planner(name, available=available, reason="r")
        assert (choice.planner, choice.fallback, choice.header_note()) == (name, None, None)


def test_trrt_without_ompl_is_bad_input_naming_why_and_where_it_runs():
    with pytest.raises(InputError) as err:
        choose_planner("trrt", available=False, reason="OMPL is not installed (X)")
    assert err.value.exit_code == EXIT_BAD_INPUT and err.value.path == "--planner"
    text = err.value.one_line()
    assert "OMPL is not installed (X)" in text and "Linux" in text and "--planner grid" in text
    assert choose_planner("trrt", available=True).planner == "trrt"


# ---------------------------------------------------------------------------------------------
# the availability decision in rmp._ompl


def test_failed_import_makes_ompl_unavailable_with_a_reason():
    code = (
        "import sys; sys.modules['ompl'] = None\n"
        "import rmp._ompl as m\n"
        "print(m.AVAILABLE); print(m.UNAVAILABLE_REASON)\n"
        "try:\n    from rmp._ompl import geometric\nexcept ImportError as e:\n    print(e)\n"
    )
    proc = _run(code=code)
    assert proc.returncode == 0, proc.stderr
    available, reason, error = proc.stdout.splitlines()
    assert available == "False"
    assert reason.startswith("OMPL is not installed (") and f"{sys.version_info.minor})" in reason
    assert error == f"T-RRT is not available: {reason}"


def test_environment_hook_disables_ompl_and_says_so():
    code = "import rmp._ompl as m; print(m.AVAILABLE); print(m.UNAVAILABLE_REASON)"
    proc = _run(code=code, env={"RMP_NO_OMPL": "1"})
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0] == "False"
    assert "RMP_NO_OMPL=1" in proc.stdout.splitlines()[1]


def test_planning_api_refuses_trrt_without_ompl():
    code = (
        "import sys; sys.modules['ompl'] = None\n"
        "from rmp.errors import InputError\n"
        "from rmp.planning import plan\n"
        f"sys.path.insert(0, {str(Path(__file__).parent)!r})\n"
        "from synthetic_maps import synthetic_costmap\n"
        "cm = synthetic_costmap()\n"
        "print(plan(cm, planner='grid').planner)\n"
        "try:\n    plan(cm, planner='trrt')\nexcept InputError as e:\n    print(e.exit_code)\n"
    )
    proc = _run(code=code)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["grid", "2"]


# ---------------------------------------------------------------------------------------------
# rmp plan end to end


def _src(folder, summary) -> list[str]:
    return (folder / f"{summary['program']}.src").read_text().splitlines()


def test_default_plan_without_ompl_is_the_grid_optimum_with_one_notice(tmp_path):
    out, ref = tmp_path / "auto", tmp_path / "grid"
    proc = _run("plan", JOB, "--out", out, "--json", "--quiet", "--no-plots")
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    notices = _notices(proc.stderr)
    assert len(notices) == 1 and notices[0].startswith("warning: ")
    assert "OMPL is not installed" in notices[0] and "3.11-3.12" in notices[0]
    summary = json.loads(proc.stdout)
    assert summary["planner"] == "grid" and summary["planner_requested"] == "auto"
    assert summary["planner_fallback"].startswith("OMPL is not installed")
    assert summary["seed"] is None
    assert summary["optimum"]["gap"] == pytest.approx(0.0, abs=1e-12)
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["planner_fallback"] == summary["planner_fallback"]

    # oracle: the same job with the grid planner asked for, OMPL present
    proc = run_rmp("plan", JOB, "--out", ref, "--json", "--quiet", "--no-plots", "--planner",
                   "grid")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    grid = json.loads(proc.stdout)
    assert grid["planner_requested"] == "grid" and grid["planner_fallback"] is None
    assert not _notices(proc.stderr)
    for name in ("path.csv", "costmap.csv", f"{grid['program']}.dat"):
        assert (out / name).read_bytes() == (ref / name).read_bytes(), name
    got, want = _src(out, summary), _src(ref, grid)
    extra = [line for line in got if line not in want]
    assert len(got) == len(want) + 1 and len(extra) == 1
    assert extra[0].startswith("; planner auto -> grid: T-RRT not available, OMPL is not")
    assert "; planner: grid, objective: work, seed: none" in got

    proc = _run("verify", out / f"{summary['program']}.src", "--job", JOB)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_trrt_without_ompl_exits_2_with_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "o"
    proc = _run("plan", JOB, "--out", out, "--planner", "trrt", "--json")
    assert proc.returncode == EXIT_BAD_INPUT
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --planner: T-RRT needs OMPL")
    assert "--planner grid" in lines[0] and "Linux" in lines[0]
    assert proc.stdout == "" and not out.exists()


def test_grid_without_ompl_needs_no_notice(tmp_path):
    proc = _run("plan", JOB, "--out", tmp_path / "o", "--json", "--quiet", "--no-plots",
                "--planner", "grid")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert not _notices(proc.stderr)
    summary = json.loads(proc.stdout)
    assert (summary["planner"], summary["planner_requested"]) == ("grid", "grid")
    assert summary["planner_fallback"] is None


def test_batch_without_ompl_notices_once_and_every_job_runs_the_grid_optimum(tmp_path):
    jobs = [JOBS / "paper_square" / "job.aml", JOBS / "hex_boss" / "job.aml"]
    args = ("plan", *jobs, "--out", tmp_path / "o", "--workers", "2", "--json", "--quiet")
    proc = run_rmp_env(*args, "--no-plots", env={"RMP_NO_OMPL": "1"})
    assert proc.returncode == 0, proc.stderr
    assert len(_notices(proc.stderr)) == 1
    records = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [(r["planner"], r["planner_requested"]) for r in records] == [("grid", "auto")] * 2
    assert all("RMP_NO_OMPL=1" in r["planner_fallback"] for r in records)


def test_help_says_the_default_planner_is_automatic():
    from typer.testing import CliRunner

    from rmp.cli import app

    result = CliRunner().invoke(app, ["plan", "--help"], env={"COLUMNS": "200", "NO_COLOR": "1"})
    assert result.exit_code == 0
    text = " ".join(result.output.split())
    assert "[default: auto]" in text
    assert "auto (T-RRT where OMPL is installed, else the exact grid optimum)" in text
