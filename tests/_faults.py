"""Helpers of the fault tests: start real ``rmp plan`` runs and catch them while they write."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from conftest import JOBS, REPO

JOB = JOBS / "paper_square" / "job.aml"


def start(*args, env=None, hold_s: float | None = None) -> subprocess.Popen:
    """``rmp plan ARGS`` in a fresh process; with ``hold_s`` it waits that long once its
    temporary folder exists (the test hook ``HOLD_HOOK``), so it is caught while writing."""
    from rmp.output.outdir import HOLD_HOOK

    if hold_s is not None:
        env = {**(env if env is not None else os.environ), HOLD_HOOK: str(hold_s)}
    return subprocess.Popen(
        [sys.executable, "-c", "from rmp.cli import main; main()", "plan", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        preexec_fn=_default_ending_signals if os.name == "posix" else None,
    )


def _default_ending_signals() -> None:
    """In the child: SIGINT and SIGHUP to their default handling, whatever the test run
    inherited. A run keeps a signal ignored when it starts (``nohup`` ignores SIGHUP, a
    background job without job control SIGINT), so a test run started that way would
    otherwise see its runs ignore the signals these tests send."""
    for signum in (signal.SIGINT, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)


def temps(parent: Path) -> list[Path]:
    if not parent.is_dir():
        return []
    return sorted(p for p in parent.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


def freeze_when_writing(proc: subprocess.Popen, parent: Path, timeout: float = 60.0) -> Path:
    """Wait for the run's temporary folder to appear in ``parent``, then SIGSTOP the run."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        found = [p for p in temps(parent) if ".tmp-" in p.name]
        if found:
            os.kill(proc.pid, signal.SIGSTOP)
            return found[0]
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.002)
    proc.kill()
    raise AssertionError("the run never started writing")


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def earlier_outputs(out: Path) -> dict[str, bytes]:
    out.mkdir(parents=True)
    for name in ("paper_square.src", "paper_square.dat", "summary.json", "notes.txt"):
        (out / name).write_text(f"earlier {name}\n")
    return snapshot(out)


def jobs_copies(root: Path, n: int) -> list[Path]:
    """``n`` copies of the paper_square job under distinct names (a batch needs distinct names)."""
    text = JOB.read_text()
    shutil.copytree(REPO / "cells", root / "cells")
    jobs = []
    for i in range(n):
        folder = root / f"job{i}"
        folder.mkdir(parents=True)
        for f in JOB.parent.iterdir():
            if f.is_file() and f.name != "job.aml":
                (folder / f.name).write_bytes(f.read_bytes())
        (folder / "job.aml").write_text(text.replace('Name="paper_square"', f'Name="copy{i}"', 1))
        jobs.append(folder / "job.aml")
    return jobs
