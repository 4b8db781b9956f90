"""CPU time of drawing costmap.png and deviation.png, in one process and in fresh ones.

    python benchmarks/bench_plots.py [--repeat 7] [--fresh 7] [--edges N] [JOB ...]

Plans each job (default paper_square; ``--edges N`` adds the generated N-edge pocket of
``_jobgen.py``) once in this process with ``RMP_THREADS=1`` and keeps the arguments of its two
figure calls (``rmp.output.plots.costmap_png`` and ``deviation_png``, as a run makes them).
Then prints per figure the median CPU time of the call repeated in this process, the median
CPU time of the first call in a fresh interpreter that imported ``rmp.output.plots`` and then
draws that one figure (as a lane of the plotting process does), the median CPU time of that
import, and the PNG's size.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import pickle
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_scene import cpu_ms

REPO = Path(__file__).resolve().parents[1]
FIGURES = ("costmap_png", "deviation_png")

#: One fresh interpreter: import the plots, then draw one figure from pickled arguments.
_FRESH = """
import pickle, sys, time
t0 = time.process_time()
from rmp.output import plots
t1 = time.process_time()
with open(sys.argv[1], "rb") as f:
    args, kwargs = pickle.load(f)
t2 = time.process_time()
getattr(plots, sys.argv[2])(*args, **kwargs)
print(t1 - t0, time.process_time() - t2)
"""


def figure_calls(job_aml: Path, out: Path) -> dict[str, tuple[tuple, dict]]:
    """The arguments of the figure calls of a plan of ``job_aml`` (written to ``out``)."""
    from rmp.cli import main
    from rmp.output import plots

    got: dict[str, tuple[tuple, dict]] = {}
    real = {name: getattr(plots, name) for name in FIGURES}

    def capture(name):
        def call(*args, **kwargs):
            got[name] = (args, kwargs)
            return real[name](*args, **kwargs)

        return call

    for name in FIGURES:
        setattr(plots, name, capture(name))
    try:
        with contextlib.redirect_stderr(io.StringIO()):  # the run's warnings
            code = main(["plan", str(job_aml), "-q", "-o", str(out)])
    finally:
        for name in FIGURES:
            setattr(plots, name, real[name])
    if code != 0:
        raise SystemExit(f"rmp plan {job_aml} failed ({code})")
    return got


def fresh_ms(pickled: Path, name: str, runs: int) -> tuple[float, float]:
    """Median CPU ms of importing the plots and of the first ``name`` call, fresh processes."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    imports, firsts = [], []
    for _ in range(runs + 1):  # the first run warms the file and bytecode caches
        cmd = [sys.executable, "-c", _FRESH, str(pickled), name]
        out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env).stdout
        imp, first = map(float, out.split())
        imports.append(imp)
        firsts.append(first)
    return 1e3 * statistics.median(imports[1:]), 1e3 * statistics.median(firsts[1:])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("jobs", nargs="*", default=["paper_square"])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--fresh", type=int, default=7)
    ap.add_argument("--edges", type=int, default=0, help="also the generated N-edge pocket")
    args = ap.parse_args()
    os.environ["RMP_THREADS"] = "1"  # the figures drawn in this process: their calls captured
    from rmp.output import plots

    print(f"load average {os.getloadavg()[0]:.2f}; CPU ms, medians")
    print(
        f"{'job':14s} {'figure':14s} {'same process':>12s} {'fresh':>8s} {'import':>8s} {'kB':>6s}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        jobs = [(job, REPO / "jobs" / job / "job.aml") for job in args.jobs]
        if args.edges:
            sys.path.insert(0, str(REPO / "benchmarks"))
            from _jobgen import write_polygon_job

            name = f"polygon{args.edges}"
            jobs.append((name, write_polygon_job(Path(tmp) / name, name, args.edges)))
        for job, aml in jobs:
            calls = figure_calls(Path(aml), Path(tmp) / f"{job}-out")
            for name in FIGURES:
                a, kw = calls[name]
                pickled = Path(tmp) / f"{job}-{name}.pickle"
                pickled.write_bytes(pickle.dumps((a, kw)))
                same = cpu_ms(lambda a=a, kw=kw, name=name: getattr(plots, name)(*a, **kw),
                              args.repeat, warm=True)  # fmt: skip
                imp, first = fresh_ms(pickled, name, args.fresh)
                kb = len(getattr(plots, name)(*a, **kw)) / 1e3
                print(f"{job:14s} {name:14s} {same:12.0f} {first:8.0f} {imp:8.0f} {kb:6.0f}")


if __name__ == "__main__":
    main()
