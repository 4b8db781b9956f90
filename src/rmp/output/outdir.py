"""All-or-nothing output folders: a failed run leaves the output folder exactly as it was.

Files are written into a fresh temporary folder next to the output folder (same file system, so
every move is a rename). Only when the ``with`` block ends without an exception are they moved
in; any exception — including ``KeyboardInterrupt`` and the signals of :mod:`rmp.signals` —
removes the temporary folder and leaves the output folder untouched.

Faults of the machine (disk full, permission denied, a folder gone) become
:class:`rmp.errors.EnvironmentFault` naming the output folder, the cause and the file.

The temporary folder's name records its owner, ``.<name>.tmp-<host>-<pid>-<start>-<random>``
(a hash of the host name, process id and process start time), and every run removes the
temporary folders of its own host in its parent folder whose owner is gone (killed, power lost);
a live run's folder is never touched. Moving files in
happens under an advisory lock (:func:`output_dir_lock`), so runs into the same folder are
serialised and the folder always holds one run's complete set.
Every move is ``os.replace`` (replace-on-rename on Windows too); Windows refuses it for a file
another program holds open, which is reported as bad input naming the file.
"""

from __future__ import annotations

import fnmatch
import hashlib
import os
import re
import shutil
import socket
import sys
import tempfile
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

from rmp.errors import EnvironmentFault, InputError, environment_fault
from rmp.signals import deferred

#: Test hook: seconds a run waits once its temporary folder exists, before it writes, so that
#: the fault tests can catch it while it writes (signals, SIGKILL) without a timing race.
HOLD_HOOK = "RMP_TEST_HOLD_WRITING_S"

#: Temporary folders rmp makes: ``.<name>.tmp-<host>-<pid>-<start>-<random>`` beside the output
#: folder (``old`` holds replaced files while moving in), ``.rmp-tmp-…`` inside it as the fallback.
_TEMP_NAME = re.compile(
    r"^\.(?:.+\.|rmp-)(?:tmp|old)-(?P<host>[0-9a-f]{8})-(?P<pid>\d+)-(?P<start>\d+)-[^-]*$"
)


def _host() -> str:
    """8 hex digits of the host name's SHA-1: folders of runs on other hosts are left alone."""
    return hashlib.sha1(socket.gethostname().encode("utf-8", "replace")).hexdigest()[:8]


def process_start(pid: int) -> int | None:
    """Start time of process ``pid`` in clock ticks since boot (Linux ``/proc``); None if unknown.

    Returns -1 for a process that does not exist or is a zombie.
    """
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
    except FileNotFoundError:
        return -1 if os.path.isdir("/proc/self") else None
    except (OSError, IndexError):
        return None
    return -1 if fields[0] == b"Z" else int(fields[19])


def owner_tag() -> str:
    """This process as its temporary folders record it: ``<host>-<pid>-<start>``."""
    pid = os.getpid()
    start = process_start(pid)
    return f"{_host()}-{pid}-{0 if start is None or start < 0 else start}"


def owner_alive(pid: int, start: int) -> bool:
    """Whether the run that made a temporary folder tagged ``<pid>-<start>`` may still be running.

    Linux compares the start time (a reused process id is a different process); other POSIX
    systems only ask whether the id exists; on Windows every owner counts as alive.
    """
    now = process_start(pid)
    if now is not None:
        return now == start
    if sys.platform == "win32":
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


def remove_orphans(folder: Path) -> list[str]:
    """Remove the temporary folders in ``folder`` whose owner is gone; returns their names."""
    removed, host = [], _host()
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMP_NAME.match(entry.name)
        if m is None or m["host"] != host or not entry.is_dir(follow_symlinks=False):
            continue
        if not owner_alive(int(m["pid"]), int(m["start"])):
            shutil.rmtree(entry.path, ignore_errors=True)
            removed.append(entry.name)
    return removed


def _make_temp(out: Path, tag: str, shown) -> Path:
    """A new hidden folder next to ``out`` (or inside it when its parent is not writable)."""
    owner = owner_tag()
    try:
        return Path(tempfile.mkdtemp(prefix=f".{out.name}.{tag}-{owner}-", dir=out.parent))
    except OSError as exc:
        if out.is_dir():
            try:
                return Path(tempfile.mkdtemp(prefix=f".rmp-{tag}-{owner}-", dir=out))
            except OSError as exc2:
                raise environment_fault(exc2, shown, "creating a temporary folder") from None
        raise environment_fault(exc, shown, "creating the output folder") from None


def _lock_path(out: Path) -> Path:
    if os.access(out.parent, os.W_OK) or not out.is_dir():
        return out.parent / f".{out.name}.lock"
    return out / ".rmp.lock"


if sys.platform == "win32":  # pragma: no cover - exercised on Windows only
    import msvcrt

    def _lock_fd(fd: int) -> None:
        while True:
            try:
                msvcrt.locking(fd, msvcrt.LK_LOCK, 1)  # retries for 10 s, then raises
                return
            except OSError:
                continue

    def _unlock_fd(fd: int, path: Path) -> None:
        os.lseek(fd, 0, os.SEEK_SET)
        msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)  # the lock file stays (open files cannot go)

else:
    import fcntl

    def _lock_fd(fd: int) -> None:
        fcntl.flock(fd, fcntl.LOCK_EX)

    def _unlock_fd(fd: int, path: Path) -> None:
        os.unlink(path)  # while still held: a waiter sees the inode change and retries
        fcntl.flock(fd, fcntl.LOCK_UN)


