"""Batch use: several jobs in worker processes, JSON Lines, exit codes, the example script."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from conftest import JOBS, REPO, run_rmp

FAST = ("--planner", "grid", "--no-plots")


def _compared_files(folder: Path) -> dict[str, bytes]:
    return {
        p.name: p.read_bytes()
        for p in sorted(folder.iterdir())
        if p.suffix in (".src", ".dat", ".csv")
    }


def test_batch_with_a_bad_job_exits_2_and_still_writes_the_good_jobs(tmp_path):
    bad = tmp_path / "broken" / "job.aml"
    bad.parent.mkdir()
    bad.write_text("<CAEXFile SchemaVersion='3.0'>")
    jobs = [JOBS / "paper_square" / "job.aml", bad, JOBS / "hex_boss" / "job.aml"]
    out = tmp_path / "out"
    proc = run_rmp("plan", *jobs, "--out", out, "--workers", "2", "--json", "--quiet", *FAST)
    assert proc.returncode == 2, proc.stderr
    records = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [Path(r["job_file"]) for r in records] == jobs  # JSON Lines in command-line order
    assert [r["exit_code"] for r in records] == [0, 2, 0]
    assert records[1]["error"].startswith(str(bad))
    errors = [line for line in proc.stderr.splitlines() if line.startswith("error: ")]
    assert errors == [f"error: {records[1]['error']}"]
    assert "Traceback" not in proc.stderr
    for r in (records[0], records[2]):
        folder = Path(r["out_dir"])
        assert folder.parent == out and folder.name == r["job"]
        assert sorted(p.name for p in folder.iterdir()) == sorted(r["files"])
    assert sorted(p.name for p in out.iterdir()) == ["hex_boss", "paper_square"]


def test_infeasible_outranks_success_and_bad_input_outranks_infeasible():
    from rmp.batch import worst_exit_code

    assert worst_exit_code([0, 0]) == 0
    assert worst_exit_code([0, 3, 0]) == 3
    assert worst_exit_code([3, 2, 0]) == 2
    assert worst_exit_code([2, 1, 3]) == 1
    assert worst_exit_code([]) == 0


def test_two_jobs_with_the_same_name_are_bad_input(tmp_path):
    job = JOBS / "paper_square" / "job.aml"
    proc = run_rmp("plan", job, job, "--out", tmp_path / "o", "--json", "--quiet", *FAST)
    assert proc.returncode == 2
    records = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [r["exit_code"] for r in records] == [0, 2]
    assert "job name is also the name of" in records[1]["error"]


def test_job_names_that_differ_only_in_case_share_a_folder_so_are_duplicates(tmp_path):
    from rmp.commands.report import duplicate_names

    text = (JOBS / "paper_square" / "job.aml").read_text()
    assert 'Name="paper_square"' in text
    other = tmp_path / "job.aml"
    other.write_text(text.replace('Name="paper_square"', 'Name="Paper_Square"', 1))
    first = JOBS / "paper_square" / "job.aml"
    assert duplicate_names([first, other]) == {1: first}
    assert duplicate_names([first, JOBS / "hex_boss" / "job.aml"]) == {}


#: Jobs of the batch tests: a slot, a job of three passes and one with a fixture.
BATCH_JOBS = ["clamped_plate", "multipass_slot", "paper_square"]


def test_worker_and_single_process_runs_give_identical_files(tmp_path):
    jobs = [JOBS / name / "job.aml" for name in BATCH_JOBS]
    seeds = ("--seed", "3")
    p2 = run_rmp("plan", *jobs, "--out", tmp_path / "w2", "--workers", "2", "--quiet", *seeds)
    p1 = run_rmp("plan", *jobs, "--out", tmp_path / "w1", "--workers", "1", "--quiet", *seeds)
    assert p2.returncode == 0 and p1.returncode == 0, p2.stderr + p1.stderr
    for name in BATCH_JOBS:
        single = tmp_path / "single" / name
        p = run_rmp("plan", JOBS / name / "job.aml", "--out", single, "--quiet", *seeds)
        assert p.returncode == 0, p.stderr
        ref = _compared_files(single)
        assert {"costmap.csv", "path.csv"} <= set(ref) and len(ref) >= 4  # + pass cost maps
        assert _compared_files(tmp_path / "w2" / name) == ref, name
        assert _compared_files(tmp_path / "w1" / name) == ref, name


def test_example_batch_script_plans_and_verifies_a_folder_of_jobs(tmp_path):
    bash = shutil.which("bash")
    assert bash, "the example batch script needs bash"
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["RMP_PLAN_ARGS"] = "--no-plots"
    out = tmp_path / "build"
    for name in BATCH_JOBS:
        shutil.copytree(JOBS / name, tmp_path / "jobs" / name)
    proc = subprocess.run(
        [bash, str(REPO / "examples" / "plan_all.sh"), str(tmp_path / "jobs"), str(out), "2"],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    records = [json.loads(line) for line in (out / "summary.jsonl").read_text().splitlines()]
    assert sorted(r["job"] for r in records) == BATCH_JOBS
    for r in records:
        assert (Path(r["out_dir"]) / f"{r['program']}.src").is_file()


def test_example_batch_script_fails_on_a_bad_job(tmp_path):
    jobs = tmp_path / "jobs"
    shutil.copytree(JOBS / "paper_square", jobs / "paper_square")
    (jobs / "broken").mkdir()
    (jobs / "broken" / "job.aml").write_text("not xml")
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["RMP_PLAN_ARGS"] = "--no-plots --planner grid"
    proc = subprocess.run(
        ["bash", str(REPO / "examples" / "plan_all.sh"), str(jobs), str(tmp_path / "b"), "1"],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert proc.returncode == 2, proc.stderr
    assert (tmp_path / "b" / "paper_square" / "paper_square.src").is_file()
