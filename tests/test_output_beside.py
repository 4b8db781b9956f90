"""Output files made beside the run (``rmp.output.beside.FileBeside``): the child's bytes, the
same bytes made here when the child fails, an unfinished child ended, and a run's cost maps
formatted beside it the same bytes as in one process."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time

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


def test_failed_child_means_the_file_is_made_here(tmp_path):
    parent = os.getpid()

    def write(fh):
        fh.write(b"partial ")
        if os.getpid() != parent:
            raise OSError("no space left on the temporary disk")
        fh.write(b"whole")

    made = FileBeside(write)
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
