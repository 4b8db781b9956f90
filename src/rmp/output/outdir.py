"""All-or-nothing output folders: a failed run leaves the output folder exactly as it was.

Files are written into a fresh temporary folder next to the output folder (same file system, so
every move is a rename). Only when the ``with`` block ends without an exception are they moved
in; any exception — including ``KeyboardInterrupt`` — removes the temporary folder and leaves the
output folder untouched. Every move is ``os.replace`` (replace-on-rename on Windows too); Windows
refuses it for a file another program holds open, which is reported as bad input naming the file.
"""

from __future__ import annotations

import fnmatch
import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

from rmp.errors import InputError


def _make_temp(out: Path, tag: str) -> Path:
    """A new hidden folder next to ``out`` (or inside it when its parent is not writable)."""
    try:
        return Path(tempfile.mkdtemp(prefix=f".{out.name}.{tag}-", dir=out.parent))
    except OSError:
        if out.is_dir():
            try:
                return Path(tempfile.mkdtemp(prefix=f".rmp-{tag}-", dir=out))
            except OSError as exc:
                raise InputError(f"cannot write the output folder: {exc.strerror}", out) from None
        raise InputError("cannot create the output folder: parent not writable", out) from None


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
        ``out_dir`` exists and is not a folder, or cannot be written.
    """
    out = Path(os.path.abspath(out_dir))
    if out.exists() and not out.is_dir():
        raise InputError("output path exists and is not a folder", out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output folder: {exc.strerror}", out) from None
    patterns = tuple(replace_patterns)
    tmp = _make_temp(out, "tmp")
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    try:
        _commit(tmp, out, patterns)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _commit(tmp: Path, out: Path, patterns: tuple[str, ...]) -> None:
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
    backup = _make_temp(out, "old")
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
            raise InputError(
                f"cannot replace the file: {exc.strerror} (on Windows: is it open in another "
                "program? close it and run again)",
                failed,
            ) from None
        raise
    shutil.rmtree(backup, ignore_errors=True)
