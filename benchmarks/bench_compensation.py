"""Benchmark of offline deflection compensation (``rmp.resource.compensate``).

Compensates the TCP poses of a straight 1 m edge (cutter pointing down, the process force in the
feed frame) for 1 000 and 20 000 points and prints the median poses/s, the Newton steps and the
largest residual.

Run: ``python benchmarks/bench_compensation.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from rmp.resource import (
    GRAVITY_FLOOR_MM_S2,
    compensate,
    ik_for_status,
    load_end_effector,
    load_robot,
)

ROOT = Path(__file__).resolve().parent.parent
ROBOT = ROOT / "cells" / "robots" / "kuka_kr270_r2700_ultra.toml"
TOOL = ROOT / "cells" / "tools" / "milling_spindle_offaxis.toml"


def edge_poses(n: int):
    """``n`` TCP poses (n, 4, 4) along a 1 m edge and the process force in the base frame (3,)."""
    k = np.linspace(0.0, 1.0, n)
    start, end = np.array([1600.0, -500.0, 600.0]), np.array([1600.0, 500.0, 600.0])
    x = (end - start) / np.linalg.norm(end - start)
    z = np.array([0.0, 0.0, -1.0])
    R = np.column_stack([x, np.cross(z, x), z])
    T = np.zeros((n, 4, 4))
    T[:, :3, :3] = R
    T[:, :3, 3] = start + k[:, None] * (end - start)
    T[:, 3, 3] = 1.0
    return T, R @ np.array([-60.0, 180.0, 25.0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    robot, ee = load_robot(ROBOT), load_end_effector(TOOL)
    for n in (1_000, 20_000):
        T, force = edge_poses(n)
        q0, ok = ik_for_status(robot, T @ np.linalg.inv(ee.T_flange_tcp), 2)
        q0 = np.asarray(q0)[np.asarray(ok, bool)]
        T = T[np.asarray(ok, bool)]
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            res = compensate(robot, ee, T, q0, GRAVITY_FLOOR_MM_S2, force)
            times.append(time.perf_counter() - t0)
        t = statistics.median(times)
        print(
            f"compensate {len(T):6d} poses: {len(T) / t:10.0f} poses/s, "
            f"{res.iterations} Newton steps, residual max {res.residual_mm.max() * 1e3:.3f} µm, "
            f"{res.residual_deg.max():.2e} deg"
        )


if __name__ == "__main__":
    main()
