"""Install check: the built wheel in a fresh venv plans a shipped job with and without OMPL.

    python benchmarks/check_install.py [--python PY ...] [--job paper_square] [--keep]

Builds rmp's wheel once, then for every interpreter (default: this one) creates a fresh venv,
``pip install``s the wheel (pip applies the OMPL marker: OMPL comes only on Linux x86_64/aarch64
with CPython 3.10-3.12), and runs ``rmp plan`` (default planner) and ``rmp verify`` on the job
outside the repository. Where pip installed OMPL it is then uninstalled and the job planned again,
so every interpreter also shows the run without OMPL: the grid optimum with its notice, and
``--planner trrt`` refused with exit 2. Prints one row per run with the times; exits 1 when a
check fails.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def sh(*cmd, cwd=None, check=True) -> subprocess.CompletedProcess:
    proc = subprocess.run(list(map(str, cmd)), capture_output=True, text=True, cwd=cwd)
    if check and proc.returncode != 0:
        raise SystemExit(f"failed ({proc.returncode}): {' '.join(map(str, cmd))}\n{proc.stderr}")
    return proc


def build_wheel(dest: Path) -> Path:
    sh(sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", dest, REPO)
    return next(dest.glob("rmp-*.whl"))


def venv_tool(venv: Path, name: str) -> Path:
    return venv / ("Scripts" if os.name == "nt" else "bin") / name


def plan_and_verify(venv: Path, job: Path, work: Path, tag: str) -> dict:
    """``rmp plan`` (default planner) and ``rmp verify`` of ``job``; ``--planner trrt`` too."""
    rmp = venv_tool(venv, "rmp")
    out = work / f"out-{tag}"
    t0 = time.perf_counter()
    proc = sh(rmp, "plan", job, "--out", out, "--json", "--quiet", cwd=work, check=False)
    seconds = time.perf_counter() - t0
    row = {"plan_exit": proc.returncode, "plan_s": seconds, "stderr": proc.stderr.strip()}
    if proc.returncode != 0:
        return row
    summary = json.loads(proc.stdout)
    row.update(planner=summary["planner"], fallback=summary["planner_fallback"])
    src = out / f"{summary['program']}.src"
    row["verify_exit"] = sh(rmp, "verify", src, "--job", job, cwd=work, check=False).returncode
    trrt = sh(rmp, "plan", job, "--out", work / f"trrt-{tag}", "--planner", "trrt", "--quiet",
              "--no-plots", cwd=work, check=False)  # fmt: skip
    row["trrt_exit"] = trrt.returncode
    return row


def check_python(python: str, wheel: Path, job: Path, root: Path) -> list[dict]:
    """Fresh venv for ``python``, install the wheel, plan with OMPL as pip left it, then without."""
    version = sh(python, "-c", "import sys; print('%d.%d' % sys.version_info[:2])").stdout.strip()
    venv = root / f"venv-{version}"
    t0 = time.perf_counter()
    sh(python, "-m", "venv", venv)
    pip = venv_tool(venv, "python")
    sh(pip, "-m", "pip", "install", "--quiet", wheel)
    install_s = time.perf_counter() - t0
    has_ompl = sh(pip, "-m", "pip", "show", "ompl", check=False).returncode == 0
    base = {"python": version, "install_s": install_s, "pip_installed_ompl": has_ompl}
    rows = [{**base, "ompl": has_ompl, **plan_and_verify(venv, job, root, f"{version}-a")}]
    if has_ompl:
        sh(pip, "-m", "pip", "uninstall", "--quiet", "--yes", "ompl")
        rows.append({**base, "ompl": False, **plan_and_verify(venv, job, root, f"{version}-b")})
    return rows


def passed(row: dict) -> bool:
    if row.get("plan_exit") != 0 or row.get("verify_exit") != 0:
        return False
    if row["ompl"]:
        return row["planner"] == "trrt" and row["fallback"] is None and row["trrt_exit"] == 0
    notice = "warning: T-RRT is not available" in row["stderr"]
    return row["planner"] == "grid" and bool(row["fallback"]) and notice and row["trrt_exit"] == 2


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--python", action="append", help="interpreter(s) to test (default: this)")
    ap.add_argument("--job", default="paper_square", help="shipped job to plan")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = ap.parse_args()
    job = REPO / "jobs" / args.job / "job.aml"
    root = Path(tempfile.mkdtemp(prefix="rmp-install-"))
    try:
        t0 = time.perf_counter()
        wheel = build_wheel(root / "dist")
        print(f"wheel {wheel.name} built in {time.perf_counter() - t0:.1f} s")
        rows = []
        for python in args.python or [sys.executable]:
            rows += check_python(python, wheel, job, root)
        print("python  pip→ompl  ompl  install s  plan s  planner  verify  --planner trrt  ok")
        for r in rows:
            print(
                f"{r['python']:<7} {'yes' if r['pip_installed_ompl'] else 'no':<9} "
                f"{'yes' if r['ompl'] else 'no':<5} {r['install_s']:>9.1f} "
                f"{r['plan_s']:>7.1f}  {r.get('planner', '—'):<8} {r.get('verify_exit', '—')!s:<7} "
                f"exit {r.get('trrt_exit', '—')!s:<10} {'yes' if passed(r) else 'NO'}"
            )
            if not passed(r):
                print(f"  stderr: {r['stderr']}")
        return 0 if all(passed(r) for r in rows) else 1
    finally:
        if args.keep:
            print(f"kept {root}")
        else:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
