"""The gouge check: cutter and shank against the workpiece mesh along the whole motion.

End to end: a contour finish run too close to the wall (cutter into the wall), a slot 0.5 mm
deeper than a_p, a cutter whose flutes are shorter than a_p and a wide shank in a deep pocket
are each exit 2 naming the edge and k, with nothing written; every shipped job plans, and the
same deep pocket with a slim shank too. The fast check (surface samples of the part tested
against the swept tool) is held against a brute-force oracle (dense samples of the tool's
volume tested with trimesh's containment) and against a motion with many more points.
"""

from __future__ import annotations

import importlib.util
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
from conftest import CELLS, JOBS, SHIPPED_JOBS

from rmp.errors import InputError
from rmp.job import load_job
from rmp.job.cells import load_tool
from rmp.motion import MotionKind
from rmp.motion import gouge as G
from rmp.rmpspace import RmpSpace
from rmp.tolerances import GOUGE_SAMPLE_MM, GOUGE_TOL_MM

Y_OFFSET = '<GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="-4"/>'
Z_OFFSET = (
    '<GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" min="0" max="0" value="0"/>'
)
CUTTER_TEETH = '<Attribute Name="NrTeeth" AttributeDataType="xs:int"><Value>4</Value></Attribute>'
GOUGE_LINE = re.compile(
    r"^error: .*job\.aml: gouge: the (cutter|shank) enters the workpiece at edge (\d+) "
    r"\('(\w+)'\), k ([\d.]+) \((\w+)\) \(([\d.]+) mm deep\); .+$"
)


def _make_job(tmp_path: Path, base: str, edits=(), files=None) -> Path:
    """A copy of shipped job ``base`` (and of the cells library) with text ``edits``
    ``(file, old, new)`` applied and ``files`` {name: bytes} written into the job folder."""
    shutil.copytree(JOBS / base, tmp_path / "job")
    shutil.copytree(CELLS, tmp_path / "cells")
    for name, data in (files or {}).items():
        (tmp_path / "job" / name).write_bytes(data)
    for rel, old, new in edits:
        p = tmp_path / rel
        text = p.read_text()
        assert text.count(old) == 1, (rel, old)
        p.write_text(text.replace(old, new))
    return tmp_path / "job" / "job.aml"


def _cutter_edit(**attrs) -> tuple[str, str, str]:
    """Add length attributes (mm) to the shipped cell's Cutter."""
    extra = "".join(
        f'<Attribute Name="{k}" Unit="mm" AttributeDataType="xs:double"><Value>{v}</Value>'
        "</Attribute>"
        for k, v in attrs.items()
    )
    return "cells/kr270_milling/cell.aml", CUTTER_TEETH, CUTTER_TEETH + extra


def _plan_gouge(cli, job: Path, tmp_path: Path) -> re.Match:
    out = tmp_path / "out"
    res = cli("plan", job, "--out", out, "--planner", "grid", "--no-plots", "-q")
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    m = GOUGE_LINE.match(lines[0])
    assert m, lines[0]
    assert not out.exists()
    return m


