"""The shipped jobs and cell: schema validity, interpretation, cells lookup, bad input."""

import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import CELLS, JOBS, ROOT, SHIPPED_JOBS
from lxml import etree

from rmp.errors import InputError
from rmp.job import find_cells_dir, load_job
from rmp.resource import ik_tcp_for_status, pose_from_xyzabc, within_limits


def _schema_path() -> Path | None:
    for parent in Path(__file__).resolve().parents:
        cand = parent / "shared" / "schema" / "CAEX_ClassModel_V.3.0.xsd"
        if cand.is_file():
            return cand
    return None


@pytest.mark.parametrize(
    "aml", sorted(str(p.relative_to(ROOT)) for p in [*JOBS.rglob("*.aml"), *CELLS.rglob("*.aml")])
)
def test_shipped_aml_files_are_valid_caex_3(aml):
    xsd = _schema_path()
    if xsd is None:
        pytest.skip("CAEX 3.0 schema (shared/schema/CAEX_ClassModel_V.3.0.xsd) not found")
    schema = etree.XMLSchema(etree.parse(str(xsd)))
    doc = etree.parse(str(ROOT / aml))
    assert schema.validate(doc), schema.error_log


def test_shipped_jobs_exist():
    assert {"paper_square", "hex_boss", "inclined_pocket"} <= set(SHIPPED_JOBS)


@pytest.mark.parametrize("name", SHIPPED_JOBS)
def test_shipped_jobs_load_and_are_reachable(name):
    job = load_job(JOBS / name / "job.aml")
    assert job.name == name
    p = job.product
    np.testing.assert_array_equal(p.ends_mm[:-1], p.starts_mm[1:])  # a continuous path
    # on the table in front of the robot
    pts = np.vstack([p.starts_mm, p.ends_mm])
    assert np.all((1500 <= pts[:, 0]) & (pts[:, 0] <= 2100)) and np.all(abs(pts[:, 1]) <= 500)
    assert np.all((600 <= pts[:, 2]) & (pts[:, 2] <= 1000))
    # every path point has a reachable tool rotation within the joint limits (Status 2)
    k = np.linspace(0, p.k_max, 2 * p.n_edges + 1)
    a = np.arange(-180.0, 180.0, 5.0)
    T = p.frames(k)[:, None] @ job.process.frames(a)[None]
    q, ok = ik_tcp_for_status(job.cell.robot, job.cell.end_effector, T, 2)
    valid = ok & within_limits(job.cell.robot, np.nan_to_num(q))
    print(f"{name}: valid share of the (k, dalpha) grid {valid.mean():.2f}")
    assert valid.any(axis=1).all() and valid.mean() > 0.3


def test_paper_square_job():
    job = load_job(JOBS / "paper_square" / "job.aml")
    p, proc, cell = job.product, job.process, job.cell
    assert p.n_edges == 4 and p.l == 100 and p.k_max == 400
    corners = np.array([[1757, -43, 759], [1843, -43, 759], [1843, 43, 759], [1757, 43, 759]])
    np.testing.assert_allclose(p.starts_mm, corners)
    np.testing.assert_allclose(p.lengths_mm, 86.0)
    # k = m·l is the end of edge m: the corners B, C, D, A
    np.testing.assert_allclose(
        p.frames(np.array([100.0, 200, 300, 400]))[:, :3, 3], np.roll(corners, -1, axis=0)
    )
    np.testing.assert_allclose(p.tool_axes, np.tile([0, 0, -1.0], (4, 1)))
    assert proc.force_N == pytest.approx(142.5, abs=1.0)
    assert proc.feed_mm_min == pytest.approx(300) and proc.entering_feed_mm_min == pytest.approx(60)
    assert (proc.dalpha_min_deg, proc.dalpha_max_deg) == (-180, 180)
    assert job.material == "St 44 / S275JR" and not job.warnings
    assert job.settings["l"] == 100 and job.settings["max_rotation_rate_deg_per_mm"] == 2.0
    assert job.settings["status"] is None
    np.testing.assert_allclose(cell.T_world_base[:3, 3], [500, 1500, 0])
    np.testing.assert_allclose(cell.gravity_base_mm_s2, [0, 0, -9810])
    assert (cell.tool_number, cell.base_number, cell.spindle_output) == (1, 1, 1)
    assert cell.spindle_dwell_s == 3 and cell.approach_mm == 50
    np.testing.assert_allclose(np.degrees(cell.home_rad), [0, -90, 90, 0, 0, 0])
    assert cell.load_number == 1 and cell.spindle_speed.output == 1
    # the workpiece frame (BASE_DATA) is the Product Frame in the cell world: (2300, 1500, 700)
    np.testing.assert_allclose(job.T_world_part[:3, 3], [2300, 1500, 700])
    np.testing.assert_allclose(cell.T_world_base @ job.T_base_part, job.T_world_part)
    assert cell.cutter.diameter_mm == 8 and cell.cutter.teeth == 4


