"""Shared fixtures: the repository layout, the KR 270 and its spindle, and two ways to run the
``rmp`` command line (in this process through :func:`rmp.cli.main`, or in a fresh interpreter
where a fresh process is the point: OMPL seeds, exit codes of a whole process, signals).

Tests marked ``ompl`` need T-RRT and are skipped where OMPL is not available (rmp installs
without it off Linux and on CPython 3.13); ``test_packaging`` checks that OMPL is available
exactly where ``pyproject.toml`` installs it, so nothing is skipped where T-RRT should run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from rmp import _ompl
from rmp.resource import load_end_effector, load_robot

REPO = Path(__file__).resolve().parents[1]
ROOT = REPO
JOBS = REPO / "jobs"
CELLS = REPO / "cells"
DOCS = REPO / "docs"
SHIPPED_JOBS = sorted(p.parent.name for p in JOBS.glob("*/job.aml"))
#: One shipped job of each kind (slot, inclined face, passes, fixture) for the end-to-end
#: properties that hold for any job (same bytes in workers, base-frame moves, two runs); the
#: contours with arcs (hex_boss, pocket_wall, tessellated_arcs) are planned, verified and pinned
#: by their own tests.
KIND_JOBS = ["clamped_plate", "inclined_pocket", "multipass_slot", "paper_square"]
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


def process_gone(pid: int) -> bool:
    """Process ``pid`` no longer exists (it ended and was reaped)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def run_rmp(*args, cwd=None, timeout=300) -> subprocess.CompletedProcess:
    """Run ``rmp ARGS`` in a fresh interpreter (OMPL's RNG is per process) and capture output."""
    return subprocess.run(
        [sys.executable, "-c", "from rmp.cli import main; main()", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )


def run_json(code: str, *args, timeout=300):
    """Run the Python ``code`` with ``args`` in a fresh interpreter (OMPL's RNG is per process),
    in the tests folder (``-c`` puts it on sys.path: ``synthetic_maps``); returns the JSON of
    the last line it prints."""
    out = subprocess.run(
        [sys.executable, "-c", code, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=Path(__file__).resolve().parent,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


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


@pytest.fixture
def two_edge_map():
    """Factory of ``synthetic_maps.two_edge_map(seed, n_blobs=3)``: a fresh small 2-edge map per
    call (tests may edit it)."""
    from synthetic_maps import two_edge_map as make

    return make


@pytest.fixture
def short_edge_map():
    """Factory of ``synthetic_maps.short_edge_map(n_edges=8)``: edges below one column per row
    and corner shifts off the δα grid."""
    from synthetic_maps import short_edge_map as make

    return make


def random_joint_values(robot, n, seed, margin_rad=None):
    """``n`` random joint configurations within the limits, shape (n, 6), rad.

    With ``margin_rad``, only configurations at least that far from the wrist singularity
    (|sin A5| > sin margin) and from the stretched elbow are kept.
    """
    rng = np.random.default_rng(seed)
    if margin_rad is None:
        return rng.uniform(robot.q_min, robot.q_max, size=(n, 6))
    q = rng.uniform(robot.q_min, robot.q_max, size=(4 * n, 6))
    keep = (np.abs(np.sin(q[:, 4])) > np.sin(margin_rad)) & (
        np.abs(q[:, 2] - robot.arm.q3_stretched) > margin_rad
    )
    assert keep.sum() >= n, "too few configurations away from the singularities"
    return q[keep][:n]
