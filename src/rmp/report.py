"""Run ``rmp plan`` over one or several jobs and report: rich tables on stderr, JSON on stdout."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from rmp.batch import JobOutcome, run_many, worst_exit_code
from rmp.options import PlanOptions


def _json_line(record: dict) -> str:
    return json.dumps(record, sort_keys=True, separators=(", ", ": "))


def _fmt(value, spec: str = ".4f") -> str:
    return "—" if value is None else format(value, spec)


def summary_table(summaries: list[dict], title: str = "rmp plan") -> Table:
    """Deviation of the plan vs. the baseline, improvement and times, one row per job."""
    table = Table(title=title, title_style="bold", header_style="bold")
    for name, justify in [
        ("job", "left"),
        ("planner", "left"),
        ("mean dev mm", "right"),
        ("max dev mm", "right"),
        ("baseline mean", "right"),
        ("baseline max", "right"),
        ("improvement", "right"),
        ("gap to optimum", "right"),
        ("map s", "right"),
        ("plan s", "right"),
    ]:
        table.add_column(name, justify=justify)
    for s in summaries:
        plan, base = s.get("plan", {}), s.get("baseline", {})
        opt = s.get("optimum") or {}
        gap = opt.get("gap")
        imp = s.get("improvement_pct")
        table.add_row(
            str(s.get("job", "?")),
            f"{s.get('planner')}/{s.get('objective')}",
            _fmt(plan.get("mean_dev_mm")),
            _fmt(plan.get("max_dev_mm")),
            _fmt(base.get("mean_dev_mm")) + ("" if base.get("valid", True) else " (invalid)"),
            _fmt(base.get("max_dev_mm")),
            "—" if imp is None else f"{imp:.1f} %",
            "—" if gap is None else f"{100 * gap:.2f} %",
            _fmt(s.get("costmap", {}).get("seconds"), ".2f"),
            _fmt(plan.get("seconds"), ".2f"),
        )
    return table


def run_jobs(
    jobs: list[Path],
    out: Path | None,
    options: PlanOptions,
    workers: int,
    json_out: bool,
    quiet: bool,
) -> int:
    """Plan every job and report; returns the exit code (the worst of the jobs)."""
    from rmp.cli import print_error

    err = Console(stderr=True, highlight=False)
    if len(jobs) == 1:
        from rmp.pipeline import plan_job

        summary, _ = plan_job(jobs[0], out, options)  # RmpError → one line in rmp.cli.main
        for warning in summary.get("warnings", []):
            err.print(f"warning: {warning}", style="yellow", markup=False)
        if json_out:
            sys.stdout.write(_json_line(summary) + "\n")
        if not quiet:
            err.print(summary_table([summary]))
        return 0

    parent = out if out is not None else Path("build")
    outcomes: list[JobOutcome] = []

    def done(outcome: JobOutcome) -> None:
        if outcome.error:
            print_error(outcome.error)
        if json_out:
            sys.stdout.write(_json_line(outcome.record()) + "\n")
            sys.stdout.flush()

    job_files = [str(j) for j in jobs]
    out_parents = [str(parent)] * len(jobs)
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
            task = bar.add_task("planning jobs", total=len(jobs))

            def done_with_bar(outcome: JobOutcome) -> None:
                bar.advance(task)
                done(outcome)

            outcomes = run_many(job_files, out_parents, options, workers, done_with_bar)
    else:
        outcomes = run_many(job_files, out_parents, options, workers, done)
    if not quiet:
        good = [o.summary for o in outcomes if o.exit_code == 0]
        if good:
            err.print(summary_table(good, title=f"rmp plan: {len(good)} of {len(jobs)} jobs"))
        failed = len(outcomes) - len(good)
        if failed:
            err.print(f"{failed} of {len(jobs)} jobs failed", style="bold red")
    return worst_exit_code(o.exit_code for o in outcomes)
