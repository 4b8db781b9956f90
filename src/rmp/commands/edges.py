"""``rmp edges PART.stl [--json]`` (being written)."""

from pathlib import Path

import typer

from rmp.errors import RmpError


def edges(
    stl: Path = typer.Argument(..., help="Workpiece STL file."),
    json_out: bool = typer.Option(False, "--json", help="Print JSON instead of a table."),
) -> None:
    """List the feature (sharp) edges of a workpiece mesh with stable ids."""
    raise RmpError("rmp edges is not implemented yet")
