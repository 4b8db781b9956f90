"""Units sanity: a part drawn in metres or inches and read as mm is caught with a ModelUnit hint.

Each case scales a shipped part as if it had been exported in another unit and checks the exit
code and the one line rmp prints; setting the suggested ModelUnit must then give back the
shipped job exactly (the same edges and path in the robot base).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
from conftest import JOBS, REPO, run_rmp

from rmp.job import load_job
from rmp.job.sanity import reach_mm
from rmp.resource import tcp_pose

#: an STL stores float32 coordinates; scaled back they agree to this (mm)
F32_MM = 1e-4
UNIT_LINE = '"ModelUnit" AttributeDataType="xs:string"><Value>mm</Value>'


def _scaled_job(tmp_path: Path, job: str, stl: str, factor: float, unit: str = "mm") -> Path:
    """The shipped ``job`` with its STL's coordinates times ``factor`` and ModelUnit ``unit``."""
    shutil.copytree(JOBS / job, tmp_path / "job")
    shutil.copytree(REPO / "cells", tmp_path / "cells")
    mesh = trimesh.load(tmp_path / "job" / stl)
    mesh.apply_scale(factor)
    mesh.export(tmp_path / "job" / stl)
    aml = tmp_path / "job" / "job.aml"
    text = aml.read_text(encoding="utf-8")
    assert text.count(UNIT_LINE) == 1
    aml.write_text(text.replace(UNIT_LINE, UNIT_LINE.replace(">mm<", f">{unit}<")))
    return aml


def _lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line]


def test_a_part_in_metres_is_bad_input_with_the_metre_hint(tmp_path):
    job = _scaled_job(tmp_path, "hex_boss", "plate.stl", 1e-3)
    proc = run_rmp("inspect", job)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    (line,) = _lines(proc.stderr)
    assert line.startswith(f"error: {job}: the workpiece STL 'plate.stl' is 0.3138 mm across")
    assert "smaller than the 8 mm cutter" in line
    assert line.endswith("set ModelUnit m (then 313.8 mm)")


def test_a_part_in_inches_warns_with_the_inch_hint(tmp_path):
    job = _scaled_job(tmp_path, "hex_boss", "plate.stl", 1 / 25.4)
    proc = run_rmp("inspect", job)
    assert proc.returncode == 0, proc.stderr
    warnings = [line for line in _lines(proc.stderr) if line.startswith("warning: ")]
    assert len(warnings) == 1, proc.stderr
    assert "the machining path on the workpiece STL 'plate.stl' spans only" in warnings[0]
    assert "mostly shorter than the radius of the 8 mm cutter" in warnings[0]
    assert "set ModelUnit inch (then " in warnings[0]


def test_a_part_in_inches_smaller_than_the_cutter_is_bad_input(tmp_path):
    # a 3 x 3 x 1 inch block exported in inches, read as mm: 4.36 "mm" across
    job = _scaled_job(tmp_path, "hex_boss", "plate.stl", 1.0)
    trimesh.creation.box((3.0, 3.0, 1.0)).export(job.parent / "plate.stl")
    proc = run_rmp("inspect", job)
    assert proc.returncode == 2
    (line,) = _lines(proc.stderr)
    assert "'plate.stl' is 4.359 mm across with ModelUnit mm, smaller than the 8 mm cutter" in line
    assert "set ModelUnit inch (then 110.7 mm) or m" in line


def test_a_part_in_mm_read_as_metres_warns_with_the_mm_hint(tmp_path):
    job = _scaled_job(tmp_path, "hex_boss", "plate.stl", 1.0, unit="m")
    proc = run_rmp("inspect", job)
    line = next(x for x in _lines(proc.stderr) if "robot's reach" in x)
    assert line.startswith("warning: the workpiece STL 'plate.stl' is 313847 mm across")
    assert line.endswith("set ModelUnit mm (then 313.8 mm)")


@pytest.mark.parametrize(("factor", "unit"), [(1e-3, "m"), (1 / 25.4, "inch")])
def test_the_suggested_unit_gives_back_the_shipped_job(tmp_path, factor, unit):
    shipped = load_job(JOBS / "hex_boss" / "job.aml")
    fixed = load_job(_scaled_job(tmp_path, "hex_boss", "plate.stl", factor, unit))
    assert fixed.warnings == shipped.warnings == ()
    assert fixed.product.edge_ids == shipped.product.edge_ids
    np.testing.assert_allclose(fixed.product.starts_mm, shipped.product.starts_mm, atol=F32_MM)
    np.testing.assert_allclose(fixed.product.ends_mm, shipped.product.ends_mm, atol=F32_MM)


def test_the_reach_bounds_the_tcp_distance_from_the_shoulder():
    """Forward kinematics over random joint values: the TCP never lies farther from the A1 axis
    point at shoulder height than :func:`reach_mm`, and the stretched arm comes close to it."""
    cell = load_job(JOBS / "paper_square" / "job.aml").cell
    robot, ee = cell.robot, cell.end_effector
    rng = np.random.default_rng(7)
    q = rng.uniform(robot.q_min, robot.q_max, size=(4000, 6))
    q[0] = 0.0  # stretched forward
    shoulder = np.array([0.0, 0.0, robot.joint_origins_mm[0, 2]])
    dist = np.linalg.norm(tcp_pose(robot, ee, q)[:, :3, 3] - shoulder, axis=1)
    bound = reach_mm(cell)
    assert dist.max() <= bound
    assert dist.max() >= 0.9 * bound
