"""Shared fixtures: the repository layout and a runner for the ``rmp`` command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
JOBS = REPO / "jobs"
SHIPPED_JOBS = sorted(p.parent.name for p in JOBS.glob("*/job.aml"))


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


# --- KRL and verify: the KR 270 and the off-axis spindle of the shipped cells ---------------
KR270_FILE = REPO / "cells/robots/kuka_kr270_r2700_ultra.toml"
OFFAXIS_SPINDLE_FILE = REPO / "cells/tools/milling_spindle_offaxis.toml"


@pytest.fixture(scope="session")
def kr270_robot():
    from rmp.resource import load_robot

    return load_robot(KR270_FILE)


@pytest.fixture(scope="session")
def offaxis_spindle_ee():
    from rmp.resource import load_end_effector

    return load_end_effector(OFFAXIS_SPINDLE_FILE)
