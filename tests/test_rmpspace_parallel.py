"""The cost map on several threads: the same bytes as on one, and the thread settings."""

from __future__ import annotations

import os
import threading

import numpy as np
import pytest
from conftest import PAPER_JOB

from rmp.errors import InputError
from rmp.job import load_job
from rmp.rmpspace import RmpSpace, build_costmap, parallel


def _map_arrays(cm) -> dict[str, np.ndarray]:
    arrays = {
        name: np.asarray(getattr(cm, name))
        for name in ("cost_mm", "dx_mm", "valid", "corner_cost_mm", "corner_valid")
    }
    arrays.update({f"layer_{k}": np.asarray(v) for k, v in cm.layers.items()})
    return arrays


def test_costmap_on_two_workers_is_the_same_bytes(monkeypatch, tmp_path):
    """paper_square spans three row blocks: the blocks, and the joint-speed steps between
    them, computed in two worker processes equal the map computed in this one."""
    job = load_job(PAPER_JOB)
    space = RmpSpace.from_job(job)
    seen = tmp_path / "pids"
    real = build_costmap.__globals__["_evaluate_rows"]

    def spy(*args):
        with seen.open("a") as fh:  # the workers' writes reach this process through the file
            fh.write(f"{os.getpid()}\n")
        return real(*args)

    monkeypatch.setitem(build_costmap.__globals__, "_evaluate_rows", spy)
    monkeypatch.setenv(parallel.THREADS_ENV, "1")
    one = build_costmap(job, space)
    assert set(seen.read_text().split()) == {str(os.getpid())}
    seen.unlink()
    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    two = build_costmap(job, space, parallel_from=0)  # in worker processes whatever its size
    pids = set(seen.read_text().split())
    if hasattr(os, "fork"):
        assert pids and str(os.getpid()) not in pids  # the worker processes
    a, b = _map_arrays(one), _map_arrays(two)
    for name in a:
        assert a[name].tobytes() == b[name].tobytes(), name
    assert np.asarray(a["layer_joint_speed"]).size > 0
    assert one.collision_pair.tobytes() == two.collision_pair.tobytes()


def test_small_maps_stay_on_this_thread(monkeypatch):
    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    names = list(parallel.map_threads(lambda i: threading.current_thread().name, range(4), 10))
    assert set(names) == {threading.current_thread().name}


def test_map_threads_keeps_the_order(monkeypatch):
    monkeypatch.setenv(parallel.THREADS_ENV, "3")
    items = list(range(50))
    out = list(parallel.map_threads(lambda i: i * i, items, parallel.PARALLEL_MIN_STATES))
    assert out == [i * i for i in items]


@pytest.mark.parametrize("text", ["0", "-2", "two", "1.5"])
def test_bad_thread_setting_is_an_input_error(monkeypatch, text):
    monkeypatch.setenv(parallel.THREADS_ENV, text)
    with pytest.raises(InputError, match="RMP_THREADS must be a positive integer"):
        parallel.worker_threads()


def test_default_threads_follow_the_affinity(monkeypatch):
    monkeypatch.delenv(parallel.THREADS_ENV, raising=False)
    n = parallel.worker_threads()
    assert 1 <= n <= parallel.DEFAULT_MAX_THREADS
    if hasattr(os, "sched_getaffinity"):
        assert n == min(len(os.sched_getaffinity(0)), parallel.DEFAULT_MAX_THREADS)


def test_bad_thread_setting_exits_2(cli, monkeypatch, tmp_path):
    monkeypatch.setenv(parallel.THREADS_ENV, "lots")
    res = cli("plan", PAPER_JOB, "--out", tmp_path / "out", "--no-plots", "--planner", "grid")
    assert res.returncode == 2
    assert "RMP_THREADS must be a positive integer" in res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()


def test_closing_early_drops_the_blocks_not_started(monkeypatch):
    """A run stopped while the map is computed (Ctrl-C) waits only for the running blocks."""
    import time
    from contextlib import closing

    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    started = []

    def slow(i):
        started.append(i)
        time.sleep(0.05)
        return i

    with closing(parallel.map_threads(slow, range(40), parallel.PARALLEL_MIN_STATES)) as it:
        assert next(it) == 0
    assert len(started) <= 4  # the first ones; the other blocks never ran
    assert not [t for t in threading.enumerate() if t.name.startswith("rmp-map")]


def test_results_held_are_bounded(monkeypatch):
    """At most threads + 1 blocks are computed ahead of the one being consumed."""
    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    started = []
    it = parallel.map_threads(lambda i: started.append(i) or i, range(30), 10**7)
    for n, value in enumerate(it):
        assert value == n
        assert len(started) <= n + 1 + 3
    assert sorted(started) == list(range(30))
