"""Faults of the machine: a full disk, permission denied, a read-only or vanished folder, and
runs that write the same output folder at once.

A full disk is real (a 1 MiB tmpfs; skipped where mounting is not permitted). Permission denied
and a read-only file system cannot be had for real as root, so there the ``OSError`` the system
would raise is injected.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _faults import JOB, earlier_outputs, freeze_when_writing, snapshot, start, temps

from rmp.cli import main
from rmp.errors import EXIT_ENVIRONMENT
from rmp.output.outdir import atomic_output_dir, output_dir_lock

FAST = ("--planner", "grid", "--no-plots", "--quiet")


@pytest.fixture
def small_disk(tmp_path):
    """A 1 MiB tmpfs: room for the KRL program, not for costmap.csv (8 MB)."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    proc = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mnt)],
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {proc.stderr.strip() or proc.returncode}")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=False)


def test_full_disk_is_an_environment_error_naming_folder_and_file(small_disk):
    out = small_disk / "paper_square"
    before = earlier_outputs(out)
    proc = start(JOB, "--out", out, *FAST)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == EXIT_ENVIRONMENT, stderr
    assert stderr.splitlines() == [
        f"error: {out}: no space left on device while writing costmap.csv"
    ]
    assert snapshot(out) == before
    assert temps(small_disk) == []


def _plan_in_process(out: Path, capsys) -> tuple[int, list[str]]:
    code = main(["plan", str(JOB), "--out", str(out), *FAST])
    return code, capsys.readouterr().err.splitlines()


def test_disk_full_midway_through_a_file_names_that_file(tmp_path, monkeypatch, capsys):
    import rmp.pipeline as pipeline

    def half_written(path, **columns):
        Path(path).write_text("k,dalpha_deg\n0.0")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # as write() raises it: no file

    monkeypatch.setattr(pipeline, "write_path_csv", half_written)
    out = tmp_path / "paper_square"
    before = earlier_outputs(out)
    code, err = _plan_in_process(out, capsys)
    assert code == EXIT_ENVIRONMENT
    assert err == [f"error: {out}: no space left on device while writing path.csv"]
    assert snapshot(out) == before and temps(tmp_path) == []


def test_permission_denied_on_the_parent_folder(tmp_path, monkeypatch, capsys):
    import rmp.output.outdir as outdir

    def denied(prefix=None, dir=None):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), dir)

    monkeypatch.setattr(outdir.tempfile, "mkdtemp", denied)
    out = tmp_path / "paper_square"
    code, err = _plan_in_process(out, capsys)
    assert code == EXIT_ENVIRONMENT
    assert err == [f"error: {out}: permission denied while creating the output folder"]
    assert list(tmp_path.iterdir()) == []


def test_read_only_file_system_while_moving_in_restores_the_folder(tmp_path, monkeypatch, capsys):
    import rmp.output.outdir as outdir

    real_replace, moved = os.replace, []

    def read_only_after_two(src, dst):
        if ".tmp-" in str(src):  # a new file going in
            moved.append(dst)
            if len(moved) > 2:
                raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(dst))
        real_replace(src, dst)

    monkeypatch.setattr(outdir.os, "replace", read_only_after_two)
    out = tmp_path / "paper_square"
    before = earlier_outputs(out)
    code, err = _plan_in_process(out, capsys)
    assert code == EXIT_ENVIRONMENT
    assert err == [
        f"error: {out}: read-only file system while moving the files into the output folder"
    ]
    assert len(moved) == 3
    assert snapshot(out) == before and temps(tmp_path) == []


