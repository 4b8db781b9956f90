"""Planning benchmark: cost map, T-RRT, grid optimum on jobs/paper_square; long generated jobs.

    python benchmarks/bench_plan.py [--seeds 10] [--edges 100] [--scaling 25 50 100 200]
        [--threads-edges 40]

Prints, on ``jobs/paper_square``:
- cost-map throughput (states/s, median of 5 builds; goal ≥ 1 000 000),
- T-RRT plan time (the plan call, OMPL imported before it), median over the seeds, each seed
  in a fresh process (OMPL's random generator can be seeded once per process; goal ≤ 60 ms
  for ``work``), its CPU time (less disturbed by a busy machine) and its two parts: growing
  the trees (OMPL and its Python callbacks) and snapping, refining and scoring them (the batch
  DPs of ``rmp.planning.planner``),
- T-RRT's median gap to the grid optimum per objective (goal ≤ 10 %),
- the arc jobs (hex_boss, pocket_wall, tessellated_arcs) planned by ``rmp plan``: the T-RRT
  without a fallback to the grid, its plan time and gap (goal ≤ 10 %),
- grid DP time per objective;
on a generated job with a ``--threads-edges`` polygonal pocket (over 1 M states): the cost map's
wall time on one thread and on two (``RMP_THREADS``), the speed-up (goal ≥ 1.5 on 2 cores) and
whether both maps are the same bytes (and the CPU time of each, which a busy machine disturbs
less);
on a generated job with a 100-edge polygonal pocket: the wall time of ``rmp plan --no-plots``
(interpretation, cost map, T-RRT, grid optimum, baseline, program, files; goal ≤ 4 s) and its
peak memory (max RSS of the process; goal ≤ 500 MB);
and for 25, 50, 100 and 200 edges the same wall time, with the microseconds per map state
(a cost that grows linearly with the states keeps this figure flat).
"""

from __future__ import annotations

import argparse
import json
import os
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
from rmp.planning import trrt  # noqa: F401 (OMPL's import is no part of the plan time)
job = load_job(sys.argv[1])
cm = build_costmap(job)
out = {}
objective, seed = sys.argv[2], int(sys.argv[3])
t, c = time.perf_counter(), time.process_time()
p = planning.plan(cm, planner="trrt", objective=objective, seed=seed, time_limit_s=30.0)
out["trrt_s"] = time.perf_counter() - t
out["trrt_cpu_s"] = time.process_time() - c
out["trees_s"] = p.extra["trrt_seconds"]
t = time.perf_counter()
g = planning.plan(cm, planner="grid", objective=objective)
out["grid_s"] = time.perf_counter() - t
out["gap"] = planning.gap(p.value, g.value)
print(json.dumps(out))
"""


#: The shipped jobs whose frame turns along arcs (the T-RRT's coordinate follows the turn).
ARC_JOBS = ("hex_boss", "pocket_wall", "tessellated_arcs")


def arc_jobs(tmp: Path) -> list[dict]:
    """``rmp plan --no-plots`` of each arc job in a fresh process: the planner that wrote the
    plan (goal: the T-RRT, no fallback), its plan seconds and gap to the grid optimum."""
    rows = []
    for name in ARC_JOBS:
        cmd = [sys.executable, "-c", "from rmp.cli import main; main()", "plan",
               str(REPO / "jobs" / name / "job.aml"), "--out", str(tmp / name), "--json",
               "--quiet", "--no-plots"]  # fmt: skip
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            print(f"  {name}: rmp plan exited {proc.returncode}")
            continue
        s = json.loads(proc.stdout)
        r = {"job": name, "planner": s["planner"], "fallback": s["plan"]["fallback"],
             "plan_s": s["plan"]["seconds"], "gap": s["optimum"]["gap"]}  # fmt: skip
        rows.append(r)
        what = "T-RRT" if r["fallback"] is None else f"FALLBACK ({r['fallback']})"
        print(f"  {name:17s} {what}, plan {r['plan_s']:6.2f} s, gap {r['gap']:6.2%} "
              "(goal: T-RRT, gap <= 10 %)")  # fmt: skip
    return rows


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


#: Goals of the long jobs: wall time of the 100-edge job (s) and its peak memory (MB).
BIG_JOB_GOAL_S = 4.0
BIG_JOB_GOAL_MB = 500.0
#: Goal of the T-RRT's median plan time on paper_square (objective ``work``), s.
TRRT_GOAL_S = 0.060
#: Goal of the cost map's speed-up on two threads.
THREADS_GOAL = 1.5

#: Builds a job's cost map in a fresh process; prints its wall time, CPU time (its worker
#: processes included) and a hash of the layers.
_COSTMAP = r"""
import hashlib, json, sys, time
from rmp.job import load_job
from rmp.rmpspace import RmpSpace, build_costmap
job = load_job(sys.argv[1])
space = RmpSpace.from_job(job)
t, c = time.perf_counter(), time.process_time()
cm = build_costmap(job, space)
wall, cpu = time.perf_counter() - t, time.process_time() - c
h = hashlib.sha256()
for a in (cm.cost_mm, cm.dx_mm, cm.valid, *cm.layers.values()):
    h.update(a.tobytes())
