"""Benchmark of the resource model's state-cost chain (IK → torques → compliance → δx).

Builds 401 × 361 = 144 761 TCP poses (a straight 1 m edge on a table 600 mm above the robot's
mounting face, cutter pointing down, times tool rotations of -180°..180° about the tool axis,
off-axis milling spindle), evaluates them several times and prints the median states/s of the
whole chain and of each stage on its own (wall time), and the chain's states per CPU second of
this process (one core: the chain itself runs on one thread), as the cost map runs it (q, δx
and |δx|; goal ≥ 2 500 000) and keeping every state's joint torques and deflections.

Run: ``python benchmarks/bench_resource.py [--repeat N] [--status S]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from rmp.resource import (
    GRAVITY_FLOOR_MM_S2,
    evaluate_tcp_poses,
    ik_tcp_for_status,
    joint_deflection,
    joint_torques,
    load_end_effector,
    load_robot,
    tcp_deviation,
)

ROOT = Path(__file__).resolve().parent.parent
ROBOT = ROOT / "cells" / "robots" / "kuka_kr270_r2700_ultra.toml"
TOOL = ROOT / "cells" / "tools" / "milling_spindle_offaxis.toml"


def edge_poses(n_k: int = 401, n_alpha: int = 361):
    """TCP poses (n_k·n_alpha, 4, 4) and the process force in the base frame (n_k·n_alpha, 3)."""
    k = np.linspace(0.0, 1.0, n_k)
    start, end = np.array([1600.0, -500.0, 600.0]), np.array([1600.0, 500.0, 600.0])
    points = start + k[:, None] * (end - start)
    x = (end - start) / np.linalg.norm(end - start)  # machining direction
    z = np.array([0.0, 0.0, -1.0])  # tool axis, into the face
    r_path = np.column_stack([x, np.cross(z, x), z])
    alpha = np.deg2rad(np.linspace(-180.0, 180.0, n_alpha))
    ca, sa = np.cos(alpha), np.sin(alpha)
    rz = np.zeros((n_alpha, 3, 3))
    rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = ca, -sa, sa, ca, 1.0
    poses = np.zeros((n_k, n_alpha, 4, 4))
    poses[..., :3, :3] = r_path @ rz
    poses[..., :3, 3] = points[:, None, :]
    poses[..., 3, 3] = 1.0
    # Mean slot-milling force on the tool in the path frame (feed x, tool axis z), N.
    force_path = np.array([-60.0, 180.0, 25.0])
    force = np.broadcast_to(r_path @ force_path, (n_k, n_alpha, 3))
    return poses.reshape(-1, 4, 4), np.ascontiguousarray(force.reshape(-1, 3))


def _median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


#: Goal of the fused chain, states per CPU second on one core.
CHAIN_GOAL_STATES_PER_S = 2_500_000


def chain_rate(repeat: int = 7, status: int = 2, loads: bool = False) -> float:
    """States per CPU second of the fused chain (median over ``repeat`` runs, after a warm-up):
    as the cost map runs it (``loads=False``: q, δx and |δx|), or keeping the joint torques and
    deflections of every state too (``loads=True``)."""
    robot, ee = load_robot(ROBOT), load_end_effector(TOOL)
    poses, force = edge_poses()
    gravity = np.array(GRAVITY_FLOOR_MM_S2)
    evaluate_tcp_poses(robot, ee, poses, force, gravity, status, loads)  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        evaluate_tcp_poses(robot, ee, poses, force, gravity, status, loads)
        times.append(time.process_time() - t0)
    return poses.shape[0] / statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--status", type=int, default=2)
    args = parser.parse_args()

    robot, ee = load_robot(ROBOT), load_end_effector(TOOL)
    poses, force = edge_poses()
    n = poses.shape[0]
    gravity = np.array(GRAVITY_FLOOR_MM_S2)
    ev = evaluate_tcp_poses(robot, ee, poses, force, gravity, args.status)  # warm-up
    ok = ev.ok
    print(
        f"{n} TCP poses, Status {args.status}: {ok.mean():.1%} reachable, "
        f"{ev.within_limits.mean():.1%} within limits, "
        f"cost {np.nanmin(ev.cost_mm):.3f}..{np.nanmax(ev.cost_mm):.3f} mm"
    )

    t_chain = _median_time(
        lambda: evaluate_tcp_poses(robot, ee, poses, force, gravity, args.status), args.repeat
    )
    q = np.where(ok[:, None], ev.q, robot.home)
    stages = {
        "IK (one Status)": lambda: ik_tcp_for_status(robot, ee, poses, args.status),
        "joint torques (Eq. 3-5)": lambda: joint_torques(robot, ee, q, gravity, force),
        "compliance (Eq. 6, 8)": lambda: joint_deflection(robot.compliance, ev.tau_Nmm),
        "TCP deviation (Eq. 9)": lambda: tcp_deviation(robot, ee, q, ev.dq),
    }
    print(f"{'stage':28s} {'median s':>10s} {'states/s':>14s}")
    for name, fn in stages.items():
        t = _median_time(fn, args.repeat)
        print(f"{name:28s} {t:10.4f} {n / t:14,.0f}")
    print(f"{'full chain (fused)':28s} {t_chain:10.4f} {n / t_chain:14,.0f}")
    with_loads = chain_rate(args.repeat, args.status, loads=True)
    rate = chain_rate(args.repeat, args.status)
    print(f"full chain keeping the torques and deflections, one core: {with_loads:,.0f} "
          "states per CPU second")  # fmt: skip
    print(f"full chain as the cost map runs it, one core: {rate:,.0f} states per CPU second "
          f"(goal >= {CHAIN_GOAL_STATES_PER_S:,})")  # fmt: skip


if __name__ == "__main__":
    main()
