"""``rmp verify PROGRAM.src --job JOB.aml`` (being written)."""

from pathlib import Path

import typer

from rmp.errors import RmpError


def verify(
    program: Path = typer.Argument(..., help="KRL .src file written by rmp plan."),
    job: Path = typer.Option(..., "--job", help="The job the program was planned for."),
) -> None:
    """Check a KRL program against its job: limits, accuracy, Status, joint speeds."""
    raise RmpError("rmp verify is not implemented yet")
