"""``rmp verify PROGRAM.src --job JOB.aml``: check a KRL program against its job.

Exit codes: 0 every check passed, 3 a check failed, 2 the program or the job cannot be read.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer


def verify(
    program: Path = typer.Argument(..., help="KRL .src file written by rmp plan."),
    job: Path = typer.Option(..., "--job", help="The job the program was planned for."),
    cells: Path | None = typer.Option(None, "--cells", help="Cells library folder."),
    json_out: bool = typer.Option(False, "--json", help="Print the report as JSON."),
) -> None:
    """Check a KRL program against its job: limits, accuracy, Status, joint speeds."""
    from rmp.job import load_job
    from rmp.krl.reader import read_krl
    from rmp.verify.program import verify_program

    krl = read_krl(program)  # an unreadable program is bad input (exit 2) before the job loads
    the_job = load_job(job, cells_dir=cells)
    report = verify_program(program, the_job, krl=krl)
    if json_out:
        sys.stdout.write(json.dumps(report.to_dict(), sort_keys=True) + "\n")
    else:
        report.print(sys.stdout)
    if not report.ok:
        raise typer.Exit(3)
