"""rmp's own error types and the exit codes they map to.

Exit codes: 0 done, 1 internal error, 2 bad input, 3 infeasible task. The CLI prints
``error: <file>: <what is wrong>`` on one line and exits with :attr:`RmpError.exit_code`.
"""

from __future__ import annotations

from os import PathLike

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_INFEASIBLE = 3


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


class InputError(RmpError):
    """Bad input: a malformed, hostile, missing or out-of-range file or value (exit 2)."""

    exit_code = EXIT_BAD_INPUT


class InfeasibleTaskError(RmpError):
    """The task cannot be executed: unreachable, no valid start/goal or path (exit 3)."""

    exit_code = EXIT_INFEASIBLE