def test_inclined_job_frames_follow_the_inclined_face():
    job = load_job(JOBS / "inclined_pocket" / "job.aml")
    theta = np.arctan2(60.0, 160.0)  # wedge: 40 mm high at x = -80, 100 mm at x = +80
    n_part = np.array([-np.sin(theta), 0.0, np.cos(theta)])  # outward normal of the incline
    T = pose_from_xyzabc([1750, -300, 700, 30, 0, 0])  # the job's placement, in the robot base
    n_base = T[:3, :3] @ n_part
    p = job.product
    assert abs(n_base[2]) < 0.95  # the tool axis is not vertical
    np.testing.assert_allclose(p.tool_axes, np.tile(-n_base, (p.n_edges, 1)), atol=1e-6)
    np.testing.assert_allclose(job.T_base_part, T, atol=1e-12)
    Tinv = np.linalg.inv(T)
    for m in range(p.n_edges):
        R = p.rotations[m]
        d = (p.ends_mm[m] - p.starts_mm[m]) / p.lengths_mm[m]
        np.testing.assert_allclose(R[:, 0], d, atol=1e-12)  # x along the edge
        np.testing.assert_allclose(R[:, 1], np.cross(R[:, 2], R[:, 0]), atol=1e-12)
        # the edges lie on the pocket floor, 1 mm below the inclined face z = 70 + x·60/160
        for k in (m * 100.0 + 1e-6, m * 100.0 + 50.0, (m + 1) * 100.0):
            q = Tinv @ p.frames(k)[:, 3]
            assert (q[:3] - [0, 0, 70]) @ n_part == pytest.approx(-1.0, abs=1e-4)
    assert not job.warnings and len(job.all_warnings()) == 2
    assert all("Listing 1" in w for w in job.process.warnings)
    assert job.process.spindle_speed_rpm == 10000 and job.process.teeth == 4
    assert job.process.depth_mm == 1 and job.process.feed_mm_min == 1000


def test_hex_boss_job_is_a_climb_contour_with_oblique_edges():
    job = load_job(JOBS / "hex_boss" / "job.aml")
    p = job.product
    # edge 1, then six segments that start with the arc round an outside corner (the last one
    # the arc that closes the contour): each segment m < 6 ends with edge m + 1
    assert p.n_edges == 7 and len(job.selected) == 6
    dirs = p.end_rotations[:6, :, 0]
    assert sum(abs(d[0]) < 0.99 and abs(d[1]) < 0.99 for d in dirs) == 4  # not axis-parallel
    # clockwise seen from above (the boss on the right of the feed)
    turn = np.cross(dirs, np.roll(dirs, -1, axis=0))[:, 2]
    assert np.all(turn < 0)
    assert job.process.mode == "climb" and job.process.offset_mm[1] == -4.0
    assert job.process.force_vector_N[1] < 0  # pushed away from the boss
    assert job.material == "C45 annealed" and not job.warnings


def _copy_job(tmp_path, name="paper_square", where="jobs"):
    dst = tmp_path / where / name
    shutil.copytree(JOBS / name, dst)
    return dst / "job.aml"


def test_cells_library_lookup(tmp_path):
    job = _copy_job(tmp_path)
    # no cells/ above the copy: the bundled library is used
    assert find_cells_dir(job) == CELLS.resolve()
    assert load_job(job).cell.name == "kr270_milling"
    # a nearer cells/ folder wins, --cells wins over both
    shutil.copytree(CELLS, tmp_path / "cells")
    aml = tmp_path / "cells" / "kr270_milling" / "cell.aml"
    aml.write_text(aml.read_text().replace("<Value>3</Value>", "<Value>7</Value>"))
    assert find_cells_dir(job) == tmp_path / "cells"
    assert load_job(job).cell.spindle_dwell_s == 7
    assert load_job(job, cells_dir=CELLS).cell.spindle_dwell_s == 3
    with pytest.raises(InputError, match="cells library folder not found"):
        load_job(job, cells_dir=tmp_path / "nope")


