"""Plots (and scene.glb) drawn by a plotting process: the same pixels and bytes as drawn in the
run's own process, and a failure of that process is an internal error that leaves no output
behind."""

from __future__ import annotations

import multiprocessing
import os

import numpy as np
import pytest
from conftest import PAPER_JOB
from PIL import Image

from rmp.output import plot_worker, plots
from rmp.rmpspace.parallel import THREADS_ENV

pytestmark = pytest.mark.skipif(
    "fork" not in __import__("multiprocessing").get_all_start_methods(), reason="needs fork"
)


def _plan(cli, out, threads: str):
    os.environ[THREADS_ENV] = threads
    try:
        return cli("plan", PAPER_JOB, "--out", out, "--planner", "grid", "--quiet")
    finally:
        del os.environ[THREADS_ENV]


def _pixels(path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGBA"))


class _Daemon:
    daemon = True


def test_worker_is_used_only_with_two_threads_and_plots(monkeypatch):
    monkeypatch.setenv(THREADS_ENV, "2")
    assert plot_worker.worker_wanted(True)
    assert not plot_worker.worker_wanted(False)
    monkeypatch.setenv(THREADS_ENV, "1")
    assert not plot_worker.worker_wanted(True)
    monkeypatch.setattr(multiprocessing, "current_process", lambda: _Daemon())  # a batch worker
    monkeypatch.setenv(THREADS_ENV, "2")
    assert not plot_worker.worker_wanted(True)


def test_plots_of_the_worker_equal_plots_drawn_in_process(cli, tmp_path, monkeypatch):
    started = []
    real_init = plot_worker.PlotWorker.__init__

    def init(self):
        started.append(True)
        real_init(self)

    monkeypatch.setattr(plot_worker.PlotWorker, "__init__", init)
    assert _plan(cli, tmp_path / "inline", "1").returncode == 0
    assert not started
    assert _plan(cli, tmp_path / "worker", "2").returncode == 0
    assert started
    for name in ("costmap.png", "deviation.png"):
        a, b = _pixels(tmp_path / "inline" / name), _pixels(tmp_path / "worker" / name)
        assert a.shape == b.shape and np.array_equal(a, b), name
    for name in ("costmap.csv", "path.csv", "paper_square.src", "scene.glb"):  # scene: the child
        assert (tmp_path / "inline" / name).read_bytes() == (
            tmp_path / "worker" / name
        ).read_bytes()


def test_a_failing_plot_is_an_internal_error_without_outputs(cli, tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise ValueError("no ink")

    monkeypatch.setattr(plots, "deviation_png", broken)  # the forked child inherits it
    res = _plan(cli, tmp_path / "out", "2")
    assert res.returncode == 1
    assert "plotting failed in the plotting process: ValueError: no ink" in res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()
    assert not list(tmp_path.glob(".out*")), "no temporary folder left"


def test_a_dying_plot_process_is_an_internal_error(cli, tmp_path, monkeypatch):
    def die(*args, **kwargs):
        os._exit(9)

    monkeypatch.setattr(plots, "costmap_png", die)
    res = _plan(cli, tmp_path / "out", "2")
    assert res.returncode == 1
    assert "plotting process ended unexpectedly" in res.stderr
    assert not (tmp_path / "out").exists()


def test_worker_refuses_other_calls():
    worker = plot_worker.PlotWorker()
    try:
        with pytest.raises(ValueError, match="runs only"):
            worker.submit([("savefig", (), {})])
    finally:
        worker.close()
    assert not worker._proc.is_alive()