def test_output_folder_vanishing_mid_run(tmp_path):
    parent = tmp_path / "gone"
    proc = start(JOB, "--out", parent / "paper_square", *FAST)
    freeze_when_writing(proc, parent)
    shutil.rmtree(parent)
    os.kill(proc.pid, signal.SIGCONT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == EXIT_ENVIRONMENT, stderr
    [line] = stderr.splitlines()
    assert line.startswith(f"error: {parent / 'paper_square'}: no such file or directory while ")
    assert not parent.exists()


# ---------------------------------------------------------------------------------------------
# concurrent runs into one folder

WRITER = """
import sys
from rmp.output.outdir import atomic_output_dir
out, tag, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
for i in range(n):
    parts = 2 + (i * 7 + len(tag)) % 5
    with atomic_output_dir(out, replace_patterns=["part*.txt"]) as tmp:
        for j in range(parts):
            (tmp / f"part{j}.txt").write_text(f"{tag} {i}")
        (tmp / "summary.txt").write_text(f"{tag} {i} {parts}")
"""


def _one_runs_set(out: Path) -> str:
    """The run whose files ``out`` holds; fails if it holds files of two runs."""
    tag, i, parts = (out / "summary.txt").read_text().split()
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([f"part{j}.txt" for j in range(int(parts))] + ["summary.txt"])
    assert {(out / n).read_text() for n in names if n.startswith("part")} == {f"{tag} {i}"}
    return tag


def test_racing_writers_leave_one_runs_complete_set_at_every_moment(tmp_path):
    out = tmp_path / "job"
    writers = [
        subprocess.Popen([sys.executable, "-c", WRITER, str(out), tag, "150"])
        for tag in ("first", "second")
    ]
    seen, checks = set(), 0
    end = time.monotonic() + 60
    while any(w.poll() is None for w in writers) and time.monotonic() < end:
        with output_dir_lock(out):
            if out.exists():
                seen.add(_one_runs_set(out))
                checks += 1
        time.sleep(0.0005)
    assert [w.wait(timeout=60) for w in writers] == [0, 0]
    _one_runs_set(out)
    assert checks > 20 and seen == {"first", "second"}  # both wrote while being checked
    assert sorted(p.name for p in tmp_path.iterdir()) == ["job"]  # no lock file or temp left


def test_two_rmp_runs_into_one_folder_leave_one_runs_files(tmp_path):
    settings = {"a": ("--dalpha-step", "3"), "b": ("--dalpha-step", "4")}
    procs = [start(JOB, "--out", tmp_path / f"ref_{k}", *FAST, *x) for k, x in settings.items()]
    assert [p.wait(timeout=120) for p in procs] == [0, 0]
    refs = [_compared(tmp_path / f"ref_{key}") for key in settings]
    assert refs[0] != refs[1]
    out = tmp_path / "shared"
    for _ in range(2):
        procs = [start(JOB, "--out", out, *FAST, *extra) for extra in settings.values()]
        assert [p.wait(timeout=120) for p in procs] == [0, 0]
        assert _compared(out) in refs


def _compared(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.name != "summary.json"}


def test_the_lock_is_exclusive_between_processes(tmp_path):
    out = tmp_path / "job"
    probe = (
        "import sys, time; from rmp.output.outdir import output_dir_lock\n"
        "t = time.monotonic(); print('waiting', flush=True)\n"
        "with output_dir_lock(sys.argv[1]): print(time.monotonic() - t)\n"
    )
    with output_dir_lock(out) as lock:
        assert lock.name == ".job.lock"
        waiter = subprocess.Popen(
            [sys.executable, "-c", probe, str(out)], stdout=subprocess.PIPE, text=True
        )
        assert waiter.stdout.readline() == "waiting\n"
        time.sleep(0.5)
        assert waiter.poll() is None  # still waiting for the lock
    assert float(waiter.communicate(timeout=30)[0]) >= 0.5
    with atomic_output_dir(out) as tmp:
        (tmp / "a").write_text("a")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["job"]


def test_orphans_are_told_by_process_id_and_start_time(tmp_path):
    from rmp.output.outdir import owner_tag, process_start, remove_orphans

    host, pid, start_ticks = owner_tag().split("-")
    if process_start(int(pid)) is None:
        pytest.skip("process start times need /proc")
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    names = {
        f".job.tmp-{host}-{pid}-{start_ticks}-aaaa": True,  # this process: alive
        f".job.tmp-{host}-{pid}-{int(start_ticks) + 1}-bbbb": False,  # id reused by us
        f".job.old-{host}-{child.pid}-{start_ticks}-cccc": False,  # ended
        f".rmp-tmp-{host}-{child.pid}-1-dddd": False,  # the fallback inside a folder
        f".job.tmp-{'f' * 8 if host != 'f' * 8 else '0' * 8}-{child.pid}-1-eeee": True,
        ".job.tmp-abcd1234": True,  # not an owner-named folder
        "job": True,
    }
    for name in names:
        (tmp_path / name).mkdir()
    removed = remove_orphans(tmp_path)
    assert sorted(removed) == sorted(n for n, kept in names.items() if not kept)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(n for n, k in names.items() if k)
