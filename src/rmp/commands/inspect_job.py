"""``rmp inspect JOB.aml [--json]`` (being written)."""

from pathlib import Path

import typer

from rmp.errors import RmpError


def inspect(
    job: Path = typer.Argument(..., help="AutomationML job file."),
    json_out: bool = typer.Option(False, "--json", help="Print JSON instead of tables."),
) -> None:
    """Show the interpreted product, process and resource model of a job."""
    raise RmpError("rmp inspect is not implemented yet")
