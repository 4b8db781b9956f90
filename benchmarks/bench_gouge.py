"""Benchmark of the gouge check (``rmp.motion.gouge``) on the shipped jobs and a generated
100-edge job.

For every job: plans it with the grid optimum, then times the check of the planned motion
(what ``rmp plan`` runs) and of the nominal motion at δα = 0 (what ``rmp inspect`` runs), and
prints the motion points, the checked poses, the surface samples and the median CPU time of
each. ``--oracle`` also times the chunk-by-chunk check the tests hold it against
(``tests/oracles/gouge.py``, the check before the pruning), interleaved with it.

Goal (issue 16): the gouge and whole-motion collision checks together ≤ 0.1 s on paper_square
and ≤ 0.6 s on the 100-edge job (see ``bench_collisions.py`` for the other half).

Run: ``python benchmarks/bench_gouge.py [--repeat N] [--edges N] [--oracle]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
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
sys.path.insert(0, str(ROOT / "benchmarks"))


def planned_motion(job):
    """The motion ``rmp plan --planner grid`` builds for ``job``."""
    s = resolve_settings(job, PlanOptions(planner="grid"))
    space = RmpSpace.from_job(job)
    spec = GridSpec(s.dk, s.dalpha_step_deg, s.wrist_margin_deg, s.corner_speed_deg_s)
    costmap = build_costmap(job, space, spec, grid_source=s.grid_source, status=s.status)
    return build_motion(job, space, costmap, run_planners(job, costmap, s).planned, s)


def job_files(edges: int, tmp: Path) -> list[Path]:
    """The shipped jobs and, unless ``edges`` is 0, the generated ``edges``-gon pocket."""
    files = sorted((ROOT / "jobs").glob("*/job.aml"))
    if edges:
        from _jobgen import write_polygon_job

        files.append(write_polygon_job(tmp / f"p{edges}", f"p{edges}", edges))
    return files


def cpu_medians(fns: dict, repeat: int) -> dict:
    """Median CPU seconds of each function, their runs interleaved (a busy machine slows all
    alike)."""
    times = {name: [] for name in fns}
    for _ in range(repeat):
        for name, fn in fns.items():
            t0 = time.process_time()
            fn()
            times[name].append(time.process_time() - t0)
    return {name: statistics.median(t) for name, t in times.items()}


def _samples(job, motion) -> tuple[int, int]:
    """Checked poses and surface sample points of a motion."""
    T = np.linalg.inv(job.T_base_part) @ motion.T_base_tcp
    solid = G.ToolSolid.of_job(job)
    sw = G.sweep(T, motion.kind, motion.R_base_feed, solid)
    lo, hi = G._boxes(sw, solid, G.GOUGE_TOL_MM)
    small, step = G._near_triangles(job.mesh, lo, hi, G.GOUGE_SAMPLE_MM)
    return sw.tip.shape[0], int(np.prod(G.SurfaceSamples(small, step, lo, hi).points.shape[:2]))


def oracle_check(job, motion):
    """The check of ``motion`` by the chunk-by-chunk oracle of the tests."""
    sys.path.insert(0, str(ROOT / "tests"))
    from oracles import gouge as oracle

    T_part_base = np.linalg.inv(job.T_base_part)
    T = T_part_base @ motion.T_base_tcp
    R = T_part_base[:3, :3] @ motion.R_base_feed
    solid = G.ToolSolid.of_job(job)
    return oracle.find_gouge(
        job.mesh, G.sweep(T, motion.kind, R, solid), solid, G.Strip.of_job(job)
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--edges", type=int, default=100, help="generated job's edges (0: none)")
    ap.add_argument("--oracle", action="store_true", help="also time the oracle")
    args = ap.parse_args()
    head = (
        f"{'job':18s} {'points':>7s} {'poses':>7s} {'samples':>9s} {'plan s':>8s} {'inspect s':>9s}"
    )
    print(head + (f" {'oracle s':>9s}" if args.oracle else "") + "   (median CPU s)")
    with tempfile.TemporaryDirectory() as tmp:
        for aml in job_files(args.edges, Path(tmp)):
            job = load_job(aml)
            motion = planned_motion(job)
            poses, samples = _samples(job, motion)
            fns = {
                "plan": lambda: G.check_gouges(job, motion),  # noqa: B023
                "inspect": lambda: G.nominal_gouge_warning(job),  # noqa: B023
            }
            if args.oracle:
                fns["oracle"] = lambda: oracle_check(job, motion)  # noqa: B023
            t = cpu_medians(fns, args.repeat)
            line = (
                f"{job.name:18s} {len(motion.kind):7d} {poses:7d} {samples:9d} "
                f"{t['plan']:8.3f} {t['inspect']:9.3f}"
            )
            print(line + (f" {t['oracle']:9.3f}" if args.oracle else ""), flush=True)


if __name__ == "__main__":
    main()
