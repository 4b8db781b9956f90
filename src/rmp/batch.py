"""Plan several jobs, each in its own worker process.

OMPL's random generator is process-global and can be seeded only before the first sample, so a
job's seed reproduces its plan only in a fresh process: every job of a batch runs in a new process
(``max_tasks_per_child=1``), whatever the number of workers, and a batch run gives the same files
as planning each job alone. The batch's exit code is the worst of its jobs: bad input (2) and
infeasible (3) outrank success (0), an internal error is 1; a failing job does not stop the others.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from rmp.errors import EXIT_BAD_INPUT, EXIT_INFEASIBLE, EXIT_INTERNAL, EXIT_OK, RmpError
from rmp.settings import PlanOptions

#: Ranking of exit codes for "the worst of the jobs": infeasible and bad input outrank success.
_SEVERITY = {EXIT_OK: 0, EXIT_INFEASIBLE: 1, EXIT_BAD_INPUT: 2, EXIT_INTERNAL: 3}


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
        if _SEVERITY.get(code, 3) > _SEVERITY.get(worst, 3):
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
        return JobOutcome(job_file, exc.exit_code, out_dir, exc.one_line())
    except Exception as exc:  # noqa: BLE001 - reported as an internal error of this job
        return JobOutcome(
            job_file, EXIT_INTERNAL, out_dir, f"internal error: {type(exc).__name__}: {exc}"
        )


def run_many(
    job_files: list[str],
    out_parents: list[str | None],
    options: PlanOptions,
    workers: int,
    on_done=None,
) -> list[JobOutcome]:
    """Plan ``job_files`` in fresh worker processes, at most ``workers`` at a time.

    Returns the outcomes in the order of ``job_files``; ``on_done(outcome)`` is called as each
    job finishes.
    """
    ctx = multiprocessing.get_context("spawn")
    outcomes: list[JobOutcome | None] = [None] * len(job_files)
    with ProcessPoolExecutor(
        max_workers=max(1, workers), mp_context=ctx, max_tasks_per_child=1
    ) as pool:
        futures = {
            pool.submit(run_one, job, out, options): i
            for i, (job, out) in enumerate(zip(job_files, out_parents, strict=True))
        }
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - a worker that died (e.g. a crash)
                outcome = JobOutcome(
                    job_files[i],
                    EXIT_INTERNAL,
                    None,
                    f"internal error: worker process failed: {exc}",
                )
            outcome.index = i
            outcomes[i] = outcome
            if on_done is not None:
                on_done(outcome)
    return [o for o in outcomes if o is not None]
