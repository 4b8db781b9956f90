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
