"""The workpiece base: the program's points are in the part's frame, ``BASE_DATA`` is the part in
``$WORLD`` and ``$ROBROOT`` the robot; moving the part moves only ``BASE_DATA``.

Checks from docs/job-format.md ("Frames"):

* every shipped job, re-planned with robot and part shifted together in ``$WORLD`` (the same
  relative geometry), gives the same joint motion and a program that differs only in the
  ``BASE_DATA`` and ``$ROBROOT`` header lines, byte for byte;
* turned together about the vertical as well, the geometry in the robot base is the same up to
  rounding (1e-13 mm): the cost map is the same, the plan the same or an equal-cost twin, and
  the old program with only its ``BASE_DATA`` and ``$ROBROOT`` lines changed runs the same
  joint motion on the turned cell (``rmp verify``);
* a program moved to a re-measured part by editing only ``BASE_DATA`` passes ``rmp verify``
  against the moved part: the same positions in the part, a new joint motion.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import JOBS, KIND_JOBS, run_rmp
from lxml import etree

from rmp.io import caex
from rmp.job import load_job
from rmp.krl.reader import read_krl
from rmp.resource import pose_from_xyzabc, xyzabc_from_pose
from rmp.verify import verify_program

ROOT = Path(__file__).resolve().parents[1]
CELLS = ROOT / "cells"
#: A shift of the whole cell in $WORLD (whole millimetres: the frames in the robot base come out
#: bit for bit the same).
SHIFT = pose_from_xyzabc([-350.0, 420.0, 0.0, 0.0, 0.0, 0.0])
#: A rigid motion of the cell world about the vertical: 25° and (300, −200, 0) mm.
TURN = pose_from_xyzabc([300.0, -200.0, 0.0, 25.0, 0.0, 0.0])


def _frame_el(el):
    return next(a for a in caex.children(el, "Attribute") if a.get("Name") == "Frame")


def set_frame(aml: Path, element_id: str, T: np.ndarray) -> None:
    """Write the pose ``T`` into the ``Frame`` of the element ``element_id`` of ``aml``."""
    tree = etree.parse(str(aml))
    el = next(
        e for e in tree.iter() if caex.local(e) == "InternalElement" and e.get("ID") == element_id
    )
    x, y, z, a, b, c = xyzabc_from_pose(T)
    values = {"x": x, "y": y, "z": z, "rx": c, "ry": b, "rz": a}
    for sub in caex.children(_frame_el(el), "Attribute"):
        val = next(v for v in sub if caex.local(v) == "Value")
        val.text = repr(float(values[sub.get("Name")]))
    tree.write(str(aml), xml_declaration=True, encoding="UTF-8")


def _product_id(aml: Path) -> str:
    tree = etree.parse(str(aml))
    top = caex.instance_elements(tree.getroot())[0]
    return caex.one_with_role(top, "Product", aml, "job").get("ID")


def moved_copy(tmp_path: Path, name: str, T_move_part: np.ndarray, move_robot: bool) -> tuple:
    """A copy of job ``name`` (and of the cells library) with the part, and optionally the robot
    and the table, moved by ``T_move_part`` in the cell world."""
    lib = tmp_path / "cells"
    if not lib.exists():
        shutil.copytree(CELLS, lib)
    job_dir = tmp_path / "jobs" / name
    shutil.copytree(JOBS / name, job_dir)
    aml = job_dir / "job.aml"
    job = load_job(JOBS / name / "job.aml")
    set_frame(aml, _product_id(aml), T_move_part @ job.T_world_part)
    text = aml.read_text()
    aml.write_text(text.replace("<Value>robot_base</Value>", "<Value>world</Value>"))
    if move_robot:
        cell = lib / "kr270_milling" / "cell.aml"
        set_frame(cell, "kr270", T_move_part @ job.cell.T_world_base)
        if job.cell.table is not None:
            set_frame(cell, "table", T_move_part @ job.cell.table.T_world_table)
    return aml, lib


def plan(aml: Path, out: Path, lib: Path | None = None) -> Path:
    args = ["plan", aml, "--out", out, "--quiet", "--no-plots", "--planner", "grid"]
    r = run_rmp(*args, *(["--cells", lib] if lib else []))
    assert r.returncode == 0, r.stderr
    return out


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines()


def _header_frames_are(src: Path, job) -> None:
    head = read_krl(src).header_frames
    np.testing.assert_allclose(pose_from_xyzabc(head["BASE_DATA"][1]), job.T_world_part, atol=1e-4)
    np.testing.assert_allclose(pose_from_xyzabc(head["$ROBROOT"][1]), job.cell.T_world_base,
                               atol=1e-4)  # fmt: skip


@pytest.mark.parametrize("name", KIND_JOBS)
def test_shifting_robot_and_part_together_changes_only_base_data(tmp_path, name):
    before = plan(JOBS / name / "job.aml", tmp_path / "before")
    aml, lib = moved_copy(tmp_path, name, SHIFT, move_robot=True)
    after = plan(aml, tmp_path / "after", lib)
    for f in ("path.csv", "costmap.csv", f"{name}.dat"):
        assert (before / f).read_bytes() == (after / f).read_bytes(), f
    a, b = _lines(before / f"{name}.src"), _lines(after / f"{name}.src")
    assert len(a) == len(b)
    changed = [(x, y) for x, y in zip(a, b, strict=True) if x != y]
    assert sorted(y.split("=")[0] for _, y in changed) == ["; $ROBROOT", "; BASE_DATA[1]"]
    _header_frames_are(after / f"{name}.src", load_job(aml, cells_dir=lib))


def _replace_header(src: Path, job) -> None:
    """Put the job's workpiece frame and robot base into the header (nothing else changes)."""
    text = src.read_text(encoding="ascii")
    for key, T in (
        ("BASE_DATA\\[\\d+\\]", job.T_world_part),
        ("\\$ROBROOT", job.cell.T_world_base),
    ):
        x, y, z, a, b, c = xyzabc_from_pose(T)
        agg = f"{{X {x:.4f},Y {y:.4f},Z {z:.4f},A {a:.5f},B {b:.5f},C {c:.5f}}}"
        text, n = re.subn(rf"(; {key}=)\{{[^}}]*\}}", lambda m, agg=agg: m.group(1) + agg, text)
        assert n == 1
    src.write_bytes(text.encode("ascii"))


