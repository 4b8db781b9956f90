"""The plotting process's two lanes and its early start: each lane is its own process, replies
come in the order the batches were sent, a lane's failure is an internal error, and the
process started with the command is the one the run draws with (or is ended when no run
takes it)."""

from __future__ import annotations

import multiprocessing
import os

import pytest
from conftest import PAPER_JOB

from rmp.output import plot_worker, plots
from rmp.threads import THREADS_ENV

pytestmark = pytest.mark.skipif(
    "fork" not in multiprocessing.get_all_start_methods(), reason="needs fork"
)


@pytest.fixture(autouse=True)
def _two_threads(monkeypatch):
    """The tests need the worker: two threads allowed."""
    monkeypatch.setenv(THREADS_ENV, "2")


def _pid_and(*args, **kwargs) -> bytes:
    """A drawing call that says which process ran it and what it was given."""
    return f"{os.getpid()} {args}".encode()


def test_lanes_are_two_processes_replying_in_order(monkeypatch):
    monkeypatch.setattr(plots, "costmap_png", _pid_and)  # the forked child inherits it
    worker = plot_worker.PlotWorker()
    try:
        tickets = [worker.submit([("costmap_png", (i,), {})], lane=i % 2) for i in range(6)]
        replies = [t.result()[0].decode().split(" ", 1) for t in reversed(tickets)][::-1]
    finally:
        worker.close()
    pids = [int(pid) for pid, _ in replies]
    assert [text for _, text in replies] == [f"({i},)" for i in range(6)]
    assert len(set(pids[0::2])) == 1 and len(set(pids[1::2])) == 1
    assert pids[0] != pids[1] and os.getpid() not in pids
    assert not worker._proc.is_alive()


def test_a_batch_of_calls_returns_each_result(monkeypatch):
    monkeypatch.setattr(plots, "costmap_png", _pid_and)
    monkeypatch.setattr(plots, "deviation_png", lambda *a, **k: b"second")
    worker = plot_worker.PlotWorker()
    try:
        ticket = worker.submit([("costmap_png", ("a",), {}), ("deviation_png", (), {})], lane=1)
        first, second = ticket.result()
    finally:
        worker.close()
    assert first.endswith(b"('a',)") and second == b"second"


def test_a_dying_second_lane_is_an_internal_error(cli, tmp_path, monkeypatch):
    def die(*args, **kwargs):
        os._exit(9)

    monkeypatch.setattr(plots, "deviation_png", die)  # deviation.png: lane 1, the fork
    res = cli("plan", PAPER_JOB, "--out", tmp_path / "out", "--planner", "grid", "--quiet")
    assert res.returncode == 1
    assert "plotting process ended unexpectedly" in res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()
    assert not multiprocessing.active_children()


def test_the_run_draws_with_the_process_started_with_the_command(cli, tmp_path, monkeypatch):
    import rmp.pipeline as pipeline

    events = []
    real_init, real_load = plot_worker.PlotWorker.__init__, pipeline.load_job

    def init(self):
        events.append("worker")
        real_init(self)

    def load(*args, **kwargs):
        events.append("job")
        return real_load(*args, **kwargs)

    monkeypatch.setattr(plot_worker.PlotWorker, "__init__", init)
    monkeypatch.setattr(pipeline, "load_job", load)
    res = cli("plan", PAPER_JOB, "--out", tmp_path / "out", "--planner", "grid", "--quiet")
    assert res.returncode == 0, res.stderr
    assert events == ["worker", "job"]  # one process, started before the job is read
    for name in ("costmap.png", "deviation.png", "scene.glb"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    assert not plot_worker._early and not multiprocessing.active_children()


def test_a_process_no_run_takes_is_ended(cli, tmp_path):
    res = cli("plan", tmp_path / "missing.aml", "--out", tmp_path / "out", "--quiet")
    assert res.returncode == 2
    assert not plot_worker._early and not multiprocessing.active_children()
    assert not (tmp_path / "out").exists()


def test_no_process_without_plots_or_for_a_batch(cli, tmp_path, monkeypatch):
    started = []
    monkeypatch.setattr(plot_worker.PlotWorker, "__init__", lambda self: started.append(1))
    with plot_worker.started_early(False):
        assert not plot_worker._early
    res = cli("plan", PAPER_JOB, "--out", tmp_path / "a", "--planner", "grid", "--quiet",
              "--no-plots")  # fmt: skip
    assert res.returncode == 0 and not started
