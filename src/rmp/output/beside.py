"""An output file made beside the run: a forked process writes its bytes while the run plans.

``costmap.csv`` depends only on the cost map, which exists before the planners start; on a
machine with a core to spare, :class:`FileBeside` formats it in a child process while this one
plans and checks. The child writes into an unnamed temporary file (gone with the last process
holding it, whatever happens), and :meth:`FileBeside.copy_to` waits for it and puts the bytes
into the run's output folder: by giving the unnamed file its name there (no copy: the file was
made on the output folder's file system, Linux ``O_TMPFILE``), else by copying them. A child
that failed (a full disk, a signal) is no error: the file is then made here, by the same
function, so the bytes are the same either way. Where ``fork`` does not exist, the file is
always made here.
"""

from __future__ import annotations

import os
import shutil
import signal
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from rmp.signals import ending_signals
from rmp.threads import can_fork

#: Bytes copied at a time from the temporary file into the output folder.
COPY_BYTES = 1 << 20


class FileBeside:
    """The bytes ``write(fh)`` writes to a binary file ``fh``, made in a forked child (started
    at once) or, where that is not possible or it failed, here when asked for.

    ``folder``: where the file will be put (any folder on the same file system), so that it
    can be named there instead of copied; the system's temporary folder when None.
    Use it as a context manager, or call :meth:`close`: an unfinished child is then ended.
    """

    def __init__(self, write: Callable[[BinaryIO], object], folder: Path | None = None) -> None:
        self._write, self._pid, self._file = write, None, None
        if not can_fork():
            return
        for stream in (sys.stdout, sys.stderr):  # the child must not write them out again
            if stream is not None:
                stream.flush()
        try:
            self._file = unnamed_file(folder)
            pid = os.fork()
        except OSError:  # no temporary file or no process to spare: made here when asked
            self.close()
            return
        if pid == 0:
            _child(write, self._file)
        self._pid = pid

    def copy_to(self, path: Path) -> Path:
        """Write the file to ``path`` (which must not exist): the child's bytes once it has
        ended well (named there, or copied where that is not possible), else made here."""
        path = Path(path)
        if not self._finished():
            self.close()  # the space of a partly written file is free again
            with path.open("wb") as out:
                self._write(out)
        elif not link_unnamed(self._file, path):
            with path.open("wb") as out:
                self._file.seek(0)
                shutil.copyfileobj(self._file, out, COPY_BYTES)
        self.close()
        return path

    def _finished(self) -> bool:
        """Wait for the child; True when it wrote the whole file."""
        if self._pid is None:
            return False
        pid, self._pid = self._pid, None
        _, status = os.waitpid(pid, 0)
        return os.waitstatus_to_exitcode(status) == 0

    def close(self) -> None:
        """End the child if it still runs, and drop its file."""
        if self._pid is not None:
            try:
                os.kill(self._pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            os.waitpid(self._pid, 0)
            self._pid = None
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> FileBeside:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def unnamed_file(folder: Path | None) -> BinaryIO:
    """A new unnamed file for reading and writing: on ``folder``'s file system and linkable
    there (:func:`link_unnamed`) where the system allows it (Linux ``O_TMPFILE`` without
    ``O_EXCL``), else an unnamed file in the system's temporary folder."""
    if folder is not None and hasattr(os, "O_TMPFILE"):
        try:
            fd = os.open(folder, os.O_TMPFILE | os.O_RDWR, 0o666)  # the umask applies
        except OSError:  # no such support on this file system (or no folder)
            pass
        else:
            return os.fdopen(fd, "w+b")
    return tempfile.TemporaryFile()


def link_unnamed(fh: BinaryIO, path: Path) -> bool:
    """Give the unnamed file ``fh`` the name ``path`` (``linkat`` of ``/proc/self/fd``); False
    where that is not possible (another file system, a file made with ``O_EXCL``, no
    ``/proc``)."""
    try:
        fds = os.open("/proc/self/fd", os.O_RDONLY | os.O_DIRECTORY)
    except (OSError, AttributeError):
        return False
    try:
        os.link(str(fh.fileno()), path, src_dir_fd=fds, follow_symlinks=True)
    except (OSError, NotImplementedError):
        return False
    finally:
        os.close(fds)
    return True


def _child(write: Callable[[BinaryIO], object], fh) -> None:
    """The child: ignore the ending signals (the run ends it), write, exit 0 when complete."""
    code = 1
    try:
        for signum in ending_signals():
            signal.signal(signum, signal.SIG_IGN)
        write(fh)
        fh.flush()
        code = 0
    except BaseException:  # the run then makes the file itself and reports what goes wrong
        pass
    finally:
        os._exit(code)
