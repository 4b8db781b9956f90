"""What rmp prints on the terminal: one-line errors, warnings and notices on stderr, the
progress bars of a planning run, and the result tables (rich, only on a terminal).

rich is imported only when something is drawn with it (a terminal, a table, a progress bar):
a quiet run, or one whose stderr is not a terminal, does not pay for its import.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover - types only
    from rich.table import Table


def _line(prefix: str, text: str, style: str) -> None:
    line = f"{prefix}: " + " ".join(str(text).split())
    if sys.stderr.isatty():
        from rich.console import Console

        Console(stderr=True, highlight=False, soft_wrap=True).print(line, style=style, markup=False)
    else:
        sys.stderr.write(line + "\n")


def print_error(text: str) -> None:
    """Print one red ``error: ...`` line on stderr (plain when stderr is not a terminal)."""
    _line("error", text, "bold red")


def print_warning(text: str) -> None:
    """Print one yellow ``warning: ...`` line on stderr (plain when stderr is not a terminal)."""
    _line("warning", text, "yellow")


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no real file descriptor (e.g. a test runner's buffer)
        pass


def stdout_console(**kwargs):
    """The rich console a command prints its tables with (no highlighting); it ends quietly
    (exit 0) when the reader closes the pipe (``rmp inspect job.aml | head``), where rich's own
    default exits 1."""
    from rich.console import Console

    class StdoutConsole(Console):
        def on_broken_pipe(self) -> None:
            self.quiet = True
            _quiet_stdout()
            raise SystemExit(0)

    return StdoutConsole(highlight=False, **kwargs)


def stderr_console():
    """A rich console on stderr (tables and progress bars of ``rmp plan``)."""
    from rich.console import Console

    return Console(stderr=True, highlight=False)


def write_stdout(text: str) -> None:
    """Write ``text`` to stdout and flush; a closed pipe ends the command quietly (exit 0)."""
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        _quiet_stdout()
        raise SystemExit(0) from None


class Progress:
    """rich progress bars on stderr for one job's planning run (a no-op when disabled)."""

    def __init__(self, enabled: bool, name: str):
        self.enabled = enabled
        self.name = name
        self._bar = None
        self._stage = None

    def __enter__(self) -> Progress:
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                SpinnerColumn,
                TaskProgressColumn,
                TimeElapsedColumn,
            )
            from rich.progress import Progress as RichProgress

            self._bar = RichProgress(
                SpinnerColumn(),
                "[progress.description]{task.description}",
                BarColumn(),
                TaskProgressColumn(),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self._bar.__enter__()
            self._map = self._bar.add_task(f"{self.name}: cost map", total=None)
        return self

    def costmap(self, done: int, total: int) -> None:
        """Cost-map rows done of total."""
        if self._bar is not None:
            self._bar.update(self._map, completed=done, total=total)

    def stage(self, text: str) -> None:
        """Start the next stage (the previous one is shown as done)."""
        if self._bar is not None:
            if self._stage is not None:
                self._bar.update(self._stage, completed=1, total=1)
            self._stage = self._bar.add_task(f"{self.name}: {text}", total=None)

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)


def _fmt(value, spec: str = ".4f") -> str:
    return "—" if value is None else format(value, spec)


def job_table(summary: dict) -> Table:
    """One job: the plan beside the baseline (δα = 0) and the grid optimum."""
    from rich.table import Table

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
        f"improvement over {_versus(summary)} {'—' if imp is None else f'{imp:.1f} %'}; "
        f"gap to optimum {'—' if gap is None else f'{100 * gap:.2f} %'}; "
        f"cost map {cm.get('n_k')} × {cm.get('n_alpha')} in {_fmt(cm.get('seconds'), '.2f')} s, "
        f"plan {_fmt(plan.get('seconds'), '.2f')} s"
    )
    return table


def _versus(summary: dict) -> str:
    """What ``improvement_pct`` compares with, in words."""
    executable = summary.get("improvement_vs") == "executable_baseline"
    return "the executable baseline (constant orientation)" if executable else "baseline"


def batch_table(summaries: list[dict], title: str) -> Table:
    """Several jobs: one row each, mean deviation of plan and baseline, improvement, gap."""
    from rich.table import Table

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
