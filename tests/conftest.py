"""Shared fixtures: the repository layout and a runner for the ``rmp`` command line.

Tests marked ``ompl`` need T-RRT and are skipped where OMPL is not available (rmp installs
without it off Linux and on CPython 3.13); ``test_packaging`` checks that OMPL is available
exactly where ``pyproject.toml`` installs it, so nothing is skipped where T-RRT should run.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from rmp import _ompl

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


def pytest_configure(config):
    config.addinivalue_line("markers", "ompl: needs OMPL (T-RRT); skipped where it is unavailable")


def pytest_collection_modifyitems(config, items):
    if _ompl.AVAILABLE:
        return
    skip = pytest.mark.skip(reason=f"T-RRT not available: {_ompl.UNAVAILABLE_REASON}")
    for item in items:
        if "ompl" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def rmp():
    return run_rmp
