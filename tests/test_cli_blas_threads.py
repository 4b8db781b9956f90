"""The command line runs numpy on one BLAS thread per process unless the user asks for more
(``rmp.cli`` sets ``OPENBLAS_NUM_THREADS`` before numpy is imported)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

#: Imports the command line, then numpy; prints the variable and the process's threads.
_CODE = (
    "import os, rmp.cli, numpy; "
    "print(os.environ['OPENBLAS_NUM_THREADS'], len(os.listdir('/proc/self/task')))"
)


def _run(env: dict) -> list[str]:
    proc = subprocess.run([sys.executable, "-c", _CODE], capture_output=True, text=True,
                          env=env, timeout=120)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.split()


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs /proc")
def test_one_blas_thread_unless_the_user_sets_it():
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    assert _run(env) == ["1", "1"]  # numpy imported, and still the main thread alone
    assert _run({**env, "OPENBLAS_NUM_THREADS": "3"})[0] == "3"
