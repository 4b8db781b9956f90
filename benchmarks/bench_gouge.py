"""Benchmark of the gouge check (``rmp.motion.gouge``) on the shipped jobs.

For every shipped job: plans it with the grid optimum, then times the check of the planned
motion (what ``rmp plan`` runs) and of the nominal motion at δα = 0 (what ``rmp inspect``
runs), and prints the motion points, the checked poses, the surface samples and the median
time of each.

Run: ``python benchmarks/bench_gouge.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from rmp.job import load_job
from rmp.motion import build_motion
from rmp.motion import gouge as G
from rmp.pipeline import run_planners
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap
from rmp.settings import PlanOptions, resolve_settings

ROOT = Path(__file__).resolve().parent.parent


def planned_motion(job):
    """The motion ``rmp plan --planner grid`` builds for ``job``."""
    s = resolve_settings(job, PlanOptions(planner="grid"))
    space = RmpSpace.from_job(job)
    spec = GridSpec(s.dk, s.dalpha_step_deg, s.wrist_margin_deg, s.corner_speed_deg_s)
    costmap = build_costmap(job, space, spec, grid_source=s.grid_source, status=s.status)
    return build_motion(job, space, costmap, run_planners(job, costmap, s).planned, s)


def _median_s(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _samples(job, motion) -> tuple[int, int]:
    """Checked poses and surface sample points of a motion."""
    T = np.linalg.inv(job.T_base_part) @ motion.T_base_tcp
    solid = G.ToolSolid.of_job(job)
    sw = G.sweep(T, motion.kind, motion.R_base_feed, solid)
    lo, hi = G._boxes(sw, solid, G.GOUGE_TOL_MM)
    small, step = G._near_triangles(job.mesh, lo, hi, G.GOUGE_SAMPLE_MM)
    return sw.tip.shape[0], int(np.prod(G.SurfaceSamples(small, step, lo, hi).points.shape[:2]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(
        f"{'job':18s} {'points':>6s} {'poses':>6s} {'samples':>8s} {'plan s':>7s} {'inspect s':>9s}"
    )
    for aml in sorted((ROOT / "jobs").glob("*/job.aml")):
        job = load_job(aml)
        motion = planned_motion(job)
        poses, samples = _samples(job, motion)
        plan_s = _median_s(lambda: G.check_gouges(job, motion), args.repeat)  # noqa: B023
        inspect_s = _median_s(lambda: G.nominal_gouge_warning(job), args.repeat)  # noqa: B023
        print(
            f"{job.name:18s} {len(motion.kind):9d} {poses:9d} {samples:9d} "
            f"{plan_s:9.3f} {inspect_s:9.3f}"
        )


if __name__ == "__main__":
    main()
