"""Plan several jobs, each in its own worker process.

OMPL's random generator is process-global and can be seeded only before the first sample, so a
job's seed reproduces its plan only in a fresh process: every job of a batch runs in a new process,
whatever the number of workers, and a batch run gives the same files as planning each job alone.
The batch's exit code is the worst of its jobs: infeasible (3), bad input (2), environment error
(4) and internal error (1) outrank success, in that order; a failing job does not stop the others.

A worker that dies (killed, a crash in a native library) fails only its own job: exit 1 for it,
one line naming the job file and the signal. When the batch itself is ended by SIGINT, SIGTERM or
SIGHUP the running workers get SIGTERM and end like an interrupted single run (their temporary
folders removed, their job folders unchanged) before the signal ends the batch.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections import deque
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from pathlib import Path

from rmp.errors import (
    EXIT_BAD_INPUT,
    EXIT_ENVIRONMENT,
    EXIT_INFEASIBLE,
    EXIT_INTERNAL,
    EXIT_OK,
    EXIT_SIGNAL_BASE,
    RmpError,
    environment_fault,
)
from rmp.settings import PlanOptions

#: Ranking of exit codes for "the worst of the jobs": infeasible and bad input outrank success.
_SEVERITY = {
    EXIT_OK: 0,
    EXIT_INFEASIBLE: 1,
    EXIT_BAD_INPUT: 2,
    EXIT_ENVIRONMENT: 3,
    EXIT_INTERNAL: 4,
}

#: Seconds a stopped worker gets to remove its temporary folder before it is killed.
STOP_GRACE_S = 10.0

#: Test hook: a worker whose job file is this path crashes before planning (``RMP_TEST_CRASH_HOW``
#: ``kill``, the default, sends itself SIGKILL; ``segv`` makes a real segmentation fault).
CRASH_HOOK = "RMP_TEST_CRASH_JOB"


@dataclass
class JobOutcome:
    """What happened to one job of a run."""

    job_file: str
    exit_code: int
    out_dir: str | None = None
    error: str | None = None
    summary: dict = field(default_factory=dict)
    index: int = -1

    def record(self) -> dict:
        """The JSON Lines record of this job (summary keys plus the outcome)."""
        rec = dict(self.summary)
        rec.update(job_file=self.job_file, exit_code=self.exit_code, out_dir=self.out_dir)
        if self.error is not None:
            rec["error"] = self.error
        return rec


def worst_exit_code(codes) -> int:
    """The batch's exit code: the most severe of the jobs' codes (0 for no jobs)."""
    worst = EXIT_OK
    for code in codes:
        if _SEVERITY.get(code, 4) > _SEVERITY.get(worst, 4):
            worst = code
    return worst


def run_one(job_file: str, out_parent: str | None, options: PlanOptions) -> JobOutcome:
    """Plan one job in this process into ``out_parent/<job name>/``; never raises."""
    from rmp.pipeline import plan_job

    out_dir = None
    try:
        summary, written_dir = plan_job(
            Path(job_file),
            None,
            options,
            out_parent=None if out_parent is None else Path(out_parent),
        )
        return JobOutcome(job_file, EXIT_OK, str(written_dir), None, summary)
    except RmpError as exc:
        return JobOutcome(job_file, exc.exit_code, out_dir, exc.at(job_file).one_line())
    except OSError as exc:  # the machine failed (disk, permissions, a file gone)
        fault = environment_fault(exc, None).at(job_file)
        return JobOutcome(job_file, fault.exit_code, out_dir, fault.one_line())
    except Exception as exc:  # noqa: BLE001 - reported as an internal error of this job
        return JobOutcome(
            job_file, EXIT_INTERNAL, out_dir, f"internal error: {type(exc).__name__}: {exc}"
        )


def _crash_if_asked(job_file: str) -> None:
    """The test hook :data:`CRASH_HOOK`: die here, for real, when this is the job it names."""
    if os.environ.get(CRASH_HOOK) != job_file:
        return
    if os.environ.get("RMP_TEST_CRASH_HOW") == "segv":
        import faulthandler

        faulthandler.disable()
        faulthandler._sigsegv()
    os.kill(os.getpid(), getattr(signal, "SIGKILL", signal.SIGTERM))


def _worker(
    conn, job_file: str, out_parent: str | None, options: PlanOptions, threads: int = 1
) -> None:
    """Body of a worker process: plan one job on ``threads`` threads (``RMP_THREADS``), send
    its :class:`JobOutcome`, exit."""
    from rmp.rmpspace.parallel import THREADS_ENV
    from rmp.signals import signals_end_run

    os.environ[THREADS_ENV] = str(threads)
    try:
        with signals_end_run():
            _crash_if_asked(job_file)
            conn.send(run_one(job_file, out_parent, options))
    except KeyboardInterrupt as exc:  # stopped: the temporary folder is already removed
        sys.exit(EXIT_SIGNAL_BASE + getattr(exc, "signum", signal.SIGINT))
    finally:
        conn.close()


def _died(job_file: str, exitcode: int | None) -> JobOutcome:
    """The outcome of a job whose worker ended without sending one."""
    from rmp.signals import signal_name

    how = (
        f"was killed by {signal_name(-exitcode)}"
        if exitcode is not None and exitcode < 0
        else f"exited with code {exitcode} without a result"
    )
    return JobOutcome(job_file, EXIT_INTERNAL, None, f"{job_file}: worker process {how}")


def _collect(proc, conn, job_file: str) -> JobOutcome:
    """The outcome a finished worker sent, or a failure if it died first (joins the worker)."""
    outcome = None
    try:
        if conn.poll():
            outcome = conn.recv()
    except (EOFError, OSError):
        outcome = None
    conn.close()
    proc.join()
    return outcome if isinstance(outcome, JobOutcome) else _died(job_file, proc.exitcode)


def _stop(running: dict) -> None:
    """SIGTERM every running worker, wait up to :data:`STOP_GRACE_S`, then kill what is left."""
    for proc, _ in running.values():
        if proc.is_alive():
            proc.terminate()
    for proc, conn in running.values():
        proc.join(STOP_GRACE_S)
        if proc.is_alive():
            proc.kill()
            proc.join()
        conn.close()


def run_many(
    job_files: list[str],
    out_parents: list[str | None],
    options: PlanOptions,
    workers: int,
    on_done=None,
) -> list[JobOutcome]:
    """Plan ``job_files`` in fresh worker processes, at most ``workers`` at a time.

    Returns the outcomes in the order of ``job_files``; ``on_done(outcome)`` is called as each
    job finishes. A worker that dies gives its job exit code 1; the others go on. An exception in
    this process (Ctrl-C, SIGTERM) stops the running workers and is raised again.
    """
    from rmp.rmpspace.parallel import worker_threads
    from rmp.signals import deferred

    threads = max(1, worker_threads() // max(1, workers))  # the workers share the cores
    ctx = multiprocessing.get_context("spawn")
    outcomes: list[JobOutcome | None] = [None] * len(job_files)
    todo = deque(range(len(job_files)))
    running: dict[int, tuple] = {}
    try:
        while todo or running:
            while todo and len(running) < max(1, workers):
                i = todo.popleft()
                recv, send = ctx.Pipe(duplex=False)
                args = (send, job_files[i], out_parents[i], options, threads)
                proc = ctx.Process(target=_worker, args=args, daemon=True)
                proc.start()
                send.close()
                running[i] = (proc, recv)
            ready = set(
                wait([c for _, c in running.values()] + [p.sentinel for p, _ in running.values()])
            )
            for i, (proc, conn) in list(running.items()):
                if conn not in ready and proc.sentinel not in ready:
                    continue
                del running[i]
                outcome = _collect(proc, conn, job_files[i])
                outcome.index = i
                outcomes[i] = outcome
                if on_done is not None:
                    on_done(outcome)
    except BaseException:
        with deferred():
            _stop(running)
        raise
    return [o for o in outcomes if o is not None]
