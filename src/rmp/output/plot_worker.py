"""Plots drawn beside the run: a child process imports matplotlib while the cost map and the
plan are computed, then draws the PNGs and ``scene.glb`` as soon as their data exist.

The child has two lanes: after importing matplotlib it forks once, and each of the two
processes serves the calls sent on its own pipe, so ``costmap.png`` (sent when the plan is made) and
``deviation.png`` (sent with the motion) are drawn at the same time on a 2-core machine. Every
call returns the file's bytes, which the run writes into its atomic output folder itself: the
plotting processes write no file, and the outputs are the same bytes as drawn in the run's
own process (the same functions on the same data).

Started by :func:`started_early` or :func:`plot_worker` where ``fork`` exists, the run may use
two threads (:func:`rmp.threads.worker_threads`) and is not a batch worker
(:func:`worker_wanted`): otherwise the plots are drawn in this process. A failure of a lane (an
exception, or the process dying) is raised by :meth:`Ticket.result`, inside the run's atomic
output folder, so no output is left behind.
"""

from __future__ import annotations

import importlib
import os
import queue
import signal
import sys
import threading
import traceback
from collections.abc import Iterator
from contextlib import contextmanager

#: The drawing functions a worker may be asked to run: name → its module in rmp.output.
CALLS = {"costmap_png": "plots", "deviation_png": "plots", "scene_glb": "scene"}
PLOTS = tuple(CALLS)
#: Lanes of a worker: processes drawing at the same time.
LANES = 2


def _serve(conns, parent_ends, second_pid) -> None:
    """The child: import the plots, fork the second lane, then each lane runs the
    batches of calls received on its pipe and replies with their results. A lane ends when
    the parent says so or its end of the pipe closes (the parent died)."""
    for end in parent_ends:  # else a pipe stays open after the parent's death
        end.close()
    for signum in (signal.SIGINT, signal.SIGTERM):  # the parent ends the run, not the child
        signal.signal(signum, signal.SIG_DFL)
    from rmp.output import plots

    del plots  # matplotlib imported while the run computes
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    lane = 1 if pid == 0 else 0
    conns[1 - lane].close()
    if lane == 0:
        second_pid.value = pid
    _lane(conns[lane])
    if lane == 1:
        os._exit(0)  # the fork is no multiprocessing process: no exit handlers
    os.waitpid(pid, 0)


def _lane(conn) -> None:
    """Run each batch of calls received on ``conn``; reply ``("ok", results)`` or
    ``("error", message, traceback text)`` per batch, until None or the pipe's end. A call's
    module is imported when first called (the scene's by the lane that writes it)."""
    while True:
        try:
            calls = conn.recv()
        except (EOFError, OSError):
            return
        if calls is None:
            return
        try:
            results = [drawing_function(name)(*a, **kw) for name, a, kw in calls]
            conn.send(("ok", results))
        except BaseException as exc:  # the parent raises it (the traceback with RMP_DEBUG=1)
            detail = traceback.format_exc(limit=8) if os.environ.get("RMP_DEBUG") == "1" else ""
            try:
                conn.send(("error", f"{type(exc).__name__}: {exc}", detail))
            except OSError:
                return


def drawing_function(name: str):
    """The drawing function ``name`` of :data:`CALLS`."""
    return getattr(importlib.import_module(f"rmp.output.{CALLS[name]}"), name)


class Ticket:
    """A batch of calls submitted to a :class:`PlotWorker`; :meth:`result` waits for it."""

    def __init__(self, worker: PlotWorker, lane: int, index: int) -> None:
        self._worker, self.lane, self._index = worker, lane, index

    def result(self) -> list:
        """The results of the batch's calls (bytes); RuntimeError if the lane failed."""
        return self._worker._result(self.lane, self._index)


