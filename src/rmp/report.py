"""Run ``rmp plan`` over one or several jobs and report: rich tables on stderr, JSON on stdout."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from rmp.batch import JobOutcome, run_many, worst_exit_code
from rmp.errors import EXIT_BAD_INPUT, RmpError
from rmp.filenames import same_folder_key
from rmp.options import PlanOptions


def _json_line(record: dict) -> str:
    return json.dumps(record, sort_keys=True, separators=(", ", ": "))


def _fmt(value, spec: str = ".4f") -> str:
    return "—" if value is None else format(value, spec)


def job_table(summary: dict) -> Table:
    """One job: the plan beside the baseline (δα = 0) and the grid optimum."""
    plan, base = summary.get("plan", {}), summary.get("baseline", {})
    opt = summary.get("optimum") or {}
    cm = summary.get("costmap", {})
    title = (
        f"{summary.get('job')}: {summary.get('planner')} / {summary.get('objective')}"
        f" → {summary.get('program')}.src"
    )
    table = Table(title=title, title_style="bold", header_style="bold")
    table.add_column("")
    table.add_column("plan", justify="right")
    table.add_column("baseline δα = 0", justify="right")
    table.add_column("grid optimum", justify="right")
    valid = base.get("valid", True)
    table.add_row(
        "mean deviation mm",
        _fmt(plan.get("mean_dev_mm")),
        _fmt(base.get("mean_dev_mm")),
        "",
    )
    table.add_row(
        "max deviation mm", _fmt(plan.get("max_dev_mm")), _fmt(base.get("max_dev_mm")), ""
    )
    table.add_row(
        "mechanical work",
        _fmt(plan.get("mechanical_work")),
        _fmt(base.get("mechanical_work")),
        "",
    )
    table.add_row(
        "objective value",
        _fmt(plan.get("objective_value")),
        "",
        _fmt(opt.get("objective_value")),
    )
    table.add_row("executable", "yes", "yes" if valid else "no", "")
    imp = summary.get("improvement_pct")
    gap = opt.get("gap")
    table.caption = (
        f"improvement over baseline {'—' if imp is None else f'{imp:.1f} %'}; "
        f"gap to optimum {'—' if gap is None else f'{100 * gap:.2f} %'}; "
        f"cost map {cm.get('n_k')} × {cm.get('n_alpha')} in {_fmt(cm.get('seconds'), '.2f')} s, "
        f"plan {_fmt(plan.get('seconds'), '.2f')} s"
    )
    return table


def batch_table(summaries: list[dict], title: str) -> Table:
    """Several jobs: one row each, mean deviation of plan and baseline, improvement, gap."""
    table = Table(title=title, title_style="bold", header_style="bold")
    for name, justify in [
        ("job", "left"),
        ("mean mm", "right"),
        ("base mm", "right"),
        ("better", "right"),
        ("gap", "right"),
        ("time s", "right"),
    ]:
        table.add_column(name, justify=justify)
    for s in summaries:
        plan, base = s.get("plan", {}), s.get("baseline", {})
        gap = (s.get("optimum") or {}).get("gap")
        imp = s.get("improvement_pct")
        seconds = (s.get("costmap", {}).get("seconds") or 0.0) + (plan.get("seconds") or 0.0)
        table.add_row(
            str(s.get("job", "?")),
            _fmt(plan.get("mean_dev_mm"), ".3f"),
            _fmt(base.get("mean_dev_mm"), ".3f") + ("" if base.get("valid", True) else "*"),
            "—" if imp is None else f"{imp:.1f}%",
            "—" if gap is None else f"{100 * gap:.1f}%",
            f"{seconds:.2f}",
        )
    if any(not s.get("baseline", {}).get("valid", True) for s in summaries):
        table.caption = "* baseline (δα = 0) not executable"
    return table


def _job_name(path: Path) -> str | None:
    """The job's name (its output folder) from the job file alone; None if it cannot be read."""
    from rmp.job.loader import read_job_element

    try:
        return read_job_element(Path(path))[1]
    except (RmpError, OSError, ValueError, TypeError):
        return None


def _duplicate_names(jobs: list[Path]) -> dict[int, Path]:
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
    from rmp.cli import print_error, print_warning

    err = Console(stderr=True, highlight=False)
    if len(jobs) == 1:
        from rmp.pipeline import plan_job

        summary, _ = plan_job(jobs[0], out, options)  # RmpError → one line in rmp.cli.main
        for warning in summary.get("warnings", []):
            print_warning(warning)
        if json_out:
            sys.stdout.write(_json_line(summary) + "\n")
        if not quiet:
            err.print(job_table(summary))
        return 0

    parent = out if out is not None else Path("build")
    outcomes: list[JobOutcome] = []
    duplicates = _duplicate_names(jobs)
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
