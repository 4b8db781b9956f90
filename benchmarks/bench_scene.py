"""CPU time of writing scene.glb (numpy meshes and glTF binary) for shipped jobs.

    python benchmarks/bench_scene.py [--repeat 7] [--oracle] [JOB ...]

Plans each job (default paper_square, clamped_plate) once in this process with
``RMP_THREADS=1`` and keeps what its scene shows (``rmp.output.scene.SceneParts``), then prints
the median CPU time of :func:`rmp.output.scene.write_scene_glb` and the file's size.
``--oracle`` times the scene built and exported by trimesh (``tests/oracles/scene.py``, the old
writer) beside it, and the CPU time of importing trimesh (with scipy) that it needed first.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def scene_parts_of(job: str, out: Path):
    """The scene parts of a plan of ``jobs/<job>/job.aml`` (grid planner), written to ``out``."""
    from rmp.cli import main
    from rmp.output import scene

    got = []
    real = scene.scene_glb

    def capture(parts):
        got.append(parts)
        return real(parts)

    scene.scene_glb = capture
    try:
        with contextlib.redirect_stderr(io.StringIO()):  # the run's warnings
            code = main(["plan", str(REPO / "jobs" / job / "job.aml"), "--planner", "grid", "-q",
                         "-o", str(out)])  # fmt: skip
    finally:
        scene.scene_glb = real
    if code != 0:
        raise SystemExit(f"rmp plan {job} failed ({code})")
    return got[0]


def cpu_ms(fn, repeat: int, warm: bool = False) -> float:
    """Median CPU time of ``fn()`` over ``repeat`` calls (after one untimed call with
    ``warm``), ms."""
    if warm:
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return 1e3 * statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("jobs", nargs="*", default=["paper_square", "clamped_plate"])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--oracle", action="store_true")
    args = ap.parse_args()
    os.environ["RMP_THREADS"] = "1"
    from rmp.output.scene import write_scene_glb

    oracle = None
    if args.oracle:
        sys.path.insert(0, str(REPO / "tests"))
        t0 = time.process_time()
        import oracles.scene as oracle

        ms = 1e3 * (time.process_time() - t0)
        print(f"import trimesh (with scipy) for the oracle: {ms:.0f} ms CPU")
    with tempfile.TemporaryDirectory() as tmp:
        for job in args.jobs:
            parts = scene_parts_of(job, Path(tmp) / job)
            glb = Path(tmp) / f"{job}.glb"
            ms = cpu_ms(lambda parts=parts, glb=glb: write_scene_glb(glb, parts), args.repeat)
            line = f"{job:16s} scene.glb {glb.stat().st_size / 1e3:7.1f} kB  {ms:6.1f} ms CPU"
            if oracle is not None:
                old = cpu_ms(lambda parts=parts: oracle.scene_glb(parts), args.repeat)
                kb = len(oracle.scene_glb(parts)) / 1e3
                line += f"   trimesh oracle {kb:7.1f} kB  {old:6.1f} ms CPU"
            print(line)


if __name__ == "__main__":
    main()
