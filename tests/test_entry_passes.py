"""Entry, exit and depth passes: lead-in arc, ramp, overlap, passes and feed per tooth.

The geometry is checked against what the job says (its contour, its design dimensions), with
circle and line fits written here, not with rmp's own entry code.
"""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest
from conftest import CELLS, JOBS, run_rmp

from rmp.errors import InputError
from rmp.job import load_job
from rmp.pipeline import NoProgress, run_passes
from rmp.process import build_process_model, find_material, load_materials, read_process_xml
from rmp.settings import PlanOptions, resolve_settings

PAPER_PROCESS = (JOBS / "paper_square" / "process.xml").read_text()


def _process(tmp_path, extra: str, old: str = "", new: str = ""):
    text = PAPER_PROCESS.replace(old, new) if old else PAPER_PROCESS
    text = text.replace(
        '<Parameter name="NrToolTeeth" unit="" default="4"/>',
        '<Parameter name="NrToolTeeth" unit="" default="4"/>' + extra,
    )
    f = tmp_path / "process.xml"
    f.write_text(text, encoding="utf-8")
    material = find_material(load_materials(CELLS / "materials.toml"), "C45 annealed", None)
    return build_process_model(read_process_xml(f), material)


@pytest.mark.parametrize(
    ("total", "step", "n", "a_p"),
    [(6, 2, 3, 2.0), (5, 2, 3, 5 / 3), (2, 2, 1, 2.0), (4.5, 1.5, 3, 1.5), (1, 2, 1, 1.0)],
)
def test_pass_count_and_depths(tmp_path, total, step, n, a_p):
    old = '<Parameter name="DeepCut" unit="mm" default="1"/>'
    new = f'<Parameter name="DeepCut" unit="mm" default="{step}"/>'
    proc = _process(
        tmp_path, f'<Parameter name="TotalDepth" unit="mm" default="{total}"/>', old, new
    )
    e = proc.entry
    assert e.n_passes == n and e.step_mm == pytest.approx(a_p, abs=1e-12)
    assert proc.depth_mm == pytest.approx(a_p, abs=1e-12)
    shifts = [e.pass_shift_mm(i) for i in range(n)]
    assert shifts[-1] == 0.0  # the last pass is on the job's contour
    assert np.allclose(np.diff(shifts), a_p) and shifts[0] == pytest.approx(-(total - a_p))


def test_pass_force_is_the_force_of_its_own_depth(tmp_path):
    """Kienzle: at fixed chip thickness F ∝ a_p, so a pass of TotalDepth/n carries 1/n of the
    force of one full-depth cut, and the same force as a single cut of that depth."""
    old = '<Parameter name="DeepCut" unit="mm" default="1"/>'
    three = _process(tmp_path, '<Parameter name="TotalDepth" unit="mm" default="6"/>', old,
                     old.replace('"1"', '"2"'))  # fmt: skip
    one_deep = _process(tmp_path, "", old, old.replace('"1"', '"6"'))
    one_step = _process(tmp_path, "", old, old.replace('"1"', '"2"'))
    assert three.force_N == pytest.approx(one_deep.force_N / 3, rel=1e-12)
    assert three.force_N == pytest.approx(one_step.force_N, rel=1e-12)
    assert three.force_N != pytest.approx(one_deep.force_N)


def test_feed_per_tooth_gives_fz_z_n(tmp_path):
    old = '<Parameter name="FeedRate" unit="m/s" default="0.005"/>'
    proc = _process(tmp_path, '<Parameter name="FeedPerTooth" unit="mm" default="0.06"/>', old, "")
    assert proc.feed_mm_min == pytest.approx(0.06 * 4 * 1000)
    # both given and consistent (0.005 m/s = 300 mm/min = 0.075 mm x 4 x 1000 1/min): accepted
    same = _process(tmp_path, '<Parameter name="FeedPerTooth" unit="mm" default="0.075"/>')
    assert same.feed_mm_min == pytest.approx(300.0)
    with pytest.raises(InputError, match="disagrees with FeedPerTooth"):
        _process(tmp_path, '<Parameter name="FeedPerTooth" unit="mm" default="0.05"/>')


def test_default_of_a_process_without_entry_parameters_is_the_plunge(tmp_path):
    e = _process(tmp_path, "").entry
    assert (e.lead_in, e.lead_out, e.overlap_mm, e.n_passes, e.new_style) == (
        "none", "none", 0.0, 1, False
    )  # fmt: skip
    ramp = _process(tmp_path, '<Parameter name="TotalDepth" unit="mm" default="1"/>').entry
    assert (ramp.lead_in, ramp.lead_out) == ("ramp", "none")  # a slot: ramp in, straight out


