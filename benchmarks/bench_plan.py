"""Planning benchmark: cost map, T-RRT, grid optimum on jobs/paper_square; a 100-edge job.

    python benchmarks/bench_plan.py [--seeds 10] [--edges 100]

Prints, on ``jobs/paper_square``:
- cost-map throughput (states/s, median of 5 builds; goal ≥ 1 000 000),
- T-RRT solve time, median over the seeds, each seed in a fresh process (OMPL's random
  generator can be seeded once per process; goal ≤ 0.1 s),
- T-RRT's median gap to the grid optimum per objective (goal ≤ 10 %),
- grid DP time per objective;
and on a generated job with a 100-edge polygonal pocket: total planning time of ``rmp plan``
(interpretation, cost map, T-RRT, grid optimum, baseline, program; goal ≤ 10 s) and its peak
memory (max RSS of the process; goal ≤ 1 GB).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
JOB = REPO / "jobs" / "paper_square" / "job.aml"

_ONE_SEED = r"""
import json, sys, time
from rmp.job import load_job
from rmp.rmpspace import build_costmap
from rmp import planning
job = load_job(sys.argv[1])
cm = build_costmap(job)
out = {}
objective, seed = sys.argv[2], int(sys.argv[3])
t = time.perf_counter()
p = planning.plan(cm, planner="trrt", objective=objective, seed=seed, time_limit_s=30.0)
out["trrt_s"] = time.perf_counter() - t
t = time.perf_counter()
g = planning.plan(cm, planner="grid", objective=objective)
out["grid_s"] = time.perf_counter() - t
out["gap"] = planning.gap(p.value, g.value)
print(json.dumps(out))
"""


def costmap_throughput(repeats: int = 5) -> tuple[float, int]:
    from rmp.job import load_job
    from rmp.rmpspace import RmpSpace, build_costmap

    job = load_job(JOB)
    space = RmpSpace.from_job(job)
    build_costmap(job, space)  # warm-up
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        cm = build_costmap(job, space)
        times.append(time.perf_counter() - t)
    states = cm.n_k * cm.n_alpha
    return states / statistics.median(times), states


def trrt_runs(objective: str, seeds: int) -> list[dict]:
    runs = []
    for seed in range(1, seeds + 1):
        proc = subprocess.run(
            [sys.executable, "-c", _ONE_SEED, str(JOB), objective, str(seed)],
            capture_output=True,
            text=True,
            check=False,
        )
        if proc.returncode != 0:
            print(f"  seed {seed}: failed: {proc.stderr.strip().splitlines()[-1:]}")
            continue
        runs.append(json.loads(proc.stdout))
    return runs


def big_job(n_edges: int) -> None:
    from _jobgen import write_polygon_job

    with tempfile.TemporaryDirectory() as tmp:
        job = write_polygon_job(Path(tmp) / f"poly{n_edges}", f"poly{n_edges}", n_edges, 300.0)
        cmd = [sys.executable, "-c", "from rmp.cli import main; main()", "plan", str(job),
               "--out", str(Path(tmp) / "out"), "--json", "--quiet", "--no-plots"]  # fmt: skip
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        t = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - t
        peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        if proc.returncode != 0:
            print(f"{n_edges}-edge job: rmp plan exited {proc.returncode}: {proc.stderr.strip()}")
            return
        s = json.loads(proc.stdout)
        cm, plan = s["costmap"], s["plan"]
        print(f"{n_edges}-edge job: {cm['n_k']} x {cm['n_alpha']} = {cm['states']} states")
        print(f"  rmp plan wall time      {wall:8.2f} s   (goal <= 10 s; incl. start-up, files)")
        print(f"  cost map                {cm['seconds']:8.2f} s")
        print(f"  T-RRT                   {plan['seconds']:8.2f} s   gap {s['optimum']['gap']:.2%}")
        print(f"  peak memory (max RSS)   {max(peak_kb, before) / 1024:8.0f} MB (goal <= 1024 MB)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--edges", type=int, default=100)
    args = ap.parse_args()

    rate, states = costmap_throughput()
    print(f"paper_square cost map: {states} states, {rate:,.0f} states/s (goal >= 1,000,000)")
    for objective in ("work", "mean", "max"):
        runs = trrt_runs(objective, args.seeds)
        if not runs:
            print(f"  {objective}: no T-RRT run succeeded")
            continue
        med_t = statistics.median(r["trrt_s"] for r in runs)
        med_gap = statistics.median(r["gap"] for r in runs)
        med_dp = statistics.median(r["grid_s"] for r in runs)
        print(
            f"  {objective:4s}: T-RRT median {med_t * 1000:7.1f} ms over {len(runs)} seeds "
            f"(goal <= 100 ms), median gap to grid optimum {med_gap:6.2%} (goal <= 10 %), "
            f"grid DP {med_dp * 1000:6.1f} ms"
        )
    big_job(args.edges)


if __name__ == "__main__":
    main()
