"""``rmp plan JOB.aml [JOB.aml ...]``: plan the stiffest tool rotation and write the program.

One job is planned in this process; several jobs each in a fresh worker process (``--workers``),
so every job's seed reproduces its plan. With one job ``--out`` is that job's folder (default
``build/<job name>/``); with several it is the parent of one folder per job (default ``build/``).
The exit code is the worst of the jobs: 0 done, 3 infeasible task, 2 bad input, 4 environment
error, 1 internal error; 128 + N when a signal N ends the run (``docs/reliability.md``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from rmp.errors import InputError
from rmp.settings import (
    DEFAULT_MAX_LINES,
    DEFAULT_SEED,
    DEFAULT_TIME_LIMIT_S,
    Objective,
    PlannerRequest,
    PlanOptions,
)


def _check_positive(value: float | None, option: str) -> None:
    if value is not None and not (value > 0 and value < float("inf")):
        raise InputError(f"must be a positive number, got {value:g}", option)


def plan(
    jobs: list[Path] = typer.Argument(..., help="AutomationML job file(s)."),
    out: Path | None = typer.Option(
        None, "--out", "-o", help="Output folder (one job) or parent folder (several jobs)."
    ),
    planner: PlannerRequest = typer.Option(
        PlannerRequest.auto,
        "--planner",
        help="Planner: auto (T-RRT where OMPL is installed, else the exact grid optimum), trrt, "
        "grid or none (δα = 0).",
    ),
    objective: Objective = typer.Option(Objective.work, "--objective", help="Plan objective."),
    seed: int = typer.Option(DEFAULT_SEED, "--seed", help="Random seed of T-RRT."),
    time_limit: float = typer.Option(
        DEFAULT_TIME_LIMIT_S, "--time-limit", help="T-RRT time limit in seconds."
    ),
    workers: int = typer.Option(1, "--workers", "-j", help="Parallel worker processes."),
    json_out: bool = typer.Option(False, "--json", help="Print the summary as JSON (Lines)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bars or tables."),
    cells: Path | None = typer.Option(None, "--cells", help="Cells library folder."),
    rate: float | None = typer.Option(
        None, "--rate", help="Max. tool rotation rate in deg per mm of path (default: job, 2)."
    ),
    dk: float | None = typer.Option(None, "--dk", help="Cost-map step in path units."),
    dalpha_step: float | None = typer.Option(
        None, "--dalpha-step", help="Cost-map step in degrees."
    ),
    epsilon: float | None = typer.Option(
        None, "--epsilon", help="Path-length weight of the mechanical-work objective (Eq. 12)."
    ),
    no_optimum: bool = typer.Option(
        False, "--no-optimum", help="Do not compute the grid optimum beside a T-RRT plan."
    ),
    no_plots: bool = typer.Option(False, "--no-plots", help="Do not write the PNG plots."),
    compensate: bool | None = typer.Option(
        None,
        "--compensate/--no-compensate",
        help="Pre-deflect the targets so the loaded TCP lands on the path (default: job, off).",
    ),
    max_lines: int = typer.Option(
        DEFAULT_MAX_LINES,
        "--max-lines",
        help="Split the KRL program into parts above this many lines.",
    ),
) -> None:
    """Plan the stiffest tool rotation and write KRL, CSVs, summary.json and plots."""
    _check_positive(time_limit, "--time-limit")
    _check_positive(rate, "--rate")
    _check_positive(dk, "--dk")
    _check_positive(dalpha_step, "--dalpha-step")
    if epsilon is not None and not (epsilon >= 0 and epsilon < float("inf")):
        raise InputError(f"must be a non-negative number, got {epsilon:g}", "--epsilon")
    if max_lines < 100:
        raise InputError(f"must be at least 100, got {max_lines}", "--max-lines")
    if workers < 1:
        raise InputError(f"must be at least 1, got {workers}", "--workers")
    from rmp.output.plot_worker import started_early

    with started_early(len(jobs) == 1 and not no_plots):  # it imports while this run does
        if planner is PlannerRequest.trrt or len(jobs) > 1:  # one job: told when it planned
            from rmp.commands.report import print_planner_notice

            print_planner_notice(planner.value)  # trrt without OMPL: InputError, exit 2
        interactive = sys.stderr.isatty() and not quiet
        options = PlanOptions(
            planner=planner.value,
            objective=objective.value,
            seed=seed,
            time_limit_s=time_limit,
            epsilon=epsilon,
            rate_deg_per_mm=rate,
            dk=dk,
            dalpha_step_deg=dalpha_step,
            compute_optimum=not no_optimum,
            cells_dir=cells,
            plots=not no_plots,
            max_lines=max_lines,
            progress=interactive,
            compensate=compensate,
        )
        from rmp.commands.report import run_jobs

        code = run_jobs([Path(j) for j in jobs], out, options, workers, json_out, quiet)
    raise typer.Exit(code)
