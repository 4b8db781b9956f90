"""Benchmark of the cost map's collision layer: the map of every shipped job built with and
without it (median of a few runs each), the ratio, and how many states the exact test saw.

Run: ``python benchmarks/bench_collisions.py [--repeat N] [JOB ...]`` (default: every job in
``jobs/``). The goal of the layer is a ratio of at most 2.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import rmp.rmpspace.collision as layer_module
from rmp.job import load_job
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap
from rmp.settings import PlanOptions, resolve_settings

ROOT = Path(__file__).resolve().parent.parent


def _grid(job) -> GridSpec:
    s = resolve_settings(job, PlanOptions(planner="grid"))
    return GridSpec(
        s.dk,
        s.dalpha_step_deg,
        s.wrist_margin_deg,
        s.corner_speed_deg_s,
        clearance_mm=s.collision_clearance_mm,
    )


def _median_seconds(job, space, grid, status, repeat: int) -> tuple[float, float]:
    """Median seconds of the map without and with the layer, the runs interleaved (so a busy
    machine slows both alike)."""
    times = {False: [], True: []}
    for _ in range(repeat):
        for on in (False, True):
            t0 = time.perf_counter()
            build_costmap(job, space, replace(grid, collisions=on), status=status)
            times[on].append(time.perf_counter() - t0)
    return statistics.median(times[False]), statistics.median(times[True])


def _counts(job, space, grid, status) -> tuple[int, int, int]:
    """States judged, states the exact test saw, and colliding states of one map."""
    seen = []
    original = layer_module.collision_layer

    def counting(*args, **kwargs):
        out = original(*args, **kwargs)
        seen.append((int(np.count_nonzero(args[3])), out.tested))
        return out

    layer_module.collision_layer = counting
    try:
        cm = build_costmap(job, space, grid, status=status)
    finally:
        layer_module.collision_layer = original
    judged, tested = (sum(v) for v in zip(*seen, strict=True)) if seen else (0, 0)
    return judged, tested, int(np.count_nonzero(cm.collision_pair >= 0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("jobs", nargs="*", help="job names under jobs/ (default: all)")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    names = args.jobs or sorted(p.parent.name for p in (ROOT / "jobs").glob("*/job.aml"))
    print(
        f"{'job':<18} {'states':>8} {'without s':>10} {'with s':>8} {'ratio':>6} "
        f"{'judged':>8} {'exact':>7} {'colliding':>9}"
    )
    for name in names:
        job = load_job(ROOT / "jobs" / name / "job.aml")
        space = RmpSpace.from_job(job)
        grid = _grid(job)
        status = build_costmap(job, space, grid).status  # warm-up, and fixes the Status
        off, on = _median_seconds(job, space, grid, status, args.repeat)
        judged, tested, colliding = _counts(job, space, grid, status)
        states = int(np.prod(build_costmap(job, space, grid, status=status).cost_mm.shape))
        print(
            f"{name:<18} {states:>8} {off:>10.3f} {on:>8.3f} {on / off:>6.2f} "
            f"{judged:>8} {tested:>7} {colliding:>9}"
        )


if __name__ == "__main__":
    main()
