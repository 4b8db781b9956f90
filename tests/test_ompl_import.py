"""The process that imports rmp's OMPL module must exit cleanly (no segfault at exit)."""

import subprocess
import sys

import pytest

pytestmark = pytest.mark.ompl


def test_importing_ompl_module_exits_cleanly():
    code = "import rmp._ompl as m; si = m.base.RealVectorStateSpace(2); print('ok')"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, (proc.returncode, proc.stderr)
    assert proc.stdout.strip() == "ok"


def test_trrt_and_mechanical_work_are_available():
    from rmp._ompl import base, geometric

    assert hasattr(geometric, "TRRT")
    assert hasattr(base, "MechanicalWorkOptimizationObjective")
