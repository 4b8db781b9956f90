"""The console script's process collects its young objects rarely (``rmp.cli.main()`` raises the
collector's first threshold); a caller that runs a command in its own process keeps its own."""

from __future__ import annotations

import gc
import subprocess
import sys

from conftest import PAPER_JOB

from rmp import cli

#: Runs ``rmp ARGS`` as the console script does; at exit prints the collector's thresholds and
#: how many young-generation collections ran once ``main`` had started.
_CODE = """
import atexit, gc, sys
young = []
gc.callbacks.append(lambda phase, info: phase == "stop" and info["generation"] == 0
                    and young.append(1))
atexit.register(lambda: print(gc.get_threshold()[0], len(young), file=sys.stderr))
from rmp.cli import main
young.clear()
main()
"""


def test_the_console_script_collects_young_objects_rarely(tmp_path):
    args = ["plan", str(PAPER_JOB), "-o", str(tmp_path / "out"), "--no-plots", "--quiet"]
    proc = subprocess.run([sys.executable, "-c", _CODE, *args], capture_output=True, text=True,
                          timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    threshold, collections = map(int, proc.stderr.split()[-2:])
    assert threshold == cli.GC_YOUNG_THRESHOLD
    assert collections < 10  # a whole plan run (with the default threshold: about 100)
    assert (tmp_path / "out" / "paper_square.src").is_file()


def test_a_command_run_in_a_callers_process_keeps_its_thresholds(capsys):
    before = gc.get_threshold()
    assert cli.main(["--version"]) == 0
    assert gc.get_threshold() == before
