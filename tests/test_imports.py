"""A run imports only what it uses: checked in fresh interpreters through ``sys.modules``.

``rmp plan --no-plots --quiet`` needs neither plotting (matplotlib) nor the terminal library
(rich), pydantic, trimesh, scipy, the batch runner, multiprocessing, the KRL reader or the
verifier (the gouge check clips and subdivides the surface in numpy); reading a
job (STL, feature edges, selection, tool-centre path) needs neither trimesh nor scipy, and
neither does a run with plots (scene.glb is written in numpy);
``rmp --help`` and ``rmp --version`` import neither numpy nor ``importlib.metadata``.
"""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import PAPER_JOB

_MODULES_AFTER = """
import json, sys
{body}
print("MODULES " + json.dumps(sorted(sys.modules)))
"""


def _modules_after(body: str) -> set[str]:
    """The modules imported after running ``body`` in a fresh interpreter."""
    proc = subprocess.run(
        [sys.executable, "-c", _MODULES_AFTER.format(body=body)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = next(ln for ln in proc.stdout.splitlines() if ln.startswith("MODULES "))
    return set(json.loads(line.split(" ", 1)[1]))


def _top(modules: set[str]) -> set[str]:
    return {m.split(".")[0] for m in modules}


def test_plan_without_plots_imports_only_what_it_uses(tmp_path):
    mods = _modules_after(
        "from rmp.cli import main\n"
        f"code = main(['plan', {str(PAPER_JOB)!r}, '--no-plots', '-q', '-o', {str(tmp_path)!r}])\n"
        "assert code == 0, code"
    )
    assert (tmp_path / "costmap.csv").is_file()
    assert "rmp.pipeline" in mods and "numpy" in mods  # the run did run
    assert not _top(mods) & {"matplotlib", "pydantic", "rich", "trimesh", "scipy", "rtree"}
    unused = {"rmp.batch", "rmp.krl.reader", "rmp.verify", "rmp.output.plots", "rmp.output.scene"}
    assert not mods & (unused | {"multiprocessing"})


def test_reading_a_job_imports_neither_trimesh_nor_scipy():
    mods = _modules_after(
        "from rmp.job import load_job\n"
        f"job = load_job({str(PAPER_JOB)!r})\n"
        "assert job.mesh.is_watertight and len(job.selected) > 0"
    )
    assert "rmp.product.toolpath" in mods
    assert not _top(mods) & {"trimesh", "scipy", "matplotlib"}


def test_plan_with_plots_imports_neither_trimesh_nor_scipy(tmp_path):
    mods = _modules_after(
        "import os\n"
        "os.environ['RMP_THREADS'] = '1'\n"  # no plotting process: all is drawn in this one
        "from rmp.cli import main\n"
        f"code = main(['plan', {str(PAPER_JOB)!r}, '-q', '-o', {str(tmp_path)!r}])\n"
        "assert code == 0, code"
    )
    assert (tmp_path / "scene.glb").is_file() and (tmp_path / "costmap.png").is_file()
    assert {"rmp.output.scene", "rmp.output.plots", "matplotlib"} <= mods | _top(mods)
    assert not _top(mods) & {"trimesh", "scipy"}


def test_help_and_version_import_no_numpy():
    for args in (["--help"], ["--version"]):
        mods = _modules_after(
            "from rmp.cli import main\n"
            f"try:\n    main({args!r})\nexcept SystemExit as e:\n    assert e.code == 0, e.code"
        )
        assert "typer" in mods
        assert not _top(mods) & {"numpy", "pydantic"}
        assert "importlib.metadata" not in mods  # the version is rmp.__version__ itself
