"""The ``rmp`` command line: ``rmp edges``, ``rmp inspect``, ``rmp plan``, ``rmp verify``.

Every command raises :class:`rmp.errors.RmpError` for problems it expects; :func:`main` turns those
into one line ``error: <file>: <what is wrong>`` on stderr and the matching exit code (2 bad input,
3 infeasible task, 4 environment error such as a full disk; an unexpected ``OSError`` is an
environment error too). SIGINT, SIGTERM and SIGHUP end a run cleanly with exit code 128 + the
signal number (:mod:`rmp.signals`). Anything else is an internal error: one line, exit code 1,
and the traceback only when ``RMP_DEBUG=1``.
"""

from __future__ import annotations

import gc
import os
import sys

# One BLAS thread per process, unless the user says otherwise (before numpy is imported): rmp's
# arrays are stacks of small matrices and its parallel work runs in processes (the cost map's
# workers, the plotting lanes); OpenBLAS's thread pool took ~70 ms of every process's numpy
# import and spun on the cores those processes use.
os.environ["OPENBLAS_NUM_THREADS"] = os.environ.get("OPENBLAS_NUM_THREADS", "1")

import typer

from rmp.console import print_error
from rmp.errors import EXIT_INTERNAL, EXIT_SIGNAL_BASE, RmpError, environment_fault

app = typer.Typer(
    name="rmp",
    help="Robotic milling post-processor: plan the tool rotation for stiffness, write KUKA KRL.",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
)


def _version_callback(value: bool) -> None:
    if value:
        from rmp import __version__

        typer.echo(f"rmp {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False,
        "--version",
        help="Print the version and exit.",
        callback=_version_callback,
        is_eager=True,
    ),
) -> None:
    """Robotic milling post-processor: plan the tool rotation for stiffness, write KUKA KRL."""


from rmp.commands import edges as _edges  # noqa: E402
from rmp.commands import inspect_job as _inspect  # noqa: E402
from rmp.commands import plan as _plan  # noqa: E402
from rmp.commands import verify as _verify  # noqa: E402

app.command("edges")(_edges.edges)
app.command("inspect")(_inspect.inspect)
app.command("plan")(_plan.plan)
app.command("verify")(_verify.verify)


#: Allocations of container objects between two young-generation collections of the console
#: script's process (Python's default: 700). A cold plan run makes fewer than this in all, so
#: the collector no longer traces the objects of every import over and over (~100 collections,
#: ~15 ms of CPU); reference cycles are still collected, less often.
GC_YOUNG_THRESHOLD = 100_000


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``rmp`` console script; returns (and exits with) the exit code."""
    from rmp import signals

    if argv is None:  # the process is rmp's (not a caller's that runs a command in it)
        gc.set_threshold(GC_YOUNG_THRESHOLD, *gc.get_threshold()[1:])

    try:
        with signals.signals_end_run():
            code = _run(argv)
    except KeyboardInterrupt:  # a signal after the command was done
        code = 130
    ended_by = signals.received()
    if ended_by is not None:
        print_error(f"interrupted by {signals.signal_name(ended_by)}")
        code = EXIT_SIGNAL_BASE + ended_by
    if argv is None:  # the process ends: its objects need no more collecting (at exit the
        gc.freeze()  # interpreter's collections of them took ~30 ms of a cold plan run)
        sys.exit(code)
    return code


def _run(argv: list[str] | None) -> int:
    """Run the command; expected errors and machine faults become one line and their exit code."""
    try:
        # standalone mode: typer prints usage errors itself (exit 2) and raises SystemExit
        app(args=argv, prog_name="rmp")
        return 0
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except RmpError as exc:
        print_error(exc.one_line())
        return exc.exit_code
    except KeyboardInterrupt:
        return 130
    except OSError as exc:  # the machine failed (disk, permissions, a file gone): exit 4
        fault = environment_fault(exc, None)
        print_error(fault.one_line())
        return fault.exit_code
    except Exception as exc:  # noqa: BLE001 - the one place that turns bugs into exit 1
        if os.environ.get("RMP_DEBUG") == "1":
            raise
        print_error(
            f"internal error: {type(exc).__name__}: {exc} (set RMP_DEBUG=1 for a traceback)"
        )
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    main()
