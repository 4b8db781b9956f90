"""Benchmark of the collision checks: the cost map's collision layer and the whole-motion check.

The layer: the map of every shipped job built with and without it (median of a few runs each),
the ratio, and how many states the exact test saw; its goal is a ratio of at most 2.

The whole-motion check (``rmp.motion.collisions``, run by every ``rmp plan``): for every job and
a generated 100-edge job, the planned motion's points, the joint samples of its moves and the
median CPU time of the check; ``--oracle`` also times the move-by-move sampling the tests hold it
against (``tests/oracles/collisions.py``), interleaved. Goal (issue 16): with the gouge check
(``bench_gouge.py``) ≤ 0.1 s on paper_square and ≤ 0.6 s on the 100-edge job.

Run: ``python benchmarks/bench_collisions.py [--repeat N] [--edges N] [--oracle] [--no-layer]
[JOB ...]`` (default: every job in ``jobs/``).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from bench_gouge import cpu_medians, job_files, planned_motion

import rmp.rmpspace.collision as layer_module
from rmp.job import load_job
from rmp.motion.collisions import check_motion_collisions, motion_hit_args, move_samples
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


def whole_motion(files, repeat: int, oracle: bool) -> None:
    """The table of the whole-motion check."""
    head = f"{'job':<18} {'points':>7} {'samples':>8} {'check s':>8}"
    print(
        "\nwhole-motion check\n"
        + head
        + (f" {'oracle s':>9}" if oracle else "")
        + "   (median CPU s)"
    )
    if oracle:
        sys.path.insert(0, str(ROOT / "tests"))
        from oracles import collisions as slow
    for aml in files:
        job = load_job(aml)
        motion = planned_motion(job)
        args = motion_hit_args(job, motion)
        samples = len(move_samples(*args)[0])
        fns = {"check": lambda: check_motion_collisions(job, motion)}  # noqa: B023
        if oracle:
            fns["oracle"] = lambda: slow.first_move_hit(*args)  # noqa: B023
        t = cpu_medians(fns, repeat)
        line = f"{job.name:<18} {len(motion.kind):>7} {samples:>8} {t['check']:>8.3f}"
        print(line + (f" {t['oracle']:>9.3f}" if oracle else ""), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("jobs", nargs="*", help="job names under jobs/ (default: all)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--edges", type=int, default=100, help="generated job's edges (0: none)")
    ap.add_argument("--oracle", action="store_true", help="also time the oracle")
    ap.add_argument("--no-layer", action="store_true", help="only the whole-motion check")
    args = ap.parse_args()
    names = args.jobs or sorted(p.parent.name for p in (ROOT / "jobs").glob("*/job.aml"))
    if not args.no_layer:
        layer_table(names, args.repeat)
    with tempfile.TemporaryDirectory() as tmp:
        files = [ROOT / "jobs" / n / "job.aml" for n in names]
        if args.edges:
            files += job_files(args.edges, Path(tmp))[-1:]  # the generated job
        whole_motion(files, args.repeat, args.oracle)


def layer_table(names, repeat: int) -> None:
    """The table of the cost map's collision layer."""
    print(
        f"{'job':<18} {'states':>8} {'without s':>10} {'with s':>8} {'ratio':>6} "
        f"{'judged':>8} {'exact':>7} {'colliding':>9}"
    )
    for name in names:
        job = load_job(ROOT / "jobs" / name / "job.aml")
        space = RmpSpace.from_job(job)
        grid = _grid(job)
        status = build_costmap(job, space, grid).status  # warm-up, and fixes the Status
        off, on = _median_seconds(job, space, grid, status, repeat)
        judged, tested, colliding = _counts(job, space, grid, status)
        states = int(np.prod(build_costmap(job, space, grid, status=status).cost_mm.shape))
        print(
            f"{name:<18} {states:>8} {off:>10.3f} {on:>8.3f} {on / off:>6.2f} "
            f"{judged:>8} {tested:>7} {colliding:>9}"
        )


if __name__ == "__main__":
    main()
