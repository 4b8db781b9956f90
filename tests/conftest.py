"""Shared fixtures: the repository layout, the KR 270 and its spindle, and two ways to run the
``rmp`` command line (in this process through :func:`rmp.cli.main`, or in a fresh interpreter
where a fresh process is the point: OMPL seeds, exit codes of a whole process, signals).
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from rmp.resource import load_end_effector, load_robot

REPO = Path(__file__).resolve().parents[1]
ROOT = REPO
JOBS = REPO / "jobs"
CELLS = REPO / "cells"
DOCS = REPO / "docs"
SHIPPED_JOBS = sorted(p.parent.name for p in JOBS.glob("*/job.aml"))
ROBOT_FILE = CELLS / "robots" / "kuka_kr270_r2700_ultra.toml"
TOOL_FILE = CELLS / "tools" / "milling_spindle_offaxis.toml"
PAPER_JOB = JOBS / "paper_square" / "job.aml"


@pytest.fixture(scope="session")
def robot():
    """The KUKA KR 270 R2700 ultra of the shipped cells."""
    return load_robot(ROBOT_FILE)


@pytest.fixture(scope="session")
def ee():
    """The shipped milling spindle (off-axis TCP)."""
    return load_end_effector(TOOL_FILE)


def random_q(robot, n: int, seed: int, margin_deg: float = 1.0) -> np.ndarray:
    """``n`` random joint vectors (n, 6) within the limits, at least ``margin_deg`` away from
    the wrist (A5 = 0, ±180°) and elbow (A3 stretched) singularities."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(robot.q_min, robot.q_max, size=(4 * n, 6))
    margin = np.deg2rad(margin_deg)
    keep = (np.abs(np.sin(q[:, 4])) > np.sin(margin)) & (
        np.abs(q[:, 2] - robot.arm.q3_stretched) > margin
    )
    return q[keep][:n]


@dataclass(frozen=True)
class CliResult:
    """What one ``rmp`` command printed and returned (the fields of a CompletedProcess)."""

    returncode: int
    stdout: str
    stderr: str


@pytest.fixture
def cli(capsys):
    """Run ``rmp ARGS`` in this process through :func:`rmp.cli.main` (its real error path).

    Returns a function ``cli(*args) -> CliResult``; stdout and stderr are captured per call.
    """

    def run(*args) -> CliResult:
        from rmp.cli import main

        capsys.readouterr()
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return CliResult(code, out, err)

    return run


def run_rmp(*args, cwd=None, timeout=300) -> subprocess.CompletedProcess:
    """Run ``rmp ARGS`` in a fresh interpreter (OMPL's RNG is per process) and capture output."""
    return subprocess.run(
        [sys.executable, "-c", "from rmp.cli import main; main()", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )


@pytest.fixture
def rmp():
    return run_rmp
