"""Faults of the environment, caused for real: signals, killed runs and crashed batch workers.

Each test starts real ``rmp plan`` processes and sends them real signals. To hit the moment the
files are being written, the test watches the parent folder for the run's temporary folder and
freezes the run with SIGSTOP as soon as it appears, sends the signal, and lets it go on (SIGCONT).
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pytest
from _faults import JOB, earlier_outputs, freeze_when_writing, jobs_copies, snapshot, start, temps

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGSTOP"), reason="POSIX signals")

FAST = ("--planner", "grid", "--quiet")


ENDING = [signal.SIGTERM, signal.SIGINT] + ([signal.SIGHUP] if hasattr(signal, "SIGHUP") else [])


@pytest.mark.parametrize("signum", ENDING, ids=lambda s: signal.Signals(s).name)
def test_signal_while_writing_removes_the_temporary_folder_and_keeps_the_output(tmp_path, signum):
    out = tmp_path / "paper_square"
    before = earlier_outputs(out)
    proc = start(JOB, "--out", out, *FAST, hold_s=30)
    temp = freeze_when_writing(proc, tmp_path)
    os.kill(proc.pid, signum)
    os.kill(proc.pid, signal.SIGCONT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signum, stderr
    name = signal.Signals(signum).name
    assert stderr.splitlines()[-1] == f"error: interrupted by {name}"
    assert "Traceback" not in stderr
    assert not temp.exists() and temps(tmp_path) == []
    assert snapshot(out) == before


def test_a_killed_runs_temporary_folder_is_removed_by_the_next_run_a_live_one_is_not(tmp_path):
    from rmp.output.outdir import owner_tag

    proc = start(JOB, "--out", tmp_path / "paper_square", *FAST, hold_s=30)
    orphan = freeze_when_writing(proc, tmp_path)
    proc.kill()  # SIGKILL: no clean-up possible
    proc.communicate(timeout=30)
    assert orphan.is_dir()
    live = tmp_path / f".hex_boss.tmp-{owner_tag()}-abcd1234"  # this test process is alive
    live.mkdir()
    other_host = tmp_path / ".hex_boss.tmp-00000000-1-1-abcd1234"
    other_host.mkdir()
    done = start(JOB, "--out", tmp_path / "paper_square", *FAST)
    _, stderr = done.communicate(timeout=120)
    assert done.returncode == 0, stderr
    assert not orphan.exists()
    assert live.is_dir() and other_host.is_dir()
    assert (tmp_path / "paper_square" / "paper_square.src").is_file()


def test_sigterm_stops_a_batch_and_its_workers_leaving_no_half_written_folder(tmp_path):
    jobs = jobs_copies(tmp_path / "jobs", 4)
    out = tmp_path / "out"
    out.mkdir()
    proc = start(*jobs, "--out", out, "--workers", "2", *FAST)
    end = time.monotonic() + 60
    while not [p for p in temps(out) if ".tmp-" in p.name] and time.monotonic() < end:
        time.sleep(0.002)
    os.kill(proc.pid, signal.SIGTERM)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 143, stderr
    assert stderr.splitlines()[-1] == "error: interrupted by SIGTERM"
    assert "Traceback" not in stderr
    assert temps(out) == []
    folders = sorted(out.iterdir())
    assert len(folders) < len(jobs)  # stopped before the end
    for folder in folders:  # each one complete: exactly the files its summary lists
        summary = json.loads((folder / "summary.json").read_text())
        assert sorted(p.name for p in folder.iterdir()) == sorted(summary["files"])


@pytest.mark.parametrize(("how", "name"), [("kill", "SIGKILL"), ("segv", "SIGSEGV")])
def test_a_crashed_worker_fails_only_its_job(tmp_path, how, name):
    jobs = jobs_copies(tmp_path / "jobs", 3)
    small = ("--dalpha-step", "4")
    env = dict(os.environ, RMP_TEST_CRASH_JOB=str(jobs[1]), RMP_TEST_CRASH_HOW=how)
    out = tmp_path / "out"
    proc = start(
        *jobs, "--out", out, "--workers", "2", "--json", "--no-plots", *FAST, *small, env=env
    )
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 1, stderr
    records = [json.loads(line) for line in stdout.splitlines()]
    assert [Path(r["job_file"]) for r in records] == jobs  # command-line order
    assert [r["exit_code"] for r in records] == [0, 1, 0]
    assert records[1]["error"] == f"{jobs[1]}: worker process was killed by {name}"
    errors = [line for line in stderr.splitlines() if line.startswith("error: ")]
    assert errors == [f"error: {records[1]['error']}"]
    assert sorted(p.name for p in out.iterdir()) == ["copy0", "copy2"]


def test_batch_infeasible_job_names_the_job_file_and_a_planner_miss_falls_back(tmp_path):
    jobs = jobs_copies(tmp_path / "jobs", 2)
    far = jobs[1].read_text().replace("<Value>2300</Value>", "<Value>3600</Value>", 1)
    jobs[1].write_text(far)  # the workpiece out of reach along part of edge 1
    proc = start(*jobs, "--out", tmp_path / "out", "--time-limit", "0.001", "--json", "-q")
    stdout, stderr = proc.communicate(timeout=120)
    records = [json.loads(line) for line in stdout.splitlines()]
    assert proc.returncode == 3, stderr
    assert [r["exit_code"] for r in records] == [0, 3]
    assert records[0]["plan"]["fallback"].startswith("T-RRT found no path within 0.001 s")
    assert records[1]["error"].startswith(f"{jobs[1]}: no feasible path: ")
    assert "(edge 1)" in records[1]["error"]