import resource
u = resource.getrusage(resource.RUSAGE_CHILDREN)  # the worker processes of the map
cpu += u.ru_utime + u.ru_stime
print(json.dumps({"wall": wall, "cpu": cpu, "states": cm.n_k * cm.n_alpha, "hash": h.hexdigest()}))
"""


def _tree_pss_kb(pid: int, itself: bool = True) -> int:
    """Proportional set size (kB) of a process (``itself``) and its descendants (0 where /proc
    lacks it): memory shared between them (the cost map's worker processes) counts once."""
    total = 0
    try:
        if itself:
            for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
                if line.startswith("Pss:"):
                    total += int(line.split()[1])
                    break
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    except OSError:
        return total
    return total + sum(_tree_pss_kb(int(c)) for c in children)


#: Runs a command in a fresh helper (``ru_maxrss`` of the children is the largest of any child
#: so far): prints its exit code, output, CPU time and max RSS (of its largest process).
_HELPER = (
    "import resource, subprocess, sys, json; p = subprocess.run(sys.argv[1:], "
    "capture_output=True, text=True); u = resource.getrusage(resource.RUSAGE_CHILDREN); "
    "print(json.dumps({'rc': p.returncode, 'out': p.stdout, 'err': p.stderr, "
    "'rss': u.ru_maxrss, 'cpu': u.ru_utime + u.ru_stime}))"
)


#: Interval (s) between the samples of the memory run (reading a process's PSS walks its page
#: tables and slows it down: the timed run is a separate one, not sampled).
PSS_SAMPLE_S = 0.05


def run_measured(cmd: list[str], memory: bool = True) -> dict:
    """Run ``cmd``: exit code, output, wall s, CPU s (its worker processes included) and the
    max RSS of its largest process; with ``memory`` run it a second time for the peak memory
    of the run: the largest total PSS of its process tree, sampled every
    :data:`PSS_SAMPLE_S` (Linux; elsewhere the max RSS), MB."""
    t = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", _HELPER, *cmd], capture_output=True, text=True)
    wall = time.perf_counter() - t
    res = json.loads(proc.stdout)
    rss_mb = res["rss"] / 1024.0
    out = {**res, "wall": wall, "max_rss_mb": rss_mb, "peak_mb": rss_mb}
    if memory and res["rc"] == 0:
        sampled = subprocess.Popen([sys.executable, "-c", _HELPER, *cmd], stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)  # fmt: skip
        peak = 0
        while sampled.poll() is None:
            peak = max(peak, _tree_pss_kb(sampled.pid, itself=False))
            time.sleep(PSS_SAMPLE_S)
        sampled.communicate()
        out["peak_mb"] = peak / 1024.0 or rss_mb
    return out


def plan_generated(n_edges: int, tmp: Path) -> dict:
    """``rmp plan --no-plots`` of a generated ``n_edges`` pocket in a fresh process: wall s,
    peak memory MB (:func:`run_measured`, a second run), states and the summary's cost-map and
    T-RRT seconds."""
    from _jobgen import write_polygon_job

    job = write_polygon_job(tmp / f"poly{n_edges}", f"poly{n_edges}", n_edges, 300.0)
    cmd = [sys.executable, "-c", "from rmp.cli import main; main()", "plan", str(job),
           "--out", str(tmp / f"out{n_edges}"), "--json", "--quiet", "--no-plots"]  # fmt: skip
    res = run_measured(cmd)
    wall = res["wall"]
    if res["rc"] != 0:
        raise SystemExit(f"{n_edges}-edge job: rmp plan exited {res['rc']}: {res['err'].strip()}")
    s = json.loads(res["out"])
    return {
        "edges": n_edges,
        "wall": wall,
        "cpu": res["cpu"],
        "peak_mb": res["peak_mb"],
        "max_rss_mb": res["max_rss_mb"],
        "states": s["costmap"]["states"],
        "shape": (s["costmap"]["n_k"], s["costmap"]["n_alpha"]),
        "costmap_s": s["costmap"]["seconds"],
        "trrt_s": s["plan"]["seconds"],
        "gap": s["optimum"]["gap"],
    }


def big_job(n_edges: int) -> dict:
    """Plan the generated ``n_edges`` job and print its figures (goals of the 100-edge job)."""
    with tempfile.TemporaryDirectory() as tmp:
        r = plan_generated(n_edges, Path(tmp))
    n_k, n_a = r["shape"]
    print(f"{n_edges}-edge job: {n_k} x {n_a} = {r['states']} states")
    print(f"  rmp plan wall time      {r['wall']:8.2f} s   (goal <= {BIG_JOB_GOAL_S:g} s; "
          "incl. start-up, files)")  # fmt: skip
    print(f"  CPU time (all threads)  {r['cpu']:8.2f} s")
    print(f"  cost map                {r['costmap_s']:8.2f} s")
    print(f"  T-RRT                   {r['trrt_s']:8.2f} s   gap {r['gap']:.2%}")
    print(f"  peak memory (all procs) {r['peak_mb']:8.0f} MB (goal <= {BIG_JOB_GOAL_MB:g} MB; "
          f"PSS of the run and its workers; max RSS {r['max_rss_mb']:.0f} MB)")  # fmt: skip
    return r


#: CPU seconds per stage of one ``rmp plan --no-plots`` in one process (``RMP_THREADS=1``: the
#: cost map's and costmap.csv's blocks are then computed here, not in worker processes), and
#: the cost map's parts: the state-cost chain, the collision layer, the joint-speed steps, the
#: frames and forces of the rows.
_STAGES = r"""
import json, sys, time
from pathlib import Path
import rmp.pipeline as P
import rmp.rmpspace.build as B
import rmp.rmpspace.space as S
from rmp.job import load_job
from rmp.motion import build_motion
from rmp.motion.collisions import check_motion_collisions
from rmp.motion.gouge import check_gouges
from rmp.settings import PlanOptions, resolve_settings
parts = {}
def timed(owner, name, label):
    f = getattr(owner, name)
    def g(*a, **k):
        t = time.process_time()
        try:
            return f(*a, **k)
        finally:
            parts[label] = parts.get(label, 0.0) + time.process_time() - t
    setattr(owner, name, g)
timed(B, "_evaluate", "state-cost chain")
timed(B.GridCollisions, "__call__", "collision layer")
timed(B, "_step_too_fast", "joint-speed steps")
timed(S.RmpSpace, "grid_transform", "frames and forces")
timed(B, "grid_forces", "frames and forces")
out, t = {}, time.process_time()
def stage(name):
    global t
    now = time.process_time()
    out[name], t = now - t, now
job = load_job(Path(sys.argv[1]))
settings = resolve_settings(job, PlanOptions(plots=False))
stage("job read")
space = B.RmpSpace.from_job(job)
grid = B.GridSpec(settings.dk, settings.dalpha_step_deg, settings.wrist_margin_deg,
                  settings.corner_speed_deg_s, clearance_mm=settings.collision_clearance_mm)
cm = B.build_costmap(job, space, grid, status=settings.status)
stage("cost map")
plans = P.run_planners(job, cm, settings)
stage("planners")
motion = build_motion(job, space, cm, plans.planned, settings)
check_gouges(job, motion)
check_motion_collisions(job, motion, settings.collision_clearance_mm)
stage("motion and its checks")
P.write_outputs(job, Path(sys.argv[2]), settings, cm, 0.0, plans, motion, space=space)
stage("outputs")
print(json.dumps({"stages": out, "costmap": parts, "states": int(cm.valid.size)}))
"""


def stage_times(n_edges: int) -> dict:
    """CPU seconds per stage of the generated ``n_edges`` job in one process (:data:`_STAGES`),
    printed with the cost map's parts (where the time goes; on two cores the cost map and
    costmap.csv take about half of their figures in wall time)."""
    from _jobgen import write_polygon_job

    with tempfile.TemporaryDirectory() as tmp:
        job = write_polygon_job(Path(tmp) / "poly", "poly", n_edges, 300.0)
        env = {**os.environ, "RMP_THREADS": "1"}
        proc = subprocess.run([sys.executable, "-c", _STAGES, str(job), str(Path(tmp) / "out")],
                              env=env, capture_output=True, text=True, check=True)  # fmt: skip
    r = json.loads(proc.stdout)
    print(f"  CPU per stage, one process (RMP_THREADS=1, {r['states']} states):")
    for name, sec in r["stages"].items():
        print(f"    {name:24s} {sec:6.2f} s")
        if name == "cost map":
            for part, p in r["costmap"].items():
                print(f"      {part:22s} {p:6.2f} s  ({1e6 * p / r['states']:.2f} us/state)")
    return r


def scaling(edges: list[int]) -> list[dict]:
    """``rmp plan --no-plots`` wall time for each number of edges, and µs per map state."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in edges:
            r = plan_generated(n, Path(tmp))
            rows.append(r)
            print(f"  {n:4d} edges: {r['states']:9d} states, wall {r['wall']:7.2f} s, "
                  f"{1e6 * r['wall'] / r['states']:6.2f} us/state, cost map "
                  f"{1e6 * r['costmap_s'] / r['states']:5.2f} us/state, "
                  f"peak {r['peak_mb']:5.0f} MB")  # fmt: skip
    return rows


def costmap_threads(n_edges: int, repeats: int = 3) -> dict:
    """Cost-map wall time of a generated job on 1 and 2 threads (medians, runs interleaved)."""
    from _jobgen import write_polygon_job

    times: dict[int, list[float]] = {1: [], 2: []}
    cpu: dict[int, list[float]] = {1: [], 2: []}
    hashes = set()
    with tempfile.TemporaryDirectory() as tmp:
        job = write_polygon_job(Path(tmp) / "poly", "poly", n_edges, 300.0)
        for _ in range(repeats):
            for threads in (1, 2):
                env = {**os.environ, "RMP_THREADS": str(threads)}
                proc = subprocess.run([sys.executable, "-c", _COSTMAP, str(job)], env=env,
                                      capture_output=True, text=True, check=True)  # fmt: skip
                r = json.loads(proc.stdout)
                times[threads].append(r["wall"])
                cpu[threads].append(r["cpu"])
                hashes.add(r["hash"])
    t1, t2 = statistics.median(times[1]), statistics.median(times[2])
    out = {"states": r["states"], "t1": t1, "t2": t2, "speedup": t1 / t2, "same": len(hashes) == 1}
    print(f"cost map of a {n_edges}-edge job ({out['states']} states): RMP_THREADS=1 {t1:.2f} s, "
          f"2 (two worker processes) {t2:.2f} s, speed-up {out['speedup']:.2f}x "
          f"(goal >= {THREADS_GOAL}x), "
          f"{'the same bytes' if out['same'] else 'DIFFERENT maps'}")  # fmt: skip
    c1, c2 = statistics.median(cpu[1]), statistics.median(cpu[2])
    print(f"  CPU time 1 {c1:.2f} s ({out['states'] / c1:,.0f} states per CPU second), "
          f"2 {c2:.2f} s with the workers' (a wall time above CPU time / 2 is waiting: a busy "
          "machine)")  # fmt: skip
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--edges", type=int, default=100)
    ap.add_argument("--scaling", type=int, nargs="*", default=[25, 50, 100, 200])
    ap.add_argument("--threads-edges", type=int, default=40)
    args = ap.parse_args()

    rate, states = costmap_throughput()
    print(f"paper_square cost map: {states} states, {rate:,.0f} states/s (goal >= 1,000,000)")
    for objective in ("work", "mean", "max"):
        runs = trrt_runs(objective, args.seeds)
        if not runs:
            print(f"  {objective}: no T-RRT run succeeded")
            continue
        med_t = statistics.median(r["trrt_s"] for r in runs)
        med_cpu = statistics.median(r["trrt_cpu_s"] for r in runs)
        med_gap = statistics.median(r["gap"] for r in runs)
        med_dp = statistics.median(r["grid_s"] for r in runs)
        med_trees = statistics.median(r["trees_s"] for r in runs)
        med_rest = statistics.median(r["trrt_s"] - r["trees_s"] for r in runs)
        print(
            f"  {objective:4s}: T-RRT median {med_t * 1000:7.1f} ms (CPU {med_cpu * 1000:.1f} ms) "
            f"over {len(runs)} seeds (goal <= {TRRT_GOAL_S * 1000:g} ms), "
            f"median gap to grid optimum {med_gap:6.2%} "
            "(goal <= 10 %), "
            f"grid DP {med_dp * 1000:6.1f} ms"
        )
        print(
            f"        of the T-RRT: growing the trees {med_trees * 1000:6.1f} ms, snapping, "
            f"refining and scoring them {med_rest * 1000:6.1f} ms (medians)"
        )
    print("T-RRT on the arc jobs (rmp plan, fresh processes):")
    with tempfile.TemporaryDirectory() as tmp:
        arc_jobs(Path(tmp))
    costmap_threads(args.threads_edges)
    big_job(args.edges)
    stage_times(args.edges)
    if args.scaling:
        print("rmp plan --no-plots on generated pockets:")
        scaling(args.scaling)


if __name__ == "__main__":
    main()
