"""``rmp plan JOB.aml ...`` (being written)."""

from pathlib import Path

import typer

from rmp.errors import RmpError


def plan(
    jobs: list[Path] = typer.Argument(..., help="AutomationML job file(s)."),
) -> None:
    """Plan the stiffest tool rotation and write KRL, CSVs and plots."""
    raise RmpError("rmp plan is not implemented yet")
