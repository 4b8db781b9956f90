"""Run the benchmarks and print one table of their figures: figure, goal, value, pass/fail.

    python benchmarks/run_all.py [--quick] [--out FILE]

``--quick`` (about 2 minutes) runs fewer repeats and seeds and leaves out the 200-edge job and
the batch, load, family, compensation, gouge and collision benchmarks; without it everything
runs (much longer), and the output of the benchmarks that only print (``bench_batch``,
``bench_load``, ``bench_planners``, ``bench_planners_synthetic``, ``bench_compensation``,
``bench_gouge``, ``bench_collisions``, ``bench_plots``) follows the table.
The load average of the machine is printed before and after: on a busy machine wall times
are inflated (the CPU-time figures less so). ``benchmarks/README.md`` lists every benchmark.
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

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_cold  # noqa: E402
import bench_plan  # noqa: E402
import bench_resource  # noqa: E402

#: The benchmarks that only print, run in full mode: (script, arguments).
PRINTING = [
    ("bench_batch.py", ["--repeats", "3"]),
    ("bench_compensation.py", []),
    ("bench_gouge.py", ["--repeat", "5"]),
    ("bench_collisions.py", ["--repeat", "3"]),
    ("bench_load.py", ["--jobs", "20", "60"]),
    ("bench_planners_synthetic.py", ["--seeds", "5", "--big-seeds", "2"]),
    ("bench_planners.py", ["--jobs", "50"]),
    ("bench_plots.py", ["--repeat", "5", "--fresh", "3"]),
]


class Table:
    """Rows of (figure, goal, value, verdict); a verdict of None is a figure without a goal."""

    def __init__(self) -> None:
        self.rows: list[tuple[str, str, str, bool | None]] = []

    def add(self, figure: str, goal: str, value: str, ok: bool | None) -> None:
        self.rows.append((figure, goal, value, ok))
        print(f"  {figure}: {value} ({goal}){'' if ok is None else ' ok' if ok else ' MISSED'}")

    def render(self) -> str:
        w = [
            max(len(r[i]) for r in self.rows + [("figure", "goal", "value", None)])
            for i in (0, 1, 2)
        ]
        lines = [f"{'figure':<{w[0]}}  {'goal':<{w[1]}}  {'value':>{w[2]}}  result"]
        lines.append("-" * len(lines[0]))
        for fig, goal, value, ok in self.rows:
            verdict = "-" if ok is None else "pass" if ok else "FAIL"
            lines.append(f"{fig:<{w[0]}}  {goal:<{w[1]}}  {value:>{w[2]}}  {verdict}")
        return "\n".join(lines)


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f} on {os.cpu_count()} cores"


def cold(table: Table, repeats: int) -> None:
    res = bench_cold.measure(bench_cold.REPO / "jobs" / "paper_square" / "job.aml", repeats)
    wall, cpu, *_ = res["rmp --help"]
    table.add("rmp --help, wall (median)", "info", f"{wall:.3f} s", None)
    wall, cpu, rss, child = res["rmp plan (plots)"]
    table.add("rmp plan paper_square, plots, wall", "<= 1.0 s", f"{wall:.3f} s", wall <= 1.0)
    table.add("  the same, CPU time", "info", f"{cpu:.3f} s", None)
    table.add("  the same, peak memory", "info", f"{rss:.0f} MB", None)
    table.add("  runs drawing in a plotting process", "info", f"{child:.0%}", None)
    wall, cpu, *_ = res["rmp plan --no-plots"]
    table.add("rmp plan paper_square --no-plots, wall", "<= 0.6 s", f"{wall:.3f} s", wall <= 0.6)
    table.add("  the same, CPU time", "info", f"{cpu:.3f} s", None)


def resource_chain(table: Table, repeat: int) -> None:
    rate = bench_resource.chain_rate(repeat)
    goal = bench_resource.CHAIN_GOAL_STATES_PER_S
    table.add("state-cost chain, one core", f">= {goal / 1e6:.1f} M states/CPU s",
              f"{rate / 1e6:.2f} M", rate >= goal)  # fmt: skip


def planning(table: Table, seeds: int) -> None:
    rate, _ = bench_plan.costmap_throughput()
    table.add("cost map paper_square (wall)", ">= 1.0 M states/s", f"{rate / 1e6:.2f} M",
              rate >= 1e6)  # fmt: skip
    runs = bench_plan.trrt_runs("work", seeds)
    med = statistics.median(r["trrt_s"] for r in runs) if runs else float("nan")
    gap = statistics.median(r["gap"] for r in runs) if runs else float("nan")
    goal = bench_plan.TRRT_GOAL_S
    table.add(f"T-RRT paper_square, median of {len(runs)} seeds", f"<= {goal * 1000:g} ms",
              f"{med * 1000:.1f} ms", med <= goal)  # fmt: skip
    table.add("  its median gap to the grid optimum", "<= 10 %", f"{gap:.2%}", gap <= 0.10)


def threads(table: Table, repeats: int) -> None:
    r = bench_plan.costmap_threads(40, repeats)
    goal = bench_plan.THREADS_GOAL
    table.add(f"cost map on 2 threads ({r['states'] / 1e6:.1f} M states), speed-up",
              f">= {goal}x", f"{r['speedup']:.2f}x", r["speedup"] >= goal)  # fmt: skip
    table.add("  the same bytes as on 1 thread", "yes", "yes" if r["same"] else "no", r["same"])


def long_jobs(table: Table, edges: list[int]) -> None:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in edges:
            rows.append(bench_plan.plan_generated(n, Path(tmp)))
    for r in rows:
        us = 1e6 * r["wall"] / r["states"]
        if r["edges"] == 100:
            goal_s, goal_mb = bench_plan.BIG_JOB_GOAL_S, bench_plan.BIG_JOB_GOAL_MB
            table.add("100-edge job, rmp plan --no-plots, wall", f"<= {goal_s:g} s",
                      f"{r['wall']:.2f} s", r["wall"] <= goal_s)  # fmt: skip
            table.add("  its peak memory", f"<= {goal_mb:g} MB", f"{r['peak_mb']:.0f} MB",
                      r["peak_mb"] <= goal_mb)  # fmt: skip
            table.add("  its CPU time (all threads)", "info", f"{r['cpu']:.2f} s", None)
        table.add(f"{r['edges']}-edge job ({r['states'] / 1e6:.2f} M states), wall",
                  "info", f"{r['wall']:.2f} s = {us:.2f} us/state", None)  # fmt: skip
    big = [r for r in rows if r["edges"] >= 50]
    if len(big) >= 2:  # linear: the time per state does not grow (start-up weighs on small jobs)
        per = [r["wall"] / r["states"] for r in big]
        ratio = per[-1] / per[0]
        table.add(f"us/state, {big[-1]['edges']} vs {big[0]['edges']} edges (linear cost)",
                  "<= 1.2", f"{ratio:.2f}", ratio <= 1.2)  # fmt: skip


def printing_benchmarks() -> list[str]:
    out = []
    for script, args in PRINTING:
        t = time.perf_counter()
        proc = subprocess.run([sys.executable, str(HERE / script), *args], capture_output=True,
                              text=True, check=False)  # fmt: skip
        took = time.perf_counter() - t
        head = f"== {script} {' '.join(args)} ({took:.0f} s, exit {proc.returncode})"
        print(head)
        out += [head, proc.stdout.rstrip(), proc.stderr.strip()[-2000:] if proc.returncode else ""]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, no long benchmarks")
    ap.add_argument("--out", type=Path, help="also write the table to this file")
    args = ap.parse_args()
    quick = args.quick
    start = load()
    print(f"rmp benchmarks ({'quick' if quick else 'full'}), {start}")
    t0 = time.perf_counter()
    table = Table()
    cold(table, 3 if quick else 5)
    resource_chain(table, 5 if quick else 9)
    planning(table, 5 if quick else 10)
    threads(table, 1 if quick else 3)
    long_jobs(table, [25, 50, 100] if quick else [25, 50, 100, 200])
    extra = [] if quick else printing_benchmarks()
    text = "\n".join(
        [
            f"rmp benchmarks ({'quick' if quick else 'full'}); before: {start}; after: {load()}; "
            f"{time.perf_counter() - t0:.0f} s",
            table.render(),
            *extra,
        ]  # fmt: skip
    )
    print("\n" + text)
    if args.out:
        args.out.write_text(text + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
