"""A map with the cores to itself: its rows in worker processes from ``IDLE_MIN_STATES`` states,
the same bytes, and the run's other work (OMPL's import) done while the workers compute."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from contextlib import closing

import numpy as np
import pytest
from conftest import JOBS

from rmp.job import load_job
from rmp.rmpspace import build_costmap, parallel

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")

PAPER_SQUARE = JOBS / "paper_square" / "job.aml"
#: Every array of a CostMap that planning and the outputs read.
MAP_ARRAYS = (
    "k", "dalpha_deg", "cost_mm", "valid", "dx_mm", "edge", "mm_per_k", "junction_rows",
    "corner_shift_deg", "corner_alpha_deg", "corner_cost_mm", "corner_valid",
)  # fmt: skip


def test_idle_cores_lower_the_threshold_only(monkeypatch):
    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    idle = parallel.IDLE_MIN_STATES
    assert idle < parallel.PARALLEL_MIN_STATES
    assert parallel.block_workers(3, idle - 1, idle) == 1
    assert parallel.block_workers(3, idle, idle) == 2
    assert parallel.block_workers(3, idle) == 1  # the default threshold is the shared one
    monkeypatch.setenv(parallel.THREADS_ENV, "1")
    assert parallel.block_workers(3, idle, idle) == 1  # RMP_THREADS=1: one process


def test_meanwhile_runs_here_while_the_workers_compute(tmp_path):
    """Each block waits for a file that only ``meanwhile`` writes: the blocks end only if
    ``meanwhile`` ran in this process after the workers had started and before their results
    were awaited."""
    marker = tmp_path / "meanwhile-ran"
    calls = []

    def fn(i):
        deadline = time.monotonic() + 20
        while not marker.exists():
            if time.monotonic() > deadline:
                raise TimeoutError("meanwhile did not run while the blocks waited")
            time.sleep(0.005)
        return i, os.getpid()

    def meanwhile():
        calls.append(os.getpid())
        marker.write_text("x")

    with closing(parallel.map_blocks(fn, range(6), 0, workers=2, meanwhile=meanwhile)) as it:
        out = list(it)
    assert [i for i, _ in out] == list(range(6))
    assert calls == [os.getpid()]
    assert os.getpid() not in {pid for _, pid in out}


def test_meanwhile_comes_first_without_workers():
    events = []
    out = list(
        parallel.map_blocks(
            lambda i: events.append(i) or i, range(3), 0, workers=1,
            meanwhile=lambda: events.append("meanwhile"),
        )
    )  # fmt: skip
    assert out == [0, 1, 2] and events == ["meanwhile", 0, 1, 2]


def test_idle_map_in_workers_is_the_same_bytes(monkeypatch):
    """paper_square (145 k states, three row blocks) in two worker processes against the same
    map in this process, every array byte for byte; ``meanwhile`` called once either way."""
    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    job = load_job(PAPER_SQUARE)
    calls = []
    forked = build_costmap(
        job, parallel_from=parallel.IDLE_MIN_STATES, meanwhile=lambda: calls.append("w")
    )
    here = build_costmap(job, meanwhile=lambda: calls.append("h"))
    assert calls == ["w", "h"]
    assert forked.cost_mm.size >= parallel.IDLE_MIN_STATES
    for name in MAP_ARRAYS:
        a, b = np.asarray(getattr(forked, name)), np.asarray(getattr(here, name))
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert a.tobytes() == b.tobytes(), name


#: ``rmp plan`` with the map wrapped: whether OMPL was imported before and after it.
_PROBE = """
import sys
import rmp.pipeline as p
built = p.build_costmap
def probe(*args, **kwargs):
    print("before", "rmp._ompl" in sys.modules)
    out = built(*args, **kwargs)
    print("after", "rmp._ompl" in sys.modules)
    return out
p.build_costmap = probe
from rmp.cli import main
main()
"""


def _probe(tmp_path, *args) -> list[str]:
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, "plan", str(PAPER_SQUARE), "-o", str(tmp_path / "o"),
         "--quiet", "--no-plots", *args],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.split()


@pytest.mark.ompl
def test_auto_imports_ompl_while_the_map_is_computed(tmp_path):
    assert _probe(tmp_path) == ["before", "False", "after", "True"]


def test_grid_planner_never_imports_ompl(tmp_path):
    assert _probe(tmp_path, "--planner", "grid") == ["before", "False", "after", "False"]