def _make_examples():
    spec = importlib.util.spec_from_file_location("make_examples", JOBS / "make_examples.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# ------------------------------------------------------------------ end to end: rmp plan


def test_contour_finish_too_close_to_the_wall_is_a_gouge(cli, tmp_path):
    """hex_boss with the cutter centre 3 mm (not 4 = r) from the boss: with a_e = 0.5 the
    cutter reaches 0.5 mm beyond its planned strip into the boss wall, on the first edge."""
    job = _make_job(
        tmp_path, "hex_boss", [("job/process.xml", Y_OFFSET, Y_OFFSET.replace("-4", "-3"))]
    )
    m = _plan_gouge(cli, job, tmp_path)
    assert m.group(1) == "cutter" and m.group(5) in ("plunge", "path")
    assert m.group(2) == "1" and float(m.group(4)) <= 1.0
    assert float(m.group(6)) == pytest.approx(0.5, abs=0.02)


def test_slot_deeper_than_a_p_is_a_gouge(cli, tmp_path):
    """paper_square with the tip 0.5 mm below the pocket floor: the cutter cuts 1.5 mm of
    material where a_p = 1 mm is planned."""
    z = Z_OFFSET.replace('min="0" max="0" value="0"', 'value="0.5"')
    job = _make_job(tmp_path, "paper_square", [("job/process.xml", Z_OFFSET, z)])
    m = _plan_gouge(cli, job, tmp_path)
    assert m.group(1) == "cutter" and (m.group(2), m.group(3)) == ("1", "AB")
    assert float(m.group(6)) == pytest.approx(0.5, abs=0.02)


def test_flutes_shorter_than_a_p_make_the_shank_cut(cli, tmp_path):
    """A 1 mm deep slot with 0.6 mm of flutes: the shank meets the top 0.4 mm of the strip."""
    job = _make_job(tmp_path, "paper_square", [_cutter_edit(Length=0.6)])
    m = _plan_gouge(cli, job, tmp_path)
    assert m.group(1) == "shank"
    assert float(m.group(6)) == pytest.approx(0.4, abs=0.02)


def _deep_pocket_job(tmp_path: Path, **cutter) -> Path:
    """A 20 mm deep 86 × 86 mm pocket (floor z 59; the tool holder, 26 mm above the tip, stays
    6 mm above it, clear by more than the cell's collision clearance) whose wall AB is finished
    by a contour pass (hex_boss's process: a_p 5, a_e 0.5, centre 4 mm off the wall) along
    78 mm of its floor edge, with the cell's cutter given the lengths ``cutter``."""
    ex = _make_examples()
    block = ex.prism_with_feature(ex.rectangle(160, 160), 0.0, 79.0, ex.rectangle(86, 86), -20.0)
    edits = [_cutter_edit(**cutter)] if cutter else []
    job = _make_job(tmp_path, "paper_square", edits)
    text = job.read_text()
    for name in ("BC", "CD", "DA"):  # keep edge AB only
        text = re.sub(rf'\s*<InternalElement ID="{name}".*?\n          </InternalElement>', "",
                      text, count=1, flags=re.S)  # fmt: skip
    for old, new in (("-43</Value>", "-39</Value>"), ("43</Value>", "39</Value>")):
        text = text.replace(f"<Value>{old}", f"<Value>{new}", 1)
    job.write_text(text)
    shutil.copy(JOBS / "hex_boss" / "process.xml", job.parent / "process.xml")
    (job.parent / "block.stl").write_bytes(trimesh.exchange.stl.export_stl(block))
    return job


def test_deep_pocket_wall_with_a_wide_shank_is_a_gouge(cli, tmp_path):
    """Flutes 10 mm, shank 10 mm wide: the shank meets the 20 mm pocket wall 1 mm deep."""
    job = _deep_pocket_job(tmp_path, Length=10, ShankDiameter=10)
    loaded = load_job(job)
    assert loaded.product.n_edges == 1 and loaded.cell.cutter.shank_diameter_mm == 10
    m = _plan_gouge(cli, job, tmp_path)
    assert m.group(1) == "shank" and (m.group(2), m.group(3)) == ("1", "AB")
    assert float(m.group(6)) == pytest.approx(1.0, abs=0.02)


def test_deep_pocket_wall_with_a_slim_shank_plans(cli, tmp_path):
    """The same pocket with the cutter's own diameter up the shank: it touches the wall only."""
    job = _deep_pocket_job(tmp_path, Length=10)
    res = cli("plan", job, "--out", tmp_path / "out", "--planner", "grid", "--no-plots", "-q")
    assert res.returncode == 0, res.stderr


def test_inspect_warns_of_a_gouge(cli, tmp_path):
    job = _make_job(
        tmp_path, "hex_boss", [("job/process.xml", Y_OFFSET, Y_OFFSET.replace("-4", "-3"))]
    )
    res = cli("inspect", job, "--json")
    assert res.returncode == 0, res.stderr
    assert re.search(
        r"^warning: gouge: the cutter enters the workpiece at edge 1 ", res.stderr, re.M
    )
    assert "before planning" in res.stderr


# ------------------------------------------------------------------ no false positives


@pytest.mark.parametrize("name", SHIPPED_JOBS)
def test_shipped_jobs_have_no_gouge_at_nominal_rotation(name):
    job = load_job(JOBS / name / "job.aml")
    assert G.nominal_gouge_warning(job) is None


# ------------------------------------------------------------------ the fast check itself


def _solid(r=4.0, flute=10.0, shank_r=5.0, shank=10.0) -> G.ToolSolid:
    return G.ToolSolid(r, flute, shank_r, shank)


def _pose(tip, feed=(-1.0, 0, 0)) -> tuple[np.ndarray, np.ndarray]:
    """A TCP frame with the tool pointing down (axis −z) at ``tip``, and its feed frame (feed
    −x: the feed frame's y is +y, so the material of the block lies on its +y side)."""
    x = np.asarray(feed, float)
    z = np.array([0.0, 0, -1])
    R = np.column_stack([x, np.cross(z, x), z])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, tip
    return T, R


#: A block 40 × 40 × 30 with its top face at z = 0 and its wall at y = 0 (material at y > 0).
BLOCK_LO, BLOCK_HI = np.array([-20.0, 0, -30]), np.array([20.0, 40, 0])
BLOCK = trimesh.creation.box(bounds=np.stack([BLOCK_LO, BLOCK_HI]))


def _oracle(T, R, solid, strip, cutting):
    """Brute force: the tool's volume on a dense cylindrical grid (0.05 mm radially, 3° round,
    0.1 mm along the axis, up to the block's top face), the material by the block's bounds."""
    top = min(solid.length_mm, BLOCK_HI[2] - T[2, 3] + 0.1)  # the tool points down
    H, RR, TH = (
        a.ravel()
        for a in np.meshgrid(
            np.arange(0.05, top, 0.1),
            np.arange(0.0, solid.reach_mm, 0.05),
            np.radians(np.arange(0.0, 360.0, 3.0)),
            indexing="ij",
        )
    )
    keep = (RR < solid.radius_at(H) - GOUGE_TOL_MM) & (H > GOUGE_TOL_MM)
    H, RR, TH = H[keep], RR[keep], TH[keep]
    local = np.column_stack([RR * np.cos(TH), RR * np.sin(TH), -H])  # tool frame, body at −z
    P = local @ T[:3, :3].T + T[:3, 3]
    inside = np.all((P > BLOCK_LO) & (P < BLOCK_HI), axis=1)
    q = (P - T[:3, 3]) @ R  # feed frame (u, v, w)
    depth = solid.radius_at(H) - RR
    if cutting:
        above = np.maximum(-q[:, 2] - min(strip.depth_mm, solid.flute_mm), 0.0)
        beside = np.maximum(np.maximum(strip.v_lo_mm - q[:, 1], q[:, 1] - strip.v_hi_mm), 0.0)
        out = np.hypot(above, beside)
        depth = np.minimum(depth, out)
        inside &= out > GOUGE_TOL_MM
    return float(depth[inside].max()) if inside.any() else None


def _fast(T, R, solid, strip, cutting):
    kind = [MotionKind.path.value] * 2 if cutting else [MotionKind.approach.value] * 2
    sw = G.sweep(np.stack([T, T]), np.array(kind), np.stack([R, R]), solid)
    g = G.find_gouge(BLOCK, sw, solid, strip)
    return None if g is None else g.depth_mm


CLIMB = G.Strip(5.0, 3.5, 4.0)  # a_p 5, a_e 0.5 on the +y side
SLOT = G.Strip(1.0, -4.0, 4.0)


@pytest.mark.parametrize(
    "tip, cutting, strip",
    [
        ((0, -3.0, -5), True, CLIMB),  # 0.5 mm beyond the strip into the wall
        ((0, -4.0, -5), True, CLIMB),  # touching the wall: no gouge
        ((0, -3.7, -5), True, CLIMB),  # 0.3 mm into the wall, within a_e: no gouge
        ((0, -3.0, -12), True, CLIMB),  # the shank (r 5) 2 mm into the wall
        ((0, -6.0, -12), True, CLIMB),  # the shank 1 mm off the wall: free
        ((0, 20.0, -0.6), True, SLOT),  # a slot 0.6 deep with a_p 1: fine
        ((0, 20.0, -1.7), True, SLOT),  # a slot 0.7 mm deeper than a_p
        ((0, -3.0, -5), False, CLIMB),  # a rapid move into the wall
        ((10, 2.0, -3), True, G.Strip(5.0, -4.0, 4.0)),  # a slot across the wall's edge: fine
    ],
)
def test_fast_check_agrees_with_a_brute_force_oracle(tip, cutting, strip):
    solid = _solid()
    T, R = _pose(np.asarray(tip, float))
    want = _oracle(T, R, solid, strip, cutting)
    got = _fast(T, R, solid, strip, cutting)
    assert (want is None) == (got is None), (want, got)
    if want is not None:
        assert got == pytest.approx(want, abs=0.06)


def test_buried_tool_is_a_gouge():
    """A tool sunk whole into the block (no surface inside it) is found by its shank top."""
    T, R = _pose(np.array([0.0, 20.0, -25.0]))
    solid = G.ToolSolid(2.0, 2.0, 2.0, 2.0)
    g = G.find_gouge(
        BLOCK,
        G.sweep(np.stack([T, T]), np.array(["approach"] * 2), np.stack([R, R]), solid),
        solid,
        G.Strip(1.0, -2.0, 2.0),
    )
    assert g is not None and g.part == "shank" and np.isnan(g.depth_mm)


def _refined(T, kind, edge, k, R_feed, times: int):
    """The same motion with every move split into ``times`` LIN pieces (straight moves, the
    orientation of the end kept: what the controller runs)."""
    out = [[T[0]], [kind[0]], [edge[0]], [k[0]], [R_feed[0]]]
    for i in range(1, len(T)):
        for s in np.arange(1, times + 1) / times:
            Ti = T[i].copy()
            Ti[:3, 3] = T[i - 1][:3, 3] + s * (T[i][:3, 3] - T[i - 1][:3, 3])
            for lst, v in zip(out, (Ti, kind[i], edge[i], k[i], R_feed[i]), strict=True):
                lst.append(v)
    return [np.array(v) for v in out]


@pytest.mark.parametrize("y", ["-3", "-4"])
def test_result_does_not_depend_on_the_motion_point_count(tmp_path, y):
    job = load_job(
        _make_job(tmp_path, "hex_boss", [("job/process.xml", Y_OFFSET, Y_OFFSET.replace("-4", y))])
    )
    T, kind, edge, k, R_feed = G.nominal_motion(job, RmpSpace.from_job(job))
    T5, kind5, edge5, k5, R5 = _refined(T, kind, edge, k, R_feed, 5)
    assert len(T5) > 4 * len(T)
    g1 = G.motion_gouge(job, T, kind, R_feed)
    g5 = G.motion_gouge(job, T5, kind5, R5)
    assert (g1 is None) == (g5 is None) == (y == "-4")
    if g1 is not None:
        assert g1.part == g5.part and g1.depth_mm == pytest.approx(g5.depth_mm, abs=0.02)
        np.testing.assert_allclose(g1.point_mm, g5.point_mm, atol=2 * GOUGE_SAMPLE_MM)


def test_feed_frames_along_a_motion_match_the_planned_ones():
    """On a straight edge the feed read from the motion is the edge direction, and a plunge
    takes the feed of the path after it."""
    T, R = _pose(np.zeros(3), feed=(1.0, 0, 0))
    Ts = np.stack([T, T, T, T])
    Ts[0, 2, 3] = 50.0  # approach above, plunge down to the start, two path points along x
    Ts[2, 0, 3], Ts[3, 0, 3] = 1.0, 2.0
    np.testing.assert_allclose(G.feed_frames_along(Ts), np.stack([R] * 4), atol=1e-12)


# ------------------------------------------------------------------ the cutter's fields


def test_tool_file_shank_fields(tmp_path):
    src = (CELLS / "tools" / "milling_spindle_offaxis_d12.toml").read_text()
    p = tmp_path / "tool.toml"
    p.write_text(
        src.replace(
            "length_mm = 38.0", "length_mm = 38.0\nshank_diameter_mm = 16\nshank_length_mm = 30"
        )
    )
    c = load_tool(p).cutter
    assert (c.flute_length_mm, c.shank_diameter_mm_or_default, c.shank_length_mm_or_default) == (
        38,
        16,
        30,
    )
    p.write_text(src.replace("length_mm = 38.0", "length_mm = 38.0\nshank_diameter_mm = -1"))
    with pytest.raises(InputError, match=r"cutter\.shank_diameter_mm: expected a positive number"):
        load_tool(p)
    p.write_text(src.replace("length_mm = 38.0\n", ""))
    c = load_tool(p).cutter
    assert (c.flute_length_mm, c.shank_diameter_mm_or_default, c.shank_length_mm_or_default) == (
        36,
        12,
        24,
    )


def test_cell_cutter_shank_attributes(tmp_path):
    job = _make_job(tmp_path, "paper_square", [_cutter_edit(ShankDiameter=0)])
    with pytest.raises(InputError, match="cutter ShankDiameter must be > 0"):
        load_job(job)


def test_verify_gouge_check(cli, tmp_path):
    """A program of the shipped slot passes ``rmp verify``'s gouge check; checked against the
    same job with flutes shorter than a_p, only the gouge check fails, naming the shank."""
    out = tmp_path / "out"
    res = cli("plan", JOBS / "paper_square" / "job.aml", "--out", out, "--planner", "grid",
              "--no-plots", "-q")  # fmt: skip
    assert res.returncode == 0, res.stderr
    src = next(out.glob("*.src"))
    res = cli("verify", src, "--job", JOBS / "paper_square" / "job.aml", "--json")
    assert res.returncode == 0, res.stdout
    short = _make_job(tmp_path / "short", "paper_square", [_cutter_edit(Length=0.6)])
    res = cli("verify", src, "--job", short, "--json")
    assert res.returncode != 0
    failed = [c for c in json.loads(res.stdout)["checks"] if not c["ok"]]
    assert [c["name"] for c in failed] == ["gouge"], failed
    assert failed[0]["text"].startswith("gouge: the shank enters the workpiece on the motion to")
