"""Cold-start benchmark: whole ``rmp`` processes on ``jobs/paper_square``.

    python benchmarks/bench_cold.py [--repeats 5] [--job paper_square] [--against PYTHON]

Each run is a fresh interpreter calling ``rmp.cli.main()`` as the ``rmp`` console script does
(the arguments in ``sys.argv``; it ends the process), so the figures include importing and the
interpreter's exit. Prints
the median wall time, the median CPU time (user + system of the run and of its plotting process,
less sensitive to a busy machine), the peak memory (max RSS of the run's own process) and the
share of runs that drew in a plotting process of

- ``rmp --help`` (goal: no heavy import),
- ``rmp plan job.aml`` with its plots (goal ≤ 1.0 s wall),
- ``rmp plan job.aml --no-plots`` (goal ≤ 0.6 s wall).

The settings are interleaved run by run, so a change in the machine's load touches them alike,
after one untimed run of each. The processes may write and read Python's bytecode cache
(``PYTHONDONTWRITEBYTECODE`` is taken out of their environment), as an installed rmp does: with
``--no-bytecode`` every run compiles rmp's modules from source again (about 0.1 s more).
``--against PYTHON`` runs every setting with that interpreter too (another checkout's venv),
run by run interleaved with this one, and prints both and their differences.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: Runs ``rmp`` with the arguments given as its console script does (``main()`` reads them
#: from ``sys.argv`` and exits the process); reports its own CPU time and peak RSS on stderr.
_RUN = """
import resource, sys
from rmp.cli import main
try:
    main()
finally:
    ru, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    child = ch.ru_utime + ch.ru_stime  # the plotting process, when the run started one
    sys.stderr.write(f"\\nRUSAGE {ru.ru_utime + ru.ru_stime + child} {ru.ru_maxrss} {child}\\n")
"""


def run_once(
    args: list[str], bytecode: bool = True, python: str | None = None
) -> tuple[float, float, float, float]:
    """Wall s, CPU s, max RSS MiB of one ``rmp`` process of ``python`` (default: this
    interpreter, ``sys.executable`` when called) with ``args``, and 1.0 when it drew its plots
    in a plotting process (0.0 when not: no child CPU time)."""
    python = sys.executable if python is None else python
    env = dict(os.environ)
    if bytecode:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    t = time.perf_counter()
    proc = subprocess.run([python, "-c", _RUN, *args], capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        raise SystemExit(f"rmp {' '.join(args)} exited {proc.returncode}: {proc.stderr[-500:]}")
    cpu, rss, child = proc.stderr.rsplit("RUSAGE ", 1)[1].split()
    return wall, float(cpu), float(rss) / 1024.0, float(float(child) > 0.0)


def measure(
    job: Path, repeats: int, bytecode: bool = True
) -> dict[str, tuple[float, float, float, float]]:
    """Median (wall s, CPU s, max RSS MiB) per setting, the settings interleaved, and the
    share of its runs that drew in a plotting process."""
    return compare(job, repeats, [sys.executable], bytecode)[sys.executable]


def compare(
    job: Path, repeats: int, pythons: list[str], bytecode: bool = True
) -> dict[str, dict[str, tuple[float, float, float, float]]]:
    """:func:`measure` for each interpreter of ``pythons``, their runs interleaved."""
    with tempfile.TemporaryDirectory() as tmp:
        settings = {
            "rmp --help": ["--help"],
            "rmp plan (plots)": ["plan", str(job), "--out", f"{tmp}/a", "--quiet"],
            "rmp plan --no-plots": ["plan", str(job), "--out", f"{tmp}/b", "--quiet", "--no-plots"],
        }
        runs = {py: {n: [] for n in settings} for py in pythons}
        for args in settings.values():  # warm-up: caches of the files, fonts and bytecode
            for py in pythons:
                run_once(args, bytecode, py)
        for _ in range(repeats):
            for name, args in settings.items():
                for py in pythons:
                    runs[py][name].append(run_once(args, bytecode, py))
    return {
        py: {
            name: (*(statistics.median(r[i] for r in rs) for i in range(3)),
                   statistics.mean(r[3] for r in rs))
            for name, rs in by_setting.items()
        }
        for py, by_setting in runs.items()
    }  # fmt: skip


def _print(res: dict[str, tuple[float, float, float, float]]) -> None:
    print(f"{'command':24s} {'wall s':>8s} {'CPU s':>8s} {'max RSS MiB':>12s} {'plot proc':>10s}")
    for name, (wall, cpu, rss, child) in res.items():
        print(f"{name:24s} {wall:8.3f} {cpu:8.3f} {rss:12.0f} {child:10.0%}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--job", default="paper_square")
    ap.add_argument("--no-bytecode", action="store_true", help="compile rmp on every run")
    ap.add_argument("--against", metavar="PYTHON", help="another interpreter, interleaved")
    args = ap.parse_args()
    job = REPO / "jobs" / args.job / "job.aml"
    pythons = [sys.executable] + ([args.against] if args.against else [])
    res = compare(job, args.repeats, pythons, not args.no_bytecode)
    print(f"{args.job}, median of {args.repeats}, load average {os.getloadavg()[0]:.2f}")
    for py in pythons:
        if args.against:
            print(f"\n{py}")
        _print(res[py])
    if args.against:
        print(f"\nthis one minus {args.against}")
        for name in res[sys.executable]:
            ours, theirs = res[sys.executable][name], res[args.against][name]
            print(f"{name:24s} {ours[0] - theirs[0]:+8.3f} {ours[1] - theirs[1]:+8.3f}")
    print("plot proc: the share of runs that drew in a plotting process (all of them unless")
    print("RMP_THREADS=1 or fork is missing)")


if __name__ == "__main__":
    main()
