"""The default planner on a family of generated jobs, against the exact grid optimum.

    python benchmarks/bench_planners.py [--jobs 50] [--family-seed 0] [--workers 4]
        [--dk 2] [--dalpha-step 2] [--time-limit 10] [--keep DIR]

Generates ``--jobs`` contour jobs deterministically (``_jobgen.job_family``: convex and
non-convex polygons of 3-40 edges, pockets finished inside and bosses outside with the cutter
4 mm off the edges, placements across the table, machined faces inclined up to 45°), builds each
job's cost map on a coarse grid (``--dk``, ``--dalpha-step``) and plans it, each job in a fresh
process (OMPL's random generator is process-global), with the default planner (T-RRT, the
default seed and time limit) and the grid optimum. Prints one line per job and, over the jobs
the grid solves (goals in brackets):

- success rate of the T-RRT (a fallback to the grid optimum counts as a failure; goal 100 %),
- median and 95th-percentile gap to the grid optimum (goals ≤ 2 %, ≤ 10 %), and the same of
  the best tree's snapped path before its refinement in the tube (``TRRTSettings.refine_deg``),
- median plan time of the T-RRT, and the number of fallbacks.

The family and the seeds are fixed, so the figures can be compared between versions.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))

from _jobgen import job_family  # noqa: E402

_ONE_JOB = r"""
import json, sys, time
from rmp import planning
from rmp.job import load_job
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap
from rmp.settings import PlanOptions, resolve_settings
path, dk, step, time_limit = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
job = load_job(path)
s = resolve_settings(job, PlanOptions(dk=dk, dalpha_step_deg=step, time_limit_s=time_limit))
grid_spec = GridSpec(s.dk, s.dalpha_step_deg, s.wrist_margin_deg)
cm = build_costmap(job, RmpSpace.from_job(job), grid_spec)
common = dict(objective=s.objective.value, rate_deg_per_mm=s.rate_deg_per_mm)
out = {"n_k": cm.n_k, "n_alpha": cm.n_alpha, "edges": len(job.product.edge_ids)}
blocking = planning.find_blocking(cm, s.rate_deg_per_mm)
out["feasible"] = blocking is None
if blocking is None:
    grid = planning.plan(cm, planner="grid", **common)
    out["grid_value"], out["grid_s"] = grid.value, grid.seconds
    t = time.perf_counter()
    try:
        p = planning.plan(
            cm, planner=s.planner.value, seed=s.seed, time_limit_s=s.time_limit_s, **common
        )
        out["value"], out["gap"] = p.value, planning.gap(p.value, grid.value)
        out["fallback"], out["plan_s"] = None, p.seconds
        unrefined = min(v for v in p.extra["unrefined_values"] if v == v)
        out["unrefined_gap"] = planning.gap(unrefined, grid.value)
    except planning.PlannerGaveUp as exc:
        out["fallback"], out["plan_s"] = exc.message, time.perf_counter() - t
else:
    out["blocking"] = blocking.message()
print(json.dumps(out))
"""


def run_job(job: Path, args) -> dict:
    """Plan one job in a fresh interpreter; its figures as a dict."""
    cmd = [sys.executable, "-c", _ONE_JOB, str(job), str(args.dk), str(args.dalpha_step)]
    proc = subprocess.run([*cmd, str(args.time_limit)], capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        return {"error": proc.stderr.strip().splitlines()[-1] if proc.stderr else "crashed"}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def report(jobs: list[Path], results: list[dict]) -> None:
    """One line per job, then the family's figures."""
    for job, r in zip(jobs, results, strict=True):
        name = job.parent.name
        if "error" in r:
            line = f"error: {r['error']}"
        elif not r["feasible"]:
            line = f"infeasible on the grid: {r['blocking']}"
        elif r["fallback"]:
            line = f"T-RRT FAILED ({r['plan_s']:.2f} s): {r['fallback']}"
        else:
            line = (
                f"gap {100 * r['gap']:6.2f} %  T-RRT {r['plan_s']:6.2f} s  grid {r['grid_s']:.2f} s"
            )
        print(f"{name:18} {r.get('n_k', 0):5d} x {r.get('n_alpha', 0):3d}  {line}")
    solved = [r for r in results if r.get("feasible")]
    ok = [r for r in solved if r["fallback"] is None]
    gaps = 100 * np.asarray([r["gap"] for r in ok]) if ok else np.asarray([np.nan])
    raw = 100 * np.asarray([r["unrefined_gap"] for r in ok]) if ok else np.asarray([np.nan])
    times = [r["plan_s"] for r in solved]
    print(f"\njobs: {len(results)}, solved by the grid: {len(solved)}, errors: "
          f"{sum('error' in r for r in results)}")  # fmt: skip
    if not solved:
        return
    print(
        f"T-RRT success on the grid-solved jobs: {100 * len(ok) / len(solved):.1f} % (goal 100 %)"
    )
    print(f"gap to the grid optimum: median {np.median(gaps):.2f} % (goal <= 2 %), "
          f"95th percentile {np.percentile(gaps, 95):.2f} % (goal <= 10 %), "
          f"worst {np.max(gaps):.2f} %")  # fmt: skip
    print(f"  (the best tree's snapped path before the tube refinement: median "
          f"{np.median(raw):.2f} %, 95th percentile {np.percentile(raw, 95):.2f} %)")  # fmt: skip
    print(f"median T-RRT plan time: {np.median(times):.3f} s; fallbacks: {len(solved) - len(ok)}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=50)
    ap.add_argument("--family-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=4)
    ap.add_argument("--dk", type=float, default=2.0)
    ap.add_argument("--dalpha-step", type=float, default=2.0)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--keep", type=Path, default=None, help="write the jobs here and keep them")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        jobs = job_family(root, args.jobs, args.family_seed)
        with ThreadPoolExecutor(args.workers) as pool:
            results = list(pool.map(lambda j: run_job(j, args), jobs))
        report(jobs, results)


if __name__ == "__main__":
    main()