class PlotWorker:
    """A child process drawing plots: :meth:`submit` the calls, then :meth:`Ticket.result`.

    A thread per lane sends the batches, so a run never waits for a child still importing."""

    def __init__(self) -> None:
        for stream in (sys.stdout, sys.stderr):  # the child must not write them out again
            if stream is not None:
                stream.flush()
        import multiprocessing

        ctx = multiprocessing.get_context("fork")
        pipes = [ctx.Pipe() for _ in range(LANES)]
        self._conns = [parent for parent, _ in pipes]
        self._second = ctx.Value("i", 0, lock=False)
        children = [child for _, child in pipes]
        self._proc = ctx.Process(
            target=_serve, args=(children, self._conns, self._second), daemon=True,
            name="rmp-plots",
        )  # fmt: skip
        self._proc.start()
        for child in children:
            child.close()
        self._senders: list[threading.Thread | None] = [None] * LANES
        self._outbox = [queue.Queue() for _ in range(LANES)]
        self._submitted = [0] * LANES
        self._replies: list[list] = [[] for _ in range(LANES)]
        self._failed = False  # a lane ended or raised: close() ends the child at once

    def submit(self, calls: list[tuple[str, tuple, dict]], lane: int = 0) -> Ticket:
        """Send ``calls``, each ``(name in PLOTS, args, kwargs)``, to ``lane`` (in the order
        submitted, by the lane's sending thread)."""
        if any(name not in PLOTS for name, _, _ in calls):
            raise ValueError(f"a plot worker runs only {', '.join(PLOTS)}")
        if self._senders[lane] is None:
            self._senders[lane] = threading.Thread(
                target=self._send, args=(lane,), daemon=True, name=f"rmp-plots-send-{lane}"
            )  # fmt: skip
            self._senders[lane].start()
        self._outbox[lane].put(calls)
        self._submitted[lane] += 1
        return Ticket(self, lane, self._submitted[lane] - 1)

    def _send(self, lane: int) -> None:
        """The sending thread of ``lane``: each batch in turn, then the None that ends it."""
        while True:
            calls = self._outbox[lane].get()
            try:
                self._conns[lane].send(calls)
            except OSError:  # the child is gone (a broken pipe): the reply's receipt says so
                return
            if calls is None:
                return

    def _result(self, lane: int, index: int) -> list:
        """The reply to batch ``index`` of ``lane`` (receiving the replies before it)."""
        replies = self._replies[lane]
        while len(replies) <= index:
            try:
                replies.append(self._conns[lane].recv())
            except (EOFError, OSError):
                self._failed = True
                self._proc.join(1.0)
                code = self._proc.exitcode if lane == 0 else None  # lane 1: not our child
                known = "" if code is None else f" (exit code {code})"
                raise RuntimeError(f"the plotting process ended unexpectedly{known}") from None
        reply = replies[index]
        if reply[0] != "ok":
            self._failed = True
            _, message, detail = reply
            if detail:
                sys.stderr.write(detail)
            raise RuntimeError(f"plotting failed in the plotting process: {message}")
        return reply[1]

    def _pending(self) -> bool:
        return any(len(r) < n for r, n in zip(self._replies, self._submitted, strict=True))

    def close(self) -> None:
        """End the lanes (at once when one is still drawing or failed: the run has failed)."""
        if (self._pending() or self._failed) and self._proc.is_alive():
            if self._second.value:  # the child reaps its fork: the pid is still that fork's
                _kill(self._second.value)
            self._proc.terminate()
        else:
            for lane, conn in enumerate(self._conns):
                if self._senders[lane] is not None:
                    self._outbox[lane].put(None)
                    self._senders[lane].join(5.0)
                    continue
                try:
                    conn.send(None)
                except OSError:
                    pass
        self._proc.join(5.0)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join()
        for conn in self._conns:
            conn.close()


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except OSError:
        pass


def worker_wanted(plots: bool) -> bool:
    """True when a run with ``plots`` should draw them in a :class:`PlotWorker`: two threads
    allowed, ``fork`` available, not a batch worker (whose siblings use the other cores).

    The machine's load is not asked: the plotting process does the imports and the drawing the
    run would do itself (the same CPU time, plus a fork and the data sent), so on a busy
    machine it costs little, and wherever a core is free it draws beside the run."""
    if not plots:
        return False
    import multiprocessing

    from rmp.threads import worker_threads

    if "fork" not in multiprocessing.get_all_start_methods():
        return False
    if multiprocessing.current_process().daemon:  # a batch worker may not start processes
        return False
    return worker_threads() >= 2


#: The worker :func:`started_early` started, until a run takes it (:func:`plot_worker`).
_early: list[PlotWorker] = []


@contextmanager
def started_early(plots: bool) -> Iterator[None]:
    """Start the plotting process now, at the start of a command that will plan one job with
    ``plots`` (when :func:`worker_wanted`): it imports matplotlib while the run imports and
    computes. The run's :func:`plot_worker` takes it; one no run took is ended here."""
    if plots and not _early and worker_wanted(True):
        _early.append(PlotWorker())
    try:
        yield
    finally:
        while _early:
            _early.pop().close()


@contextmanager
def plot_worker(plots: bool) -> Iterator[PlotWorker | None]:
    """A :class:`PlotWorker` for the run (None where plots are drawn in this process): the one
    :func:`started_early`, else a new one."""
    worker = _early.pop() if _early else None
    if worker is None and worker_wanted(plots):
        worker = PlotWorker()
    elif worker is not None and not plots:
        worker.close()
        worker = None
    try:
        yield worker
    finally:
        if worker is not None:
            worker.close()
