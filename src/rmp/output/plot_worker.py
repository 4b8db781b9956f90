"""Plots drawn beside the run: a child process imports matplotlib while the cost map and the
plan are computed, then draws the PNGs while the run writes its other files.

Started by :func:`plot_worker` where ``fork`` exists, the run may use two threads
(:func:`rmp.rmpspace.parallel.worker_threads`), is not a batch worker and the machine has a
core idle besides the run's own (:func:`worker_wanted`): otherwise the plots are drawn in this
process. The PNGs are the same either way: the child runs the same drawing
functions (:mod:`rmp.output.plots`) on the same data. A failure of the child (an exception, or
the child dying) is raised by :meth:`PlotWorker.wait`, inside the run's atomic output folder,
so no output is left behind.
"""

from __future__ import annotations

import os
import signal
import sys
import traceback
from collections.abc import Iterator
from contextlib import contextmanager

#: The drawing functions a worker may be asked to run: name → its module in rmp.output.
CALLS = {"plot_costmap": "plots", "plot_deviation": "plots", "write_scene_glb": "scene"}
PLOTS = tuple(CALLS)
#: Idle cores (:func:`idle_cores`) the machine must have, besides this run, for a worker.
IDLE_CORES_NEEDED = 1.0


def _serve(conn, parent_end) -> None:
    """The child: import the plots, then run each batch of calls received; reply per batch.
    It ends when the parent says so or its end of the pipe closes (the parent died)."""
    parent_end.close()  # else the pipe stays open after the parent's death
    for signum in (signal.SIGINT, signal.SIGTERM):  # the parent ends the run, not the child
        signal.signal(signum, signal.SIG_DFL)
    from rmp.output import plots, scene

    modules = {"plots": plots, "scene": scene}
    while True:
        try:
            calls = conn.recv()
        except EOFError:
            return
        if calls is None:
            return
        try:
            for name, args, kwargs in calls:
                getattr(modules[CALLS[name]], name)(*args, **kwargs)
            conn.send(None)
        except BaseException as exc:  # the parent raises it (the traceback with RMP_DEBUG=1)
            detail = traceback.format_exc(limit=8) if os.environ.get("RMP_DEBUG") == "1" else ""
            conn.send((f"{type(exc).__name__}: {exc}", detail))


class PlotWorker:
    """A child process drawing plots: :meth:`submit` the calls, :meth:`wait` for their end."""

    def __init__(self) -> None:
        for stream in (sys.stdout, sys.stderr):  # the child must not write them out again
            if stream is not None:
                stream.flush()
        import multiprocessing

        ctx = multiprocessing.get_context("fork")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(
            target=_serve, args=(child, self._conn), daemon=True, name="rmp-plots"
        )
        self._proc.start()
        child.close()
        self._pending = 0

    def submit(self, calls: list[tuple[str, tuple, dict]]) -> None:
        """Ask the child to run ``calls``, each ``(name in PLOTS, args, kwargs)``."""
        if any(name not in PLOTS for name, _, _ in calls):
            raise ValueError(f"a plot worker runs only {', '.join(PLOTS)}")
        try:
            self._conn.send(calls)
        except OSError:  # the child is gone (a broken pipe): what a reply would have said
            self._ended()
        self._pending += 1

    def wait(self) -> None:
        """Wait until the submitted plots are written; RuntimeError if the child failed."""
        while self._pending:
            self._pending -= 1
            self._receive()

    def _receive(self) -> None:
        """The child's reply to one batch; RuntimeError if it failed."""
        try:
            error = self._conn.recv()
        except (EOFError, OSError):
            self._pending = 0
            self._proc.join(1.0)
            raise RuntimeError(
                f"the plotting process ended unexpectedly (exit code {self._proc.exitcode})"
            ) from None
        if error is not None:  # batches still pending: close() ends the child at once
            message, detail = error
            if detail:
                sys.stderr.write(detail)
            raise RuntimeError(f"plotting failed in the plotting process: {message}")

    def _ended(self):
        """Raise that the child ended unexpectedly (RuntimeError, with its exit code)."""
        self._pending = 0
        self._proc.join(1.0)
        raise RuntimeError(
            f"the plotting process ended unexpectedly (exit code {self._proc.exitcode})"
        ) from None

    def close(self) -> None:
        """End the child (at once when it is still drawing: the run has failed then)."""
        if self._pending and self._proc.is_alive():
            self._proc.terminate()
        else:
            try:
                self._conn.send(None)
            except (BrokenPipeError, OSError):
                pass
        self._proc.join(5.0)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join()
        self._conn.close()


def idle_cores(cores: int) -> float:
    """Cores of ``cores`` the machine leaves idle: ``cores`` minus the 1-minute load average
    (all of them where the load average is unknown)."""
    try:
        return cores - os.getloadavg()[0]
    except (AttributeError, OSError):
        return float(cores)


def worker_wanted(plots: bool) -> bool:
    """True when a run with ``plots`` should draw them in a :class:`PlotWorker`: two threads
    allowed, ``fork`` available, not a batch worker, and a core idle besides the run's own (on
    a saturated machine a second process only adds its start-up)."""
    if not plots:
        return False
    import multiprocessing

    from rmp.rmpspace.parallel import worker_threads

    if "fork" not in multiprocessing.get_all_start_methods():
        return False
    if multiprocessing.current_process().daemon:  # a batch worker may not start processes
        return False
    cores = worker_threads()
    return cores >= 2 and idle_cores(cores) >= IDLE_CORES_NEEDED


@contextmanager
def plot_worker(plots: bool) -> Iterator[PlotWorker | None]:
    """A :class:`PlotWorker` for the run (None where plots are drawn in this process)."""
    worker = PlotWorker() if worker_wanted(plots) else None
    try:
        yield worker
    finally:
        if worker is not None:
            worker.close()
