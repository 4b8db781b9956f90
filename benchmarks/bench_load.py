"""Load benchmark: one batch of many jobs with ``rmp plan --workers 2``.

    python benchmarks/bench_load.py [--jobs 20 60] [--workers 2]

For each batch size the jobs are generated deterministically: copies of the shipped jobs under
new names, and every fourth one a polygonal pocket of 5 to 10 edges (``_jobgen``). Prints the wall
time, the peak resident memory of the batch's own process and of its largest worker
(``getrusage``: ``RUSAGE_SELF`` and ``RUSAGE_CHILDREN`` of the process that runs the batch), and
how many programs ``rmp verify`` passes. The memory must not grow with the number of jobs.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))

#: Runs ``rmp`` with the arguments given and reports its peak memory on stderr (Linux: KiB).
_BATCH = """
import json, resource, sys
from rmp.cli import main
code = main(sys.argv[1:])
peak = {"self": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
        "children": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}
sys.stderr.write("PEAK " + json.dumps(peak) + "\\n")
sys.exit(code)
"""

#: Verifies ``program job`` pairs read from stdin in one process; prints how many pass.
_VERIFY = """
import contextlib, io, sys
from rmp.cli import main
passed = failed = 0
for line in sys.stdin:
    program, job = line.rstrip("\\n").split("\\t")
    with contextlib.redirect_stdout(io.StringIO()):
        code = main(["verify", program, "--job", job])
    passed, failed = passed + (code == 0), failed + (code != 0)
print(passed, failed)
"""


def make_jobs(root: Path, n: int) -> list[Path]:
    """``n`` jobs with distinct names: shipped-job copies and polygonal pockets."""
    from _jobgen import write_polygon_job

    shutil.copytree(REPO / "cells", root / "cells", dirs_exist_ok=True)
    shipped = sorted(p.parent.name for p in (REPO / "jobs").glob("*/job.aml"))
    jobs = []
    for i in range(n):
        name = f"load{i:03d}"
        folder = root / name
        if i % 4 == 3:
            jobs.append(write_polygon_job(folder, name, 5 + (i // 4) % 6, 60.0))
            continue
        src = REPO / "jobs" / shipped[i % len(shipped)]
        shutil.copytree(src, folder)
        text = (folder / "job.aml").read_text()
        (folder / "job.aml").write_text(
            text.replace(f'Name="{src.name}"', f'Name="{name}"', 1), encoding="utf-8"
        )
        jobs.append(folder / "job.aml")
    return jobs


def run_batch(jobs: list[Path], out: Path, workers: int) -> dict:
    cmd = [sys.executable, "-c", _BATCH, "plan", *map(str, jobs), "--out", str(out),
           "--workers", str(workers), "--quiet", "--json", "--no-plots"]  # fmt: skip
    t = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t
    peak = json.loads(proc.stderr.rsplit("PEAK ", 1)[1])
    records = [json.loads(line) for line in proc.stdout.splitlines()]
    if proc.returncode != 0:
        bad = [r.get("error") for r in records if r["exit_code"] != 0]
        raise SystemExit(f"rmp plan exited {proc.returncode}: {bad[:3]}")
    return {"wall": wall, "peak": peak, "records": records}


def verify_all(records: list[dict], jobs: list[Path]) -> tuple[int, int]:
    lines = "".join(
        f"{Path(r['out_dir']) / (r['program'] + '.src')}\t{job}\n"
        for r, job in zip(records, jobs, strict=True)
    )
    cmd = [sys.executable, "-c", _VERIFY]
    proc = subprocess.run(cmd, input=lines, capture_output=True, text=True, check=True)
    passed, failed = map(int, proc.stdout.split())
    return passed, failed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, nargs="+", default=[20, 60])
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    unit = 1024.0 if sys.platform != "darwin" else 1024.0 * 1024.0  # ru_maxrss: KiB (macOS B)
    for n in args.jobs:
        with tempfile.TemporaryDirectory() as tmp:
            jobs = make_jobs(Path(tmp) / "jobs", n)
            res = run_batch(jobs, Path(tmp) / "out", args.workers)
            passed, failed = verify_all(res["records"], jobs)
        print(
            f"{n} jobs, --workers {args.workers}: wall {res['wall']:.1f} s "
            f"({res['wall'] / n:.2f} s per job); peak RSS parent "
            f"{res['peak']['self'] / unit:.0f} MiB, largest worker "
            f"{res['peak']['children'] / unit:.0f} MiB; rmp verify: {passed} of {n} pass"
            + (f", {failed} FAIL" if failed else "")
        )


if __name__ == "__main__":
    main()