def _passes(job_file, **options):
    job = load_job(job_file)
    settings = resolve_settings(job, PlanOptions(planner="grid", plots=False, **options))
    return job, run_passes(job, settings, NoProgress())


@pytest.fixture(scope="module")
def hex_arc_job(tmp_path_factory):
    """hex_boss (4 mm tool offset outside a hexagonal boss) with an arc lead-in and 2 mm overlap."""
    root = tmp_path_factory.mktemp("hex_arc")
    shutil.copytree(JOBS / "hex_boss", root / "job")
    shutil.copytree(CELLS, root / "cells")
    xml = root / "job" / "process.xml"
    xml.write_text(
        xml.read_text().replace(
            '<Parameter name="NrToolTeeth" unit="" default="4"/>',
            '<Parameter name="NrToolTeeth" unit="" default="4"/>'
            '<Parameter name="LeadIn" unit="" default="arc"/>'
            '<Parameter name="Overlap" unit="mm" default="2"/>',
        )
    )
    return root / "job" / "job.aml"


@pytest.fixture(scope="module")
def hex_arc(hex_arc_job):
    return _passes(hex_arc_job)


def _circle(a, b, c):
    """Centre and unit normal of the circle through three points (independent of rmp)."""
    m = np.array([b - a, c - a, np.cross(b - a, c - a)])
    rhs = np.array([(b @ b - a @ a) / 2, (c @ c - a @ a) / 2, np.cross(b - a, c - a) @ a])
    n = np.cross(b - a, c - a)
    return np.linalg.solve(m, rhs), n / np.linalg.norm(n)


def _angle(u, v):
    return math.atan2(np.linalg.norm(np.cross(u, v)), u @ v)


