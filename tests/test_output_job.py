"""A real job end to end: map, grid plan, motion, every output file, then ``rmp verify``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import PAPER_JOB as JOB

from rmp import planning
from rmp.job import load_job
from rmp.krl import read_krl
from rmp.motion import CUTTING, build_motion
from rmp.output import validate_summary
from rmp.pipeline import Plans, write_outputs
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap
from rmp.settings import PlanOptions, resolve_settings
from rmp.verify import verify_program


@pytest.fixture(scope="module")
def planned_job():
    job = load_job(JOB)
    space = RmpSpace.from_job(job)
    costmap = build_costmap(job, space, GridSpec(dk=2.0, dalpha_step_deg=2.0))
    common = dict(objective="work", rate_deg_per_mm=2.0)
    planned = planning.plan(costmap, planner="grid", **common)
    baseline = planning.plan(costmap, planner="none", **common)
    settings = resolve_settings(job, PlanOptions(planner="grid", objective="work"))
    motion = build_motion(job, space, costmap, planned, settings)
    return dict(
        job=job, settings=settings, costmap=costmap, costmap_seconds=0.1,
        plans=Plans(planned, planned, baseline), motion=motion,
    )  # fmt: skip


def test_outputs_are_complete_consistent_and_verify(planned_job, tmp_path):
    out = tmp_path / "paper_square"
    summary = write_outputs(out_dir=out, **planned_job)
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(summary["files"]) == sorted([
        "paper_square.src", "paper_square.dat", "costmap.csv", "path.csv", "summary.json",
        "costmap.png", "deviation.png", "scene.glb",
    ])  # fmt: skip
    doc = json.loads((out / "summary.json").read_text())
    assert doc == summary and validate_summary(doc) == []
    cm, motion = planned_job["costmap"], planned_job["motion"]
    assert doc["costmap"]["states"] == cm.n_k * cm.n_alpha
    assert len((out / "costmap.csv").read_text().splitlines()) == 1 + cm.n_k * cm.n_alpha
    in_cut = np.isin(motion.kind, CUTTING).sum()
    assert len((out / "path.csv").read_text().splitlines()) == 1 + in_cut
    assert doc["plan"]["points"] == len(motion.kind)
    krl = read_krl(out / "paper_square.src")
    assert len(krl.motions) == len(motion.kind) + 2  # + home twice
    report = verify_program(out / "paper_square.src", planned_job["job"])
    print("\n".join(report.lines()))
    assert report.ok


def test_outputs_are_reproducible(planned_job, tmp_path):
    a = tmp_path / "a"
    b = tmp_path / "b"
    write_outputs(out_dir=a, **planned_job)
    write_outputs(out_dir=b, **planned_job)
    for name in ("paper_square.src", "paper_square.dat", "costmap.csv", "path.csv",
                 "summary.json"):  # fmt: skip
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_failure_while_writing_leaves_the_old_outputs(planned_job, tmp_path, monkeypatch):
    out = tmp_path / "paper_square"
    write_outputs(out_dir=out, **planned_job)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*args, **kwargs):
        raise RuntimeError("disk full while plotting")

    monkeypatch.setattr("rmp.output.plots.deviation_png", broken)
    changed = dict(planned_job, costmap_seconds=0.2)
    with pytest.raises(RuntimeError, match="disk full"):
        write_outputs(out_dir=out, **changed)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["paper_square"]
