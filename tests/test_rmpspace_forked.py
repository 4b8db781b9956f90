"""Blocks of the cost map in forked worker processes: results in order, shared arrays, errors
and early ends (``rmp.rmpspace.parallel.map_blocks``)."""

from __future__ import annotations

import os
import signal
import time
from contextlib import closing
from pathlib import Path

import numpy as np
import pytest
from conftest import process_gone

from rmp.rmpspace import parallel

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")


def test_blocks_run_in_other_processes_in_order():
    n = 25
    out = parallel.shared_empty((n, 3), np.int64, True)

    def fn(i):
        out[i] = (i, i * i, os.getpid())
        return -i

    assert list(parallel.map_blocks(fn, range(n), 0, workers=2)) == [-i for i in range(n)]
    assert out[:, 0].tolist() == list(range(n))
    assert out[:, 1].tolist() == [i * i for i in range(n)]
    pids = set(out[:, 2].tolist())
    assert os.getpid() not in pids and 1 <= len(pids) <= 2  # written by the workers
    assert all(process_gone(p) for p in pids)  # and they are reaped


def test_shared_arrays_are_plain_arrays_when_not_shared():
    a = parallel.shared_empty((4, 5), bool, False)
    b = parallel.shared_empty((4, 5), bool, True)
    assert a.shape == b.shape == (4, 5) and a.dtype == b.dtype == bool
    assert b.flags.writeable and not b.any()  # shared memory starts zeroed
    assert parallel.shared_empty((0, 3), float, True).shape == (0, 3)


def test_a_worker_error_is_raised_here():
    def fn(i):
        if i == 7:
            raise ValueError(f"bad block {i}")
        return i

    with pytest.raises(ValueError, match="bad block 7"):
        list(parallel.map_blocks(fn, range(20), 0, workers=2))


def test_a_dead_worker_is_an_error():
    def fn(i):
        if i == 3:
            os._exit(9)
        return i

    with pytest.raises(RuntimeError, match="ended unexpectedly"):
        list(parallel.map_blocks(fn, range(10), 0, workers=2))


def test_closing_early_ends_the_workers():
    pids = parallel.shared_empty((40,), np.int64, True)

    def fn(i):
        pids[i] = os.getpid()
        time.sleep(0.05)
        return i

    with closing(parallel.map_blocks(fn, range(40), 0, workers=2)) as it:
        assert next(it) == 0
    started = {int(p) for p in pids if p}
    assert started and all(process_gone(p) for p in started)
    assert np.count_nonzero(pids) <= 2 * (parallel.QUEUED + 1)  # the others never ran


def test_without_fork_the_blocks_run_on_threads(monkeypatch):
    import threading

    monkeypatch.setattr(parallel, "can_fork", lambda: False)
    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    out = list(parallel.map_blocks(lambda i: (i, threading.current_thread().name), range(9), 0, 2))
    assert [i for i, _ in out] == list(range(9))
    assert all(name.startswith("rmp-map") for _, name in out)


def test_small_maps_stay_in_this_process(monkeypatch):
    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    assert parallel.block_workers(10, parallel.PARALLEL_MIN_STATES - 1) == 1
    assert parallel.block_workers(10, parallel.PARALLEL_MIN_STATES) == 2
    assert parallel.block_workers(1, parallel.PARALLEL_MIN_STATES) == 1
    monkeypatch.setenv(parallel.THREADS_ENV, "1")
    assert parallel.block_workers(10, 10**8) == 1
    assert list(parallel.map_blocks(lambda i: os.getpid(), range(3), 10**8)) == [os.getpid()] * 3


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(p) for p in text.split()]


def _start_alone(*args, env):
    """``rmp plan ARGS`` in a session of its own (its process group gets the signals a
    terminal's Ctrl-C sends), with the ending signals at their default."""
    import subprocess
    import sys

    def default_signals():
        for signum in (signal.SIGINT, signal.SIGHUP, signal.SIGTERM):
            signal.signal(signum, signal.SIG_DFL)

    cmd = [sys.executable, "-c", "from rmp.cli import main; main()", "plan", *map(str, args)]
    pipe = subprocess.PIPE
    return subprocess.Popen(cmd, stdout=pipe, stderr=pipe, text=True, env=env,
                            start_new_session=True, preexec_fn=default_signals)  # fmt: skip


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs /proc")
@pytest.mark.parametrize(
    ("signum", "group"),
    [(signal.SIGINT, True), (signal.SIGINT, False), (signal.SIGTERM, False)],
    ids=["Ctrl-C", "SIGINT", "SIGTERM"],
)
def test_a_signal_while_the_workers_compute_ends_them_and_the_run(tmp_path, signum, group):
    """A run stopped while its map is computed in worker processes (the signal sent to the
    run, or to its whole process group as Ctrl-C does) ends them (none is left running) and
    exits as any stopped run: 128 + signum, one line, no output folder."""
    import sys

    from conftest import REPO

    sys.path.insert(0, str(REPO / "benchmarks"))
    from _jobgen import write_polygon_job

    job = write_polygon_job(tmp_path / "poly", "poly", 40, 300.0)  # 1.4 M states
    env = {**os.environ, parallel.THREADS_ENV: "2"}
    args = (job, "--out", tmp_path / "out", "--no-plots", "--planner", "grid")
    proc = _start_alone(*args, env=env)
    end = time.monotonic() + 120
    workers: list[int] = []
    while len(workers) < 2 and time.monotonic() < end and proc.poll() is None:
        workers = _children(proc.pid)
        time.sleep(0.005)
    assert len(workers) >= 2, "the map was not computed in worker processes"
    time.sleep(0.05)
    (os.killpg if group else os.kill)(proc.pid, signum)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signum, stderr
    assert stderr.splitlines()[-1] == f"error: interrupted by {signal.Signals(signum).name}"
    assert "Traceback" not in stderr
    assert not (tmp_path / "out").exists()
    assert all(process_gone(p) for p in workers)
