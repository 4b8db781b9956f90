"""Output files made beside the run (``rmp.output.beside.FileBeside``): the child's bytes (named
in the output folder's file system, or copied), the same bytes made here when the child fails,
an unfinished child ended, and a run's cost maps formatted beside it the same bytes as in one
process."""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import JOBS, process_gone
from test_pinned_outputs import PINS

from rmp.output import beside
from rmp.output.beside import FileBeside

pytestmark = pytest.mark.skipif(not beside.can_fork(), reason="needs fork")


def test_child_makes_the_bytes(tmp_path):
    parent = os.getpid()

    def write(fh):
        fh.write(b"made by %d\n" % os.getpid())
        fh.write(bytes(range(256)) * 5000)  # more than one copy buffer

    with FileBeside(write) as made:
        child = made._pid
        path = made.copy_to(tmp_path / "out.bin")
    data = path.read_bytes()
    head, body = data.split(b"\n", 1)
    assert head == b"made by %d" % child and child != parent
    assert body == bytes(range(256)) * 5000
    assert process_gone(child)


def _no_copy(*args, **kwargs):
    raise AssertionError("copied, not named")


def test_a_file_made_near_its_folder_is_named_there_not_copied(tmp_path, monkeypatch):
    def write(fh):
        fh.write(b"named\n" * 100_000)

    with FileBeside(write, tmp_path) as made:
        monkeypatch.setattr(shutil, "copyfileobj", _no_copy)
        path = made.copy_to(tmp_path / "out.csv")
    assert path.read_bytes() == b"named\n" * 100_000
    plain = tmp_path / "plain.csv"
    plain.write_bytes(b"")  # the same permissions as a file the run opens itself (umask)
    assert stat.S_IMODE(path.stat().st_mode) == stat.S_IMODE(plain.stat().st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv", "plain.csv"]


def test_an_unnamed_file_that_cannot_be_named_is_copied(tmp_path):
    with FileBeside(lambda fh: fh.write(b"copied"), None) as made:  # the system's temp folder
        assert not beside.link_unnamed(beside.unnamed_file(None), tmp_path / "no.csv")
        assert made.copy_to(tmp_path / "out.csv").read_bytes() == b"copied"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_failed_child_means_the_file_is_made_here(tmp_path):
    parent = os.getpid()

    def write(fh):
        fh.write(b"partial ")
        if os.getpid() != parent:
            raise OSError("no space left on the disk")
        assert made._file is None  # the child's partial file is gone first (its space free)
        fh.write(b"whole")

    made = FileBeside(write, tmp_path)
    assert made.copy_to(tmp_path / "out.txt").read_bytes() == b"partial whole"


def test_close_ends_an_unfinished_child(tmp_path):
    def write(fh):
        time.sleep(60)

    made = FileBeside(write)
    child = made._pid
    t0 = time.monotonic()
    made.close()
    assert time.monotonic() - t0 < 10 and process_gone(child)
    made.close()  # twice is harmless


def test_no_fork_makes_it_here(tmp_path, monkeypatch):
    monkeypatch.setattr(beside, "can_fork", lambda: False)
    made = FileBeside(lambda fh: fh.write(b"%d" % os.getpid()))
    assert made._pid is None
    assert made.copy_to(tmp_path / "x").read_bytes() == b"%d" % os.getpid()


@pytest.mark.parametrize("threads", ["1", "2"])
def test_multipass_cost_maps_beside_or_not_are_the_pinned_bytes(tmp_path, threads):
    """Three passes, three cost maps: with two cores each costmap file is formatted beside
    the run (and the maps computed in worker processes), with one in the run itself."""
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-c", "from rmp.cli import main; main()", "plan",
         str(JOBS / "multipass_slot" / "job.aml"), "-o", str(out), "--quiet", "--no-plots"],
        capture_output=True, text=True, timeout=300,
        env={**os.environ, "RMP_THREADS": threads},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    pins = PINS["multipass_slot"]
    for name, want in pins.items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == want, name


@pytest.mark.parametrize("plots", [[], ["--no-plots"]], ids=["plots", "no-plots"])
def test_a_run_on_two_cores_names_its_costmap_csv_in_the_output_folder(
    cli, tmp_path, monkeypatch, plots
):
    """With two cores, with plots or without, paper_square's costmap.csv is made beside the run
    and named in its output folder (never copied), and it is the pinned bytes."""
    monkeypatch.setenv("RMP_THREADS", "2")
    named = []
    link = beside.link_unnamed

    def counted(fh, path):
        named.append(Path(path).name)
        return link(fh, path)

    monkeypatch.setattr(beside, "link_unnamed", counted)
    monkeypatch.setattr(shutil, "copyfileobj", _no_copy)
    out = tmp_path / "build" / "paper"  # its parent does not exist yet
    result = cli("plan", JOBS / "paper_square" / "job.aml", "-o", out, "--quiet", *plots)
    assert result.returncode == 0, result.stderr
    assert named == ["costmap.csv"]
    data = (out / "costmap.csv").read_bytes()
    assert hashlib.sha256(data).hexdigest() == PINS["paper_square"]["costmap.csv"]
