"""Run ``rmp plan`` over one or several jobs and report: rich tables on stderr, JSON on stdout."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from rich.console import Console

from rmp.batch import JobOutcome, run_many, worst_exit_code
from rmp.console import batch_table, job_table, print_error, print_warning
from rmp.errors import EXIT_BAD_INPUT, RmpError
from rmp.filenames import same_folder_key
from rmp.job import read_job_element
from rmp.settings import PlanOptions


def _json_line(record: dict) -> str:
    return json.dumps(record, sort_keys=True, separators=(", ", ": "))


def _job_name(path: Path) -> str | None:
    """The job's name (its output folder) from the job file alone; None if it cannot be read."""
    try:
        return read_job_element(Path(path))[1]
    except (RmpError, OSError, ValueError, TypeError):
        return None


def duplicate_names(jobs: list[Path]) -> dict[int, Path]:
    """Jobs whose name an earlier job of the batch already has: {index of later job: first job}."""
    first: dict[str, Path] = {}
    dup: dict[int, Path] = {}
    for i, job in enumerate(jobs):
        name = _job_name(job)
        if name is None:
            continue
        key = same_folder_key(name)  # Part and part share a folder on Windows and macOS
        if key in first:
            dup[i] = first[key]
        else:
            first[key] = job
    return dup


def run_jobs(
    jobs: list[Path],
    out: Path | None,
    options: PlanOptions,
    workers: int,
    json_out: bool,
    quiet: bool,
) -> int:
    """Plan every job and report; returns the exit code (the worst of the jobs)."""

    err = Console(stderr=True, highlight=False)
    if len(jobs) == 1:
        from rmp.pipeline import plan_job

        bars = (lambda name: Progress(True, name)) if options.progress else None
        summary, _ = plan_job(
            jobs[0], out, options, progress=bars
        )  # RmpError → one line in rmp.cli.main
        for warning in summary.get("warnings", []):
            print_warning(warning)
        if json_out:
            sys.stdout.write(_json_line(summary) + "\n")
        if not quiet:
            err.print(job_table(summary))
        return 0

    parent = out if out is not None else Path("build")
    outcomes: list[JobOutcome] = []
    duplicates = duplicate_names(jobs)
    todo = [i for i in range(len(jobs)) if i not in duplicates]
    pending: dict[int, JobOutcome] = {}
    next_line = 0

    def done(outcome: JobOutcome) -> None:
        # errors at once; JSON Lines in the order of the jobs on the command line
        nonlocal next_line
        if outcome.error:
            print_error(outcome.error)
        pending[outcome.index] = outcome
        while next_line in pending:
            if json_out:
                sys.stdout.write(_json_line(pending[next_line].record()) + "\n")
                sys.stdout.flush()
            next_line += 1

    early = []
    for i, other in duplicates.items():
        outcome = JobOutcome(
            str(jobs[i]),
            EXIT_BAD_INPUT,
            None,
            f"{jobs[i]}: job name is also the name of {other}; each job of a batch needs its "
            "own name (it names the output folder)",
            index=i,
        )
        early.append(outcome)
        done(outcome)

    def done_mapped(outcome: JobOutcome) -> None:
        outcome.index = todo[outcome.index]
        done(outcome)

    job_files = [str(jobs[i]) for i in todo]
    out_parents = [str(parent)] * len(job_files)
    if options.progress:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

        with Progress(
            "[progress.description]{task.description}",
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=err,
            transient=True,
        ) as bar:
            task = bar.add_task("planning jobs", total=len(job_files))

            def done_with_bar(outcome: JobOutcome) -> None:
                bar.advance(task)
                done_mapped(outcome)

            outcomes = run_many(job_files, out_parents, options, workers, done_with_bar)
    else:
        outcomes = run_many(job_files, out_parents, options, workers, done_mapped)
    outcomes = early + outcomes
    if not quiet:
        good = [o.summary for o in outcomes if o.exit_code == 0]
        if good:
            err.print(batch_table(good, title=f"rmp plan: {len(good)} of {len(jobs)} jobs"))
        failed = len(outcomes) - len(good)
        if failed:
            err.print(f"{failed} of {len(jobs)} jobs failed", style="bold red")
    return worst_exit_code(o.exit_code for o in outcomes)
