"""Run ``rmp plan`` over one or several jobs and report: rich tables on stderr, JSON on stdout."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from rmp.console import Progress, batch_table, job_table, print_error, print_warning, stderr_console
from rmp.errors import EXIT_BAD_INPUT, RmpError
from rmp.filenames import same_folder_key
from rmp.job import read_job_element
from rmp.planner_choice import AUTO
from rmp.settings import PlanOptions

if TYPE_CHECKING:  # pragma: no cover - types only
    from rmp.batch import JobOutcome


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
    err = None if quiet else stderr_console()  # progress bars need not quiet too
    if len(jobs) == 1:
        return _run_single(jobs[0], out, options, json_out, quiet, err)
    from rmp.batch import worst_exit_code

    lines = _OrderedReport(json_out)
    duplicates = duplicate_names(jobs)
    early = [_duplicate_outcome(jobs, i, other) for i, other in duplicates.items()]
    for outcome in early:
        lines.done(outcome)
    todo = [i for i in range(len(jobs)) if i not in duplicates]
    outcomes = early + _run_batch(jobs, todo, out, options, workers, lines, err)
    if not quiet:
        _print_batch_table(outcomes, len(jobs), err)
    return worst_exit_code(o.exit_code for o in outcomes)


def print_planner_notice(requested: str) -> None:
    """The warning that ``auto`` plans with the grid optimum for want of OMPL (none when T-RRT
    is available); an InputError for ``trrt`` without OMPL. The first call imports OMPL."""
    from rmp.planner_choice import choose_planner

    notice = choose_planner(requested).notice()
    if notice is not None:
        print_warning(notice)


def _run_single(job: Path, out, options: PlanOptions, json_out: bool, quiet: bool, err) -> int:
    """One job in this process; an RmpError reaches ``rmp.cli.main`` (one line, its exit code).
    The planner notice of ``auto`` comes once the run has chosen the planner (it imports OMPL
    while the cost map is computed)."""
    from rmp.pipeline import plan_job

    bars = (lambda name: Progress(True, name)) if options.progress else None
    try:
        summary, _ = plan_job(job, out, options, progress=bars)
    except RmpError:
        if options.planner == AUTO:
            print_planner_notice(AUTO)
        raise
    if options.planner == AUTO:
        print_planner_notice(AUTO)
    for warning in summary.get("warnings", []):
        print_warning(warning)
    if json_out:
        sys.stdout.write(_json_line(summary) + "\n")
    if not quiet:
        err.print(job_table(summary))
    return 0


class _OrderedReport:
    """Errors as soon as a job ends; JSON Lines in the order of the jobs on the command line."""

    def __init__(self, json_out: bool):
        self.json_out = json_out
        self.pending: dict[int, JobOutcome] = {}
        self.next_line = 0

    def done(self, outcome: JobOutcome) -> None:
        if outcome.error:
            print_error(outcome.error)
        self.pending[outcome.index] = outcome
        while self.next_line in self.pending:
            if self.json_out:
                sys.stdout.write(_json_line(self.pending[self.next_line].record()) + "\n")
                sys.stdout.flush()
            self.next_line += 1


def _duplicate_outcome(jobs: list[Path], i: int, other: Path) -> JobOutcome:
    from rmp.batch import JobOutcome

    return JobOutcome(
        str(jobs[i]),
        EXIT_BAD_INPUT,
        None,
        f"{jobs[i]}: job name is also the name of {other}; each job of a batch needs its "
        "own name (it names the output folder)",
        index=i,
    )


def _run_batch(jobs, todo, out, options, workers, lines: _OrderedReport, err) -> list[JobOutcome]:
    """The jobs ``todo`` (indices into ``jobs``) in worker processes, with a progress bar on a
    terminal."""
    from rmp.batch import run_many

    parent = out if out is not None else Path("build")
    job_files = [str(jobs[i]) for i in todo]
    out_parents = [str(parent)] * len(job_files)

    def done_mapped(outcome: JobOutcome) -> None:
        outcome.index = todo[outcome.index]
        lines.done(outcome)

    if not options.progress:
        return run_many(job_files, out_parents, options, workers, done_mapped)
    from rich.progress import BarColumn, MofNCompleteColumn, TimeElapsedColumn
    from rich.progress import Progress as RichProgress

    columns = ("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn())
    with RichProgress(*columns, TimeElapsedColumn(), console=err, transient=True) as bar:
        task = bar.add_task("planning jobs", total=len(job_files))

        def done_with_bar(outcome: JobOutcome) -> None:
            bar.advance(task)
            done_mapped(outcome)

        return run_many(job_files, out_parents, options, workers, done_with_bar)


def _print_batch_table(outcomes: list[JobOutcome], n_jobs: int, err) -> None:
    good = [o.summary for o in outcomes if o.exit_code == 0]
    if good:
        err.print(batch_table(good, title=f"rmp plan: {len(good)} of {n_jobs} jobs"))
    failed = len(outcomes) - len(good)
    if failed:
        err.print(f"{failed} of {n_jobs} jobs failed", style="bold red")
