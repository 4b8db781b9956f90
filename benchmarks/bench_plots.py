"""CPU time of drawing costmap.png and deviation.png, in one process and in fresh ones.

    python benchmarks/bench_plots.py [--repeat 7] [--fresh 7] [--edges N] [JOB ...]
    python benchmarks/bench_plots.py --timeline N [--against PYTHON] [JOB]

Plans each job (default paper_square; ``--edges N`` adds the generated N-edge pocket of
``_jobgen.py``) once in this process with ``RMP_THREADS=1`` and keeps the arguments of its two
figure calls (``rmp.output.plots.costmap_png`` and ``deviation_png``, as a run makes them).
Then prints per figure the median CPU time of the call repeated in this process, the median
CPU time of the first call in a fresh interpreter that imported ``rmp.output.plots`` and then
draws that one figure (as a lane of the plotting process does), the median CPU time of that
import, and the PNG's size.

``--timeline N`` instead runs ``rmp plan JOB`` (with plots) in N fresh processes, after one
untimed run, and prints the median time from the process's start of each step of the run
and of its plotting lanes: the job read, the map and the plan made, each picture sent, each
lane ready, each figure's drawing started and ended, the run's own part done (the pictures
are then waited for) and its end. ``--against PYTHON`` runs another checkout's interpreter in
alternation with this one and prints both columns.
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


#: One traced ``rmp plan``: the times (s from the process's start) of the steps of the run and
#: of its plotting lanes, one line each to the file in ``RMP_BENCH_TRACE``.
_TRACE = """
import os, sys, time
def _started():
    with open(f"/proc/{os.getpid()}/stat") as f:
        ticks = int(f.read().rsplit(")", 1)[1].split()[19])
    with open("/proc/uptime") as f:
        up = float(f.read().split()[0])
    return time.time() - (up - ticks / os.sysconf("SC_CLK_TCK"))
try:
    T0 = _started()
except OSError:
    T0 = time.time()
LOG = os.environ["RMP_BENCH_TRACE"]
def log(what):
    with open(LOG, "a") as f:
        f.write(f"{time.time() - T0:.4f} {os.getpid()} {what}\\n")
from rmp.output import plot_worker
import rmp.pipeline, rmp.pipeline_drawing
def traced(owner, name, start=None, end=None):
    real = getattr(owner, name, None)
    if real is None:
        return
    def call(*args, **kwargs):
        if start: log(start(*args) if callable(start) else start)
        out = real(*args, **kwargs)
        if end: log(end)
        return out
    setattr(owner, name, call)
real_function = plot_worker.drawing_function
def drawing_function(name):
    function = real_function(name)
    def call(*args, **kwargs):
        log(f"{name}: drawing starts")
        out = function(*args, **kwargs)
        log(f"{name}: drawing ends")
        return out
    return call
plot_worker.drawing_function = drawing_function
traced(plot_worker, "_lane", start=lambda conn: "lane ready")
traced(rmp.pipeline_drawing.Drawing, "_add", start=lambda self, name, call: (
    f"{name} sent" if name not in self._calls else "-"))
traced(rmp.pipeline_drawing.Drawing, "write", start="run's own part done, waits for pictures",
       end="pictures written")
traced(rmp.pipeline, "load_job", end="job read")
traced(rmp.pipeline, "build_costmap", end="cost map made")
traced(rmp.pipeline, "run_planners", end="plans made")
traced(rmp.pipeline, "check_motion_collisions", end="whole-motion check done")
from rmp.cli import main
try:
    code = main(sys.argv[1:])
finally:
    log("run ends")
sys.exit(code)
"""


def timeline_once(python: str, job_aml: Path, out: Path) -> dict[str, float]:
    """Seconds from the process's start of each traced step of one ``rmp plan`` by ``python``
    (the first time of each; the lanes numbered in the order they are ready)."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env.pop("RMP_THREADS", None)
    with tempfile.NamedTemporaryFile("r", suffix=".trace") as trace:
        env["RMP_BENCH_TRACE"] = trace.name
        cmd = [python, "-c", _TRACE, "plan", str(job_aml), "-q", "-o", str(out)]
        subprocess.run(cmd, capture_output=True, text=True, check=True, env=env)
        steps: dict[str, float] = {}
        lanes = 0
        for line in trace.read().splitlines():
            t, _, what = line.split(" ", 2)
            if what == "lane ready":
                what, lanes = f"lane {lanes} ready", lanes + 1
            if what != "-":
                steps.setdefault(what, float(t))
    return steps


def timeline(job_aml: Path, runs: int, pythons: list[str]) -> None:
    """Print the median time of each step of ``runs`` traced plans per interpreter."""
    got: dict[str, list[dict[str, float]]] = {py: [] for py in pythons}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(runs + 1):  # the first runs warm the file and bytecode caches
            for py in pythons:
                steps = timeline_once(py, job_aml, Path(tmp) / "out")
                if i:
                    got[py].append(steps)
    first = got[pythons[0]]
    names = sorted({n for r in first for n in r},
                   key=lambda n: statistics.median(r[n] for r in first if n in r))  # fmt: skip
    print(f"{job_aml.parent.name}: s from the process's start, median of {runs}, "
          f"load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    print(f"{'step':44s}" + "".join(f" {Path(py).parents[2].name[:12]:>12s}" for py in pythons))
    for name in names:
        cells = []
        for py in pythons:
            times = [r[name] for r in got[py] if name in r]
            cells.append(f" {statistics.median(times):12.3f}" if times else f" {'-':>12s}")
        print(f"{name:44s}" + "".join(cells))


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
    ap.add_argument("--timeline", type=int, default=0, metavar="N", help="N traced plans")
    ap.add_argument("--against", metavar="PYTHON", help="with --timeline: another interpreter")
    args = ap.parse_args()
    if args.timeline:
        pythons = [sys.executable] + ([args.against] if args.against else [])
        job = args.jobs[0]
        timeline(REPO / "jobs" / job / "job.aml", args.timeline, pythons)
        return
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
