"""Batch benchmark: eight jobs with ``rmp plan --workers 2`` vs ``--workers 1``.

    python benchmarks/bench_batch.py [--repeats 3]

The eight jobs are the shipped ones plus generated polygonal-pocket jobs (6, 10, 14, 18 and 22
edges). Prints the median wall time of each setting over the repeats and the speed-up (goal ≥ 1.6
on 2 cores).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))


def make_jobs(root: Path) -> list[Path]:
    from _jobgen import write_polygon_job

    jobs = []
    for name in sorted(p.parent.name for p in (REPO / "jobs").glob("*/job.aml")):
        shutil.copytree(REPO / "jobs" / name, root / name)
        jobs.append(root / name / "job.aml")
    n = 6
    while len(jobs) < 8:
        jobs.append(write_polygon_job(root / f"poly{n}", f"poly{n}", n, 60.0))
        n += 4
    return jobs


def run(jobs: list[Path], out: Path, workers: int) -> float:
    cmd = [sys.executable, "-c", "from rmp.cli import main; main()", "plan", *map(str, jobs),
           "--out", str(out), "--workers", str(workers), "--quiet", "--no-plots"]  # fmt: skip
    t = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        raise SystemExit(f"rmp plan exited {proc.returncode}: {proc.stderr}")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        jobs = make_jobs(Path(tmp) / "jobs")
        times = {1: [], 2: []}
        for r in range(args.repeats):
            for workers in (1, 2):
                times[workers].append(run(jobs, Path(tmp) / f"out{workers}_{r}", workers))
        t1, t2 = statistics.median(times[1]), statistics.median(times[2])
        print(f"{len(jobs)} jobs: --workers 1 median {t1:.2f} s, --workers 2 median {t2:.2f} s")
        print(f"speed-up {t1 / t2:.2f}x (goal >= 1.6x on 2 cores)")


if __name__ == "__main__":
    main()