def _break(tmp_path, old, new, file="job.aml", name="paper_square"):
    job = _copy_job(tmp_path, name)
    f = job.parent / file
    text = f.read_text()
    assert old in text, old
    f.write_text(text.replace(old, new, 1))
    return job


@pytest.mark.parametrize(
    "old, new, words",
    [
        ('SchemaVersion="3.0"', 'SchemaVersion="2.15"', "SchemaVersion"),
        ('Name="paper_square"', 'Name="../../escape"', "job name"),
        ('Name="paper_square"', 'Name="nul"', "device name on Windows"),
        ('Name="paper_square"', 'Name="COM1.v2"', "device name on Windows"),
        ('Name="paper_square"', 'Name="square."', "trailing '.'"),
        ("<Value>block.stl</Value>", "<Value>../hex_boss/plate.stl</Value>", "outside"),
        ("<Value>block.stl</Value>", "<Value>/etc/passwd</Value>", "absolute"),
        ("<Value>block.stl</Value>", "<Value>https://example.com/block.stl</Value>", "URL"),
        ("<Value>process.xml</Value>", "<Value>file:///etc/passwd</Value>", "URL"),
        ("<Value>kr270_milling/cell.aml</Value>", "<Value>../jobs/x.aml</Value>", "outside"),
        ("<Value>St 44 / S275JR</Value>", "<Value>kryptonite</Value>", "unknown material"),
        ("<Value>world</Value>", "<Value>table</Value>", "FrameReference"),
        ("<Value>-43</Value></Attribute>", "<Value>-43.5</Value></Attribute>", "no feature edge"),
        (
            '<Attribute Name="x" Unit="mm" AttributeDataType="xs:double"><Value>2300',
            '<Attribute Name="x" AttributeDataType="xs:double"><Value>2300',
            "no Unit",
        ),
        ("<Value>2300</Value>", "<Value>23OO</Value>", "not a number"),
        ('Name="MachiningPath"', 'Name="Path"', "MachiningPath"),
        (
            '<Attribute Name="l" AttributeDataType="xs:int"><Value>100',
            '<Attribute Name="l" AttributeDataType="xs:int"><Value>0',
            "outside",
        ),
        ("/AutomationMLBaseRole/Process", "/AutomationMLBaseRole/Product", "role Product"),
        ("<Value>+z</Value>", "<Value>-z</Value>", "no adjacent face"),
    ],
)
def test_broken_jobs_raise_input_errors(tmp_path, old, new, words):
    job = _break(tmp_path, old, new)
    with pytest.raises(InputError) as exc:
        load_job(job)
    assert words in exc.value.message
    assert "\n" not in exc.value.one_line()


def test_zero_length_edge(tmp_path):
    # AB from A to A
    job = _break(
        tmp_path,
        '<Attribute Name="x" Unit="mm" AttributeDataType="xs:double"><Value>43</Value>',
        '<Attribute Name="x" Unit="mm" AttributeDataType="xs:double"><Value>-43</Value>',
    )
    with pytest.raises(InputError, match="zero length"):
        load_job(job)


def test_broken_files_referenced_by_the_job(tmp_path):
    job = _copy_job(tmp_path)
    (job.parent / "block.stl").write_bytes(b"\x00garbage" * 10)
    with pytest.raises(InputError) as exc:
        load_job(job)
    assert exc.value.path.endswith("block.stl") and "not an STL" in exc.value.message
    (job.parent / "block.stl").unlink()
    with pytest.raises(InputError, match="file not found"):
        load_job(job)


def test_table_clearance_warning(tmp_path):
    job = _break(tmp_path, "<Value>700</Value>", "<Value>650</Value>")
    assert any("below the top of the table" in w for w in load_job(job).warnings)


def test_shipped_stls_are_what_the_generator_makes():
    import importlib.util

    from rmp.product import load_stl

    spec = importlib.util.spec_from_file_location("make_examples", JOBS / "make_examples.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    for rel, mesh in gen.parts().items():
        shipped = load_stl(JOBS / rel)
        assert len(shipped.faces) == len(mesh.faces)
        # same triangles in the same order (the STL stores float32)
        np.testing.assert_allclose(shipped.triangles, mesh.triangles, atol=1e-4)
        assert shipped.volume == pytest.approx(mesh.volume, rel=1e-6)