def test_lead_in_arc_is_tangent_and_outside_the_boss(hex_arc):
    job, runs = hex_arc
    m = runs[0].motion
    P, kind = m.T_base_tcp[:, :3, 3], m.kind
    arc = P[(kind == "plunge") | (kind == "leadin")]
    path = P[kind == "path"]
    p0 = arc[-1]
    centre, normal = _circle(arc[0], arc[len(arc) // 2], arc[-1])
    assert np.allclose(np.linalg.norm(arc - centre, axis=1), 4.0, atol=1e-9)  # LeadRadius = d/2
    tangent = np.cross(normal, p0 - centre)
    tangent *= np.sign(tangent @ (p0 - arc[-2]))
    assert _angle(tangent, path[0] - p0) < 1e-6
    # the whole arc lies outside the first offset edge (the boss is on the other side)
    boss_centre = np.asarray(job.product.starts_mm, float).mean(axis=0)
    d = path[0] - p0
    out = np.cross(d, np.cross(p0 - boss_centre, d))
    out /= np.linalg.norm(out)
    assert np.all((arc - p0) @ out > -1e-9) and (arc[0] - p0) @ out == pytest.approx(4.0)
    # the plunge point and the arc keep the orientation of the first path point (the arc's end)
    R = m.T_base_tcp[(kind == "plunge") | (kind == "leadin"), :3, :3]
    assert np.allclose(R, R[-1], atol=1e-12)


def test_overlap_and_lead_out(hex_arc):
    job, runs = hex_arc
    m = runs[0].motion
    P, kind = m.T_base_tcp[:, :3, 3], m.kind
    p0 = P[kind == "leadin"][-1]
    first_dir = P[kind == "path"][0] - p0
    first_dir /= np.linalg.norm(first_dir)
    over = P[kind == "overlap"]
    # the overlap ends 2 mm past the start, on the first edge's offset line
    past = over[-1] - p0
    assert past @ first_dir == pytest.approx(2.0, abs=1e-9)
    assert np.linalg.norm(past - (past @ first_dir) * first_dir) < 1e-9
    # the closing corner is an arc of the offset radius round the first vertex
    vertex = np.asarray(job.product.starts_mm, float)[0]
    ring = over[:-1] - vertex
    z = m.T_base_tcp[0, :3, 2]
    radial = ring - np.outer(ring @ z, z)
    assert np.allclose(np.linalg.norm(radial, axis=1), 4.0, atol=1e-9)
    out = np.vstack([over[-1:], P[kind == "leadout"]])
    centre, normal = _circle(out[0], out[len(out) // 2], out[-1])
    tangent = np.cross(normal, out[0] - centre)
    tangent *= np.sign(tangent @ (out[1] - out[0]))
    assert _angle(tangent, first_dir) < 1e-6
    assert list(kind[-1:]) == ["retract"] and kind[0] == "approach"


@pytest.fixture(scope="module")
def slot():
    return _passes(JOBS / "multipass_slot" / "job.aml")


def test_ramp_descends_at_the_ramp_angle_in_every_pass(slot):
    job, runs = slot
    assert len(runs) == 3
    for run in runs:
        m = run.motion
        P, kind = m.T_base_tcp[:, :3, 3], m.kind
        top, bottom, back = P[kind == "plunge"][0], *P[kind == "ramp"]
        z = m.T_base_tcp[0, :3, 2]
        d = bottom - top
        angle = math.degrees(math.atan2(d @ z, np.linalg.norm(d - (d @ z) * z)))
        assert angle == pytest.approx(5.0, abs=1e-9)
        assert (bottom - back) @ z == pytest.approx(0.0, abs=1e-9)  # back at the pass depth
        assert np.linalg.norm(d) * math.cos(math.radians(5)) == pytest.approx(
            2.0 / math.tan(math.radians(5)), abs=1e-9
        )


def test_passes_have_their_own_plans(slot):
    _, runs = slot
    means = [float(r.plans.planned.mean_mm) for r in runs]
    # the deeper passes are farther from the robot base: each has its own deflection figures
    assert len(set(means)) == 3
    forces = {float(r.job.process.force_N) for r in runs}
    assert len(forces) == 1  # equal passes of a_p = 2 mm: equal force


@pytest.mark.parametrize("compensate", [False, True])
def test_arc_entry_program_verifies(hex_arc_job, tmp_path, compensate):
    """rmp verify re-reads the arcs and the overlap from the KRL; a compensated program is
    checked on its predicted loaded TCP, which must follow the same arcs."""
    out = tmp_path / "out"
    args = ["--planner", "grid", "--no-plots", "--quiet"] + (["--compensate"] if compensate else [])
    assert run_rmp("plan", hex_arc_job, "--out", out, *args).returncode == 0
    res = run_rmp("verify", out / "hex_boss.src", "--job", hex_arc_job)
    assert res.returncode == 0, res.stdout
    src = (out / "hex_boss.src").read_text()
    assert src.index(";FOLD LEADIN") < src.index(";FOLD EDGE 1") < src.index(";FOLD OVERLAP")
    assert src.index(";FOLD OVERLAP") < src.index(";FOLD LEADOUT") < src.index(";FOLD RETRACT")


def test_inspect_shows_passes_and_warns_what_plan_would_refuse(cli, tmp_path):
    res = cli("inspect", JOBS / "multipass_slot" / "job.aml", "--json")
    assert res.returncode == 0
    proc = json.loads(res.stdout)["process"]
    assert [(p["pass"], p["depth_mm"], p["a_p_mm"]) for p in proc["passes"]] == [
        (1, 2.0, 2.0), (2, 4.0, 2.0), (3, 6.0, 2.0)
    ]  # fmt: skip
    assert proc["entry"]["lead_in"] == "ramp" and proc["entry"]["ramp_length_mm"] == pytest.approx(
        2 / math.tan(math.radians(5)), abs=1e-6
    )
    shutil.copytree(JOBS / "paper_square", tmp_path / "job")
    shutil.copytree(CELLS, tmp_path / "cells")
    xml = tmp_path / "job" / "process.xml"
    t = '<Parameter name="NrToolTeeth" unit="" default="4"/>'
    xml.write_text(xml.read_text().replace(t, t + '<Parameter name="TotalDepth" unit="mm" '
                   'default="3"/><Parameter name="LeadIn" unit="" default="none"/>'
                   '<Parameter name="LeadOut" unit="" default="arc"/>'))  # fmt: skip
    res = cli("inspect", tmp_path / "job" / "job.aml")
    assert res.returncode == 0
    assert "rmp plan would refuse: LeadOut arc needs a lateral tool offset" in res.stderr
    assert "3 passes each plunge straight down into the material" in res.stderr
    assert cli("plan", tmp_path / "job" / "job.aml", "--out", tmp_path / "o").returncode == 2
    assert not (tmp_path / "o").exists()


def test_split_program_of_several_passes_verifies(tmp_path):
    """Each pass sits in its own ``PASS i OF n`` fold, also when the program is split into
    parts; the folds nest and rmp verify reads all passes back."""
    out = tmp_path / "out"
    job = JOBS / "multipass_slot" / "job.aml"
    args = ("--planner", "grid", "--no-plots", "--quiet", "--max-lines", "100")
    assert run_rmp("plan", job, "--out", out, *args).returncode == 0
    sources = sorted(out.glob("*.src"))
    assert len(sources) > 2
    for src in sources:
        depth = 0
        for line in src.read_text().splitlines():
            depth += line.startswith(";FOLD") - line.startswith(";ENDFOLD")
            assert depth >= 0
        assert depth == 0, src.name
    main = (out / "multipass_slot.src").read_text()
    assert ";FOLD PASS 1 OF 3" in main and ";FOLD PASS 3 OF 3" in main
    res = run_rmp("verify", out / "multipass_slot.src", "--job", job)
    assert res.returncode == 0, res.stdout
