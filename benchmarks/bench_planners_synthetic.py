"""T-RRT and grid-optimum benchmark on synthetic cost maps (no robot model needed).

Maps: 401 x 361 (4 edges, 3 corners with 90° shifts, smooth valleys, invalid blobs),
10 001 x 361 (100 edges) and 10 001 x 361 with 100 short edges (18.8 mm at l = 100: 0.376° per
row at 2 deg/mm, less than the 1° column step, and corner shifts of -3.6°, off the δα grid: the
geometry of a 100-edge polygonal pocket of radius 300 mm). For each objective it prints the
grid DP time and, over the seeds, the median T-RRT solve time (OMPL ``solve`` of all trees), the
median total time (set-up, snapping and scoring every tree, corner completion), the median and
worst gap to the grid optimum and the failures. ``--trees`` sets the trees per plan (default
``TRRTSettings.trees``).

Usage: python benchmarks/bench_planners_synthetic.py [--seeds 10] [--big-seeds 3] [--skip-big]
       [--trees 8]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from rmp.errors import InfeasibleTaskError
from rmp.planning import gap, plan
from rmp.planning.trrt import TRRTSettings

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from synthetic_maps import synthetic_costmap  # noqa: E402 (the generator lives with the tests)


def bench(cm, label, seeds, time_limit_s, settings):
    print(f"\n{label}: {cm.n_k} x {cm.n_alpha}, {len(cm.junction_rows)} corners")
    print(
        f"{'objective':9} {'grid s':>7} {'trrt solve s':>12} {'trrt total s':>12} "
        f"{'gap med':>8} {'gap max':>8} {'fails':>5}"
    )
    for objective in ("work", "mean", "max"):
        t0 = time.perf_counter()
        grid = plan(cm, "grid", objective)
        t_grid = time.perf_counter() - t0
        solve, total, gaps, fails = [], [], [], 0
        for seed in range(1, seeds + 1):
            try:
                p = plan(
                    cm, "trrt", objective, seed=seed, time_limit_s=time_limit_s, settings=settings
                )
            except InfeasibleTaskError:
                fails += 1
                continue
            assert p.valid and p.value >= grid.value - 1e-12
            solve.append(p.extra["solve_seconds"])
            total.append(p.seconds)
            gaps.append(gap(p.value, grid.value))

        def med(v):
            return float(np.median(v)) if v else float("nan")

        print(
            f"{objective:9} {t_grid:7.3f} {med(solve):12.4f} {med(total):12.4f} "
            f"{med(gaps):8.3f} {max(gaps, default=float('nan')):8.3f} {fails:5d}"
        )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--big-seeds", type=int, default=3)
    ap.add_argument("--map-seed", type=int, default=3)
    ap.add_argument("--time-limit", type=float, default=5.0)
    ap.add_argument("--trees", type=int, default=None)
    ap.add_argument("--skip-big", action="store_true")
    args = ap.parse_args()
    settings = None if args.trees is None else TRRTSettings(trees=args.trees)
    small = synthetic_costmap(n_edges=4, seed=args.map_seed)
    bench(small, "4 edges", args.seeds, args.time_limit, settings)
    if not args.skip_big:
        big = synthetic_costmap(n_edges=100, seed=args.map_seed)
        bench(big, "100 edges", args.big_seeds, 20 * args.time_limit, settings)
        short = synthetic_costmap(
            n_edges=100, edge_length_mm=18.8, shift_deg=-3.6, n_blobs=12, seed=args.map_seed
        )
        bench(short, "100 short edges", args.big_seeds, 20 * args.time_limit, settings)


if __name__ == "__main__":
    main()