@contextmanager
def output_dir_lock(out_dir) -> Iterator[Path]:
    """Hold the advisory lock of output folder ``out_dir`` for the block (waits while it is taken).

    The lock is the file ``.<name>.lock`` beside the folder (inside it when the parent is not
    writable), locked with ``flock`` (POSIX; removed again when released) or ``msvcrt.locking``
    (Windows; the file stays). Every rmp run holds it while it moves its files in; a reader that
    wants a consistent folder may hold it too. Yields the lock file's path.
    """
    out = Path(os.path.abspath(out_dir))
    path = _lock_path(out)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            _lock_fd(fd)
            same = sys.platform == "win32" or os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False  # removed by the holder we waited for
        except BaseException:
            os.close(fd)
            raise
        if same:
            break
        os.close(fd)
    try:
        yield path
    finally:
        try:
            _unlock_fd(fd, path)
        finally:
            os.close(fd)


def _being_written(exc: OSError, tmp: Path) -> str | None:
    """The output file a write failed on: the one ``exc`` names, else the newest file in ``tmp``."""
    if exc.filename:
        try:
            return Path(os.path.abspath(exc.filename)).relative_to(tmp).as_posix()
        except ValueError:
            pass
    try:
        files = [(e.stat().st_mtime_ns, e.name) for e in os.scandir(tmp) if e.is_file()]
    except OSError:
        return None
    return max(files)[1] if files else None


def _write_fault(exc: OSError, tmp: Path, shown) -> EnvironmentFault:
    name = _being_written(exc, tmp)
    return environment_fault(exc, shown, f"writing {name}" if name else "writing the outputs")


def _default_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o777 & ~umask


@contextmanager
def atomic_output_dir(out_dir, replace_patterns: Iterable[str] = ()) -> Iterator[Path]:
    """Context manager yielding a temporary folder whose files replace those in ``out_dir``.

    On success every file and folder written into the yielded folder is moved into ``out_dir``
    (created when missing), replacing entries of the same name. Entries of ``out_dir`` that match
    one of ``replace_patterns`` (shell globs such as ``"prog_P*.src"``) and were not written
    this time are removed, so outputs of an earlier run do not linger; every other entry of
    ``out_dir`` is left alone. If moving in fails midway, the moves are undone.

    On any exception in the block the temporary folder is deleted and ``out_dir`` is unchanged.

    Parameters
    ----------
    out_dir : path-like
        The output folder.
    replace_patterns : iterable of str
        Names of earlier outputs to remove when this run does not write them.

    Raises
    ------
    InputError
        ``out_dir`` exists and is not a folder.
    EnvironmentFault
        Writing failed for a reason of the machine (``OSError`` in the block or while moving in):
        ``<out_dir>: no space left on device while writing costmap.csv``.
    """
    out = Path(os.path.abspath(out_dir))
    if out.exists() and not out.is_dir():
        raise InputError("output path exists and is not a folder", out_dir)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise environment_fault(exc, out_dir, "creating the output folder") from None
    patterns = tuple(replace_patterns)
    remove_orphans(out.parent)
    if out.is_dir():
        remove_orphans(out)
    tmp: Path | None = None
    try:
        with deferred():  # a signal right after the folder is made still removes it
            tmp = _make_temp(out, "tmp", out_dir)
        _hold_if_asked()
        yield tmp
    except OSError as exc:
        fault = _write_fault(exc, tmp, out_dir) if tmp is not None else exc
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise fault from None
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
    try:
        with output_dir_lock(out), deferred():
            _commit(tmp, out, patterns, out_dir)
    except OSError as exc:
        raise environment_fault(exc, out_dir, "moving the files into the output folder") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _hold_if_asked() -> None:
    """The test hook :data:`HOLD_HOOK` (a no-op unless the environment sets it)."""
    hold = os.environ.get(HOLD_HOOK)
    if hold:
        time.sleep(float(hold))


def _commit(tmp: Path, out: Path, patterns: tuple[str, ...], shown) -> None:
    """Move the entries of ``tmp`` into ``out``; on failure restore ``out`` and re-raise."""
    if not out.exists():
        try:
            os.chmod(tmp, _default_mode())  # mkdtemp makes it 0700
            os.rename(tmp, out)
            return
        except OSError:
            if not out.is_dir():
                raise
            # somebody created it meanwhile: fall through to the merge
    new = sorted(p.name for p in tmp.iterdir())
    stale = sorted(
        p.name
        for p in out.iterdir()
        if p.name not in new and any(fnmatch.fnmatchcase(p.name, pat) for pat in patterns)
    )
    backup = _make_temp(out, "old", shown)
    moved_old: list[str] = []
    moved_new: list[str] = []
    name = ""
    try:
        for name in new:
            if os.path.lexists(out / name):
                os.replace(out / name, backup / name)
                moved_old.append(name)
            os.replace(tmp / name, out / name)
            moved_new.append(name)
        for name in stale:
            os.replace(out / name, backup / name)
            moved_old.append(name)
    except BaseException as exc:
        failed = out / name
        for name in reversed(moved_new):
            path = out / name
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)
        for name in reversed(moved_old):
            os.replace(backup / name, out / name)
        shutil.rmtree(backup, ignore_errors=True)
        if isinstance(exc, PermissionError):  # Windows: the file is open in another program
            raise environment_fault(
                exc,
                failed,
                "replacing it (on Windows: is it open in another program? close it and run again)",
            ) from None
        raise
    shutil.rmtree(backup, ignore_errors=True)