@pytest.mark.parametrize("name", KIND_JOBS)
def test_turning_robot_and_part_together_keeps_the_motion(tmp_path, name):
    before = plan(JOBS / name / "job.aml", tmp_path / "before")
    aml, lib = moved_copy(tmp_path, name, TURN, move_robot=True)
    after = plan(aml, tmp_path / "after", lib)
    turned = load_job(aml, cells_dir=lib)
    assert (before / "costmap.csv").read_bytes() == (after / "costmap.csv").read_bytes()
    plan_a, plan_b = (json.loads((d / "summary.json").read_text())["plan"] for d in (before, after))
    assert plan_b["objective_value"] == pytest.approx(plan_a["objective_value"], rel=1e-9)
    _header_frames_are(after / f"{name}.src", turned)
    # the old program, its BASE_DATA and $ROBROOT lines replaced, runs on the turned cell with the
    # same joint motion
    src = before / f"{name}.src"
    original = verify_program(src, load_job(JOBS / name / "job.aml"))
    _replace_header(src, turned)
    report = verify_program(src, turned)
    assert report.ok, report.lines()
    np.testing.assert_allclose(report.q_rad, original.q_rad, atol=1e-9)


def _set_base_data(src: Path, T_world_part: np.ndarray) -> None:
    """The documented procedure: only the header's BASE_DATA line gets the measured frame."""
    x, y, z, a, b, c = xyzabc_from_pose(T_world_part)
    agg = f"{{X {x:.4f},Y {y:.4f},Z {z:.4f},A {a:.5f},B {b:.5f},C {c:.5f}}}"
    text = src.read_text(encoding="ascii")
    new, n = re.subn(r"(; BASE_DATA\[\d+\]=)\{[^}]*\}", lambda m: m.group(1) + agg, text)
    assert n == 1
    src.write_bytes(new.encode("ascii"))


def test_a_program_moved_to_a_remeasured_part_by_its_base_data(tmp_path):
    name = "paper_square"
    out = plan(JOBS / name / "job.aml", tmp_path / "plan")
    src = out / f"{name}.src"
    job = load_job(JOBS / name / "job.aml")
    original = verify_program(src, job)
    assert original.ok, original.lines()
    # the part is clamped 30 mm further away and turned by 4° on the table
    shift = pose_from_xyzabc([30.0, 15.0, 0.0, 4.0, 0.0, 0.0])
    T_world_moved = job.T_world_part @ shift  # moved in its own frame (about its origin)
    aml, _ = moved_copy(tmp_path, name, T_world_moved @ np.linalg.inv(job.T_world_part), False)
    moved = load_job(aml)
    np.testing.assert_allclose(moved.T_world_part, T_world_moved, atol=1e-9)
    # the unedited program does not fit the moved part: the base-frame check says so
    stale = verify_program(src, moved)
    assert not stale.check("base frame").ok
    # edit BASE_DATA only: every check passes on the moved part
    dat_before = (out / f"{name}.dat").read_bytes()
    _set_base_data(src, moved.T_world_part)
    report = verify_program(src, moved)
    assert report.ok, report.lines()
    assert (out / f"{name}.dat").read_bytes() == dat_before  # the E6POS did not change
    # same positions in the part frame, a new joint motion
    solved = np.isfinite(report.q_rad).all(axis=1) & np.isfinite(original.q_rad).all(axis=1)
    assert solved.sum() > 10
    dq = np.abs(report.q_rad[solved] - original.q_rad[solved]).max()
    assert dq > np.radians(0.5)
    r = run_rmp("verify", src, "--job", aml, "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["ok"], r.stdout + r.stderr
