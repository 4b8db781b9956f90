"""rmp's own error types and the exit codes they map to.

Exit codes: 0 done, 1 internal error, 2 bad input, 3 infeasible task, 4 environment error (disk
full, permission denied, a read-only or vanished folder or file), 128 + N ended by signal N (130
Ctrl-C, 143 SIGTERM, 129 SIGHUP). The CLI prints ``error: <file>: <what is wrong>`` on one line
and exits with :attr:`RmpError.exit_code`.
"""

from __future__ import annotations

import errno
import os
from collections.abc import Iterator
from contextlib import contextmanager
from os import PathLike

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_INFEASIBLE = 3
EXIT_ENVIRONMENT = 4
#: Exit code of a run ended by signal ``signum``: ``EXIT_SIGNAL_BASE + signum`` (shell convention).
EXIT_SIGNAL_BASE = 128


class RmpError(Exception):
    """Base of every error rmp raises on purpose.

    Parameters
    ----------
    message : str
        What is wrong, one line, no trailing full stop needed.
    path : path-like, optional
        The file the problem is in; shown first in the message.
    """

    exit_code = EXIT_INTERNAL

    def __init__(self, message: str, path: str | PathLike | None = None):
        self.message = " ".join(str(message).split())  # always one line
        self.path = None if path is None else str(path)
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """The message as the CLI prints it after ``error: ``."""
        return f"{self.path}: {self.message}" if self.path else self.message

    def at(self, path: str | PathLike) -> RmpError:
        """This error, naming ``path`` when it names no file yet (returns ``self``)."""
        if self.path is None:
            self.path = str(path)
            self.args = (self.one_line(),)
        return self


class InputError(RmpError):
    """Bad input: a malformed, hostile, missing or out-of-range file or value (exit 2)."""

    exit_code = EXIT_BAD_INPUT


class InfeasibleTaskError(RmpError):
    """The task cannot be executed: unreachable, no valid start/goal or path (exit 3)."""

    exit_code = EXIT_INFEASIBLE


class EnvironmentFault(RmpError):
    """The machine, not the input, failed: disk full, permission denied, a folder gone (exit 4)."""

    exit_code = EXIT_ENVIRONMENT


def os_cause(exc: OSError) -> str:
    """The cause of an ``OSError`` in lower case words: ``"no space left on device"``."""
    text = exc.strerror or (os.strerror(exc.errno) if exc.errno else None)
    if not text:
        text = errno.errorcode.get(exc.errno or 0, type(exc).__name__)
    return text[:1].lower() + text[1:]


def environment_fault(
    exc: OSError, path: str | PathLike | None, doing: str = ""
) -> EnvironmentFault:
    """An :class:`EnvironmentFault` for ``exc``: ``<path>: <cause>[ while <doing>]``.

    ``path`` defaults to the file the ``OSError`` names.
    """
    where = path if path is not None else (exc.filename if exc.filename else None)
    return EnvironmentFault(os_cause(exc) + (f" while {doing}" if doing else ""), where)


@contextmanager
def naming(path: str | PathLike) -> Iterator[None]:
    """Make every :class:`RmpError` raised in the block that names no file name ``path``."""
    try:
        yield
    except RmpError as exc:
        exc.at(path)
        raise
