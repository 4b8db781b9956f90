"""The tool-centre path (rmp.product.toolpath): tool-radius compensation on both sides, smooth
chains, and the shipped jobs pocket_wall and tessellated_arcs against their design geometry."""

from __future__ import annotations

import csv
import shutil

import numpy as np
import pytest
from conftest import CELLS, JOBS, run_rmp

from rmp.job import load_job
from rmp.product import OffsetError, edge_rotation
from rmp.product.toolpath import tool_centre_path
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap

DOWN = np.array([0.0, 0.0, -1.0])  # tool axis into a face whose outward normal is +z


def _path(points, d, closed=True, l=100, smooth_deg=10.0, chord=0.01):
    """The product model of the polygon ``points`` (m, 2) at z = 0, tool axis -z."""
    P = np.column_stack([points, np.zeros(len(points))])
    S = P if closed else P[:-1]
    E = np.roll(P, -1, axis=0) if closed else P[1:]
    n = len(S)
    names = tuple(f"e{i + 1}" for i in range(n))
    axes = np.tile(DOWN, (n, 1))
    return tool_centre_path(S, E, axes, names, names, l, d, smooth_deg, chord)


def _arc(radius, a0_deg, a1_deg, step_deg, centre=(0.0, 0.0)):
    a = np.radians(np.arange(a0_deg, a1_deg + 1e-9, step_deg))
    return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])


def _dense(p, step=0.25):
    k = np.arange(0.0, p.k_max + 1e-9, step)
    return k, p.frames(k)


SQUARE = np.array([[0, 0], [80, 0], [80, 60], [0, 60]], float)  # CCW seen from above


# ---------------------------------------------------------------- compensation of polygons


def test_inside_offset_of_a_polygon_pocket_is_trimmed_at_the_corners():
    # CCW with the tool axis -z: y = z × x is the right of the feed, the pocket's inside is -y
    p = _path(SQUARE, -5.0)
    assert p.n_edges == 4  # four sharp corners: a turn in place at each
    np.testing.assert_allclose(p.starts_mm[:, :2], [[5, 5], [75, 5], [75, 55], [5, 55]])
    np.testing.assert_allclose(p.lengths_mm, [70, 50, 70, 50])
    _, T = _dense(p)
    xy = T[:, :2, 3]  # every point 5 mm inside the nearest side
    inner = np.minimum.reduce([xy[:, 0], 80 - xy[:, 0], xy[:, 1], 60 - xy[:, 1]])
    np.testing.assert_allclose(inner, 5.0, atol=1e-9)


def test_outside_offset_of_a_polygon_goes_round_the_corners_on_arcs():
    chord = 0.01
    p = _path(SQUARE, 5.0, chord=chord)
    knots = p.knots_mm[:, :2]
    # every knot 5 mm outside the rectangle (the distance to the rectangle, not to a side)
    q = np.abs(knots - [40, 30]) - [40, 30]
    dist = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
    np.testing.assert_allclose(dist, 5.0, atol=1e-9)
    # consecutive knots on an arc: their chord keeps within the chord tolerance of the circle
    corner = np.array([[80, 60], [0, 60], [0, 0], [80, 0]], float)
    on_arc = np.all(q > 1e-9, axis=1)
    idx = np.flatnonzero(on_arc[:-1] & on_arc[1:])
    mid = 0.5 * (knots[idx] + knots[idx + 1])
    sag = 5.0 - np.min(np.linalg.norm(mid[:, None] - corner[None], axis=2), axis=1)
    assert 0 < sag.max() <= chord + 1e-12
    # the frame turns continuously: one full turn, never more than an arc step between knots
    x = p.knot_rotations[:, :, 0]
    step = np.degrees(np.arccos(np.clip(np.sum(x[1:] * x[:-1], axis=1), -1, 1)))
    assert step.max() <= np.degrees(2 * np.arccos(1 - chord / 5.0)) + 1e-9


def test_open_contour_ends_on_the_plain_offset_of_its_end_edges():
    p = _path(SQUARE, 5.0, closed=False)  # three sides, outside: two arcs, no closing arc
    np.testing.assert_allclose(p.starts_mm[0, :2], [0, -5])
    np.testing.assert_allclose(p.ends_mm[-1, :2], [0, 65])
    turn = np.degrees(np.arccos(np.clip(p.end_rotations[-1][:, 0] @ [-1, 0, 0], -1, 1)))
    assert turn == pytest.approx(0.0, abs=1e-9)  # it ends along the last side


def test_an_edge_too_short_between_two_inside_corners_is_bad_input():
    slot = np.array([[0, 0], [8, 0], [8, 40], [0, 40]], float)  # 8 mm wide: a D10 cannot turn
    with pytest.raises(OffsetError, match=r"edge 'e1' \(e1\) is 8 mm long, too short for the "
                       r"tool radius 5 mm .* at most 8 mm diameter"):  # fmt: skip
        _path(slot, -5.0)


# ---------------------------------------------------------------- tessellated arcs and fillets


def test_concave_fillet_is_followed_exactly_on_the_offset_circle():
    # a pocket corner: two sides joined by a fillet of radius 10 in 5° facets, cutter radius 6
    pts = np.vstack([[[-40, -30]], _arc(10, 270, 360, 5, (30, -20)), [[40, 40], [-40, 40]]])
    p = _path(pts, -6.0)
    fillet = np.linalg.norm(p.knots_mm[:, :2] - [30, -20], axis=1)
    on = np.flatnonzero(fillet < 10.0 - 1e-6)  # the knots round the fillet centre
    assert len(on) == 19
    np.testing.assert_allclose(fillet[on[1:-1]], 4.0, atol=1e-9)  # the facets' vertices
    # the tangent points: offset along the bisector of a side and a facet (2.5° off radial)
    np.testing.assert_allclose(fillet[on[[0, -1]]], 4.0, atol=6 * (1 / np.cos(np.radians(2.5)) - 1))


def test_fillet_tighter_than_the_cutter_is_bad_input_naming_the_radius():
    pts = np.vstack([[[-40, -30]], _arc(2.5, 270, 360, 5, (40, -27.5)), [[42.5, 40], [-40, 40]]])
    message = r"has radius 2.5 mm, smaller than the tool radius 3 mm: use a cutter of at most 5 mm"
    with pytest.raises(OffsetError, match=r"fillet at edges 'e\d+'–'e\d+' " + message):
        _path(pts, -3.0)


def test_a_90_facet_arc_is_one_smooth_segment_with_few_rows():
    pts = _arc(50.0, 0.0, 90.0, 1.0)  # 90 facets of 1°
    p = _path(pts, 0.0, closed=False, l=100)
    assert p.n_edges == 1 and p.k_max == 100  # one segment of l units, not 90·l
    k, T = _dense(p, 1.0)
    x = T[:, :3, 0]
    turn = np.degrees(np.arccos(np.clip(np.sum(x[1:] * x[:-1], axis=1), -1, 1)))
    assert turn.max() < 1.5  # the frame's x follows the tangent, ~0.9° per row
    assert np.sum(turn) == pytest.approx(89.0, abs=0.6)  # bisector to bisector, end to end


def test_smooth_angle_decides_chain_or_corner():
    pts = _arc(50.0, 0.0, 90.0, 15.0)  # 15° facets
    assert _path(pts, 0.0, closed=False, smooth_deg=10.0).n_edges == 6
    assert _path(pts, 0.0, closed=False, smooth_deg=20.0).n_edges == 1


def test_convex_tessellated_arc_offset_lands_on_the_offset_circle():
    pts = _arc(20.0, 0.0, 90.0, 2.0)[::-1]  # clockwise round the centre, which is on the +y side
    p = _path(pts, -4.0, closed=False)
    r = np.linalg.norm(p.knots_mm[:, :2], axis=1)
    np.testing.assert_allclose(r[1:-1], 24.0, atol=1e-9)


def test_a_whole_turn_is_split_so_the_rotations_need_not_wrap():
    circle = _arc(30.0, 0.0, 358.0, 2.0)
    p = _path(circle, 0.0)
    assert p.n_edges == 2
    R0, R1 = p.end_rotations[0], p.rotations[1]
    np.testing.assert_allclose(R0, R1, atol=1e-12)  # a junction without a corner


def test_knots_are_rows_whatever_the_grid_step():
    job = load_job(JOBS / "tessellated_arcs" / "job.aml")
    space = RmpSpace.from_job(job)
    cm = build_costmap(job, space, GridSpec(dk=10.0, dalpha_step_deg=10.0))
    assert len(cm.junction_rows) == 1 and np.allclose(cm.corner_shift_deg, 0.0, atol=1e-9)
    assert cm.n_k == 41  # 400 path units for 184 edges (a unit per degree of turn), not 18400


# ---------------------------------------------------------------- shipped jobs, analytic check


def _rounded_rect_distance(xy, half, r):
    """Distance of points (m, 2) from the curve |p| - half = r (a rounded rectangle)."""
    q = np.abs(xy) - (np.asarray(half) - r)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)
    return np.abs(outside - r)


#: job -> (half sizes, corner radius, z) of the tool-centre curve from the design dimensions:
#: the pocket 100 x 80 with R10 fillets less the D12 radius 6; the boss 120 x 80 with R20
#: corners plus the D8 radius 4.
DESIGN = {
    "pocket_wall": ((44.0, 34.0), 4.0, 55.0),
    "tessellated_arcs": ((64.0, 44.0), 24.0, 20.0),
}


@pytest.fixture(scope="module", params=sorted(DESIGN))
def planned(request, tmp_path_factory):
    name = request.param
    out = tmp_path_factory.mktemp(name) / "out"
    res = run_rmp("plan", JOBS / name / "job.aml", "--out", out, "--quiet", "--no-plots")
    assert res.returncode == 0, res.stderr
    return name, out


@pytest.mark.ompl
def test_shipped_contour_lies_on_the_analytic_offset_curve(planned):
    name, out = planned
    job = load_job(JOBS / name / "job.aml")
    with open(out / "path.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    P = np.array([[float(r[c]) for c in ("x_mm", "y_mm", "z_mm")] for r in rows])
    T = np.linalg.inv(job.T_base_part)
    local = P @ T[:3, :3].T + T[:3, 3]
    half, radius, z = DESIGN[name]
    d = _rounded_rect_distance(local[:, :2], half, radius)
    assert len(P) >= len(job.product.knots_mm) - 2 and d.max() <= 0.01
    np.testing.assert_allclose(local[:, 2], z, atol=1e-6)


@pytest.mark.ompl
def test_shipped_contour_verifies(planned, cli):
    name, out = planned
    r = cli("verify", out / f"{name}.src", "--job", JOBS / name / "job.aml")
    assert r.returncode == 0, r.stdout + r.stderr


# ---------------------------------------------------------------- plan refuses, inspect warns


def _copy(tmp_path, name):
    dst = tmp_path / "jobs" / name
    shutil.copytree(JOBS / name, dst)
    shutil.copytree(CELLS, tmp_path / "cells")
    return dst


def _set_offset(job_dir, old, new):
    p = job_dir / "process.xml"
    text = p.read_text()
    old_attr = f'name="Y_FrameConstraint" unit="mm" type="Fixed" value="{old}"'
    assert text.count(old_attr) == 1
    p.write_text(text.replace(old_attr, old_attr.replace(f'"{old}"', f'"{new}"')))


def test_too_tight_fillet_plan_refuses_and_inspect_warns(tmp_path, cli):
    job = _copy(tmp_path, "pocket_wall")
    _set_offset(job, "-6", "-12")  # a D24 cutter in R10 fillets
    r = cli("plan", job / "job.aml", "--out", tmp_path / "out", "--planner", "grid")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "has radius 10 mm, smaller than the tool radius 12 mm" in r.stderr
    assert not (tmp_path / "out").exists()
    r = cli("inspect", job / "job.aml")
    assert r.returncode == 0
    assert "warning: rmp plan would refuse this job: fillet at edges" in r.stderr


def test_wrong_side_plan_refuses_and_inspect_warns(tmp_path, cli):
    job = _copy(tmp_path, "tessellated_arcs")
    _set_offset(job, "-4", "4")  # the cutter centre inside the boss
    r = cli("plan", job / "job.aml", "--out", tmp_path / "out", "--planner", "grid")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "puts the cutter centre inside the material along edge 'e1'" in r.stderr
    assert "use Y_FrameConstraint -4 or reverse the edge order" in r.stderr
    r = cli("inspect", "--json", job / "job.aml")
    assert r.returncode == 0 and "cutter centre inside the material" in r.stderr


def test_inside_corners_of_a_polygon_pocket_plan_and_verify(tmp_path, cli):
    job = _copy(tmp_path, "paper_square")
    _set_offset(job, "0", "-3")  # a finishing pass 3 mm inside the square's sides
    out = tmp_path / "out"
    args = ("--out", out, "--planner", "grid", "--dk", "5", "--dalpha-step", "5", "--no-plots")
    r = cli("plan", job / "job.aml", *args)
    assert r.returncode == 0, r.stderr
    r = cli("verify", out / "paper_square.src", "--job", job / "job.aml")
    assert r.returncode == 0, r.stdout
    loaded = load_job(job / "job.aml")
    assert loaded.product.n_edges == 4 and np.allclose(loaded.product.lengths_mm, 80.0)


def test_edge_rotation_is_the_frame_of_straight_knots():
    p = _path(SQUARE, -5.0)
    d = np.diff(np.vstack([SQUARE, SQUARE[:1]]), axis=0)
    R = edge_rotation(np.column_stack([d, np.zeros(4)]), np.tile(DOWN, (4, 1)))
    np.testing.assert_array_equal(p.rotations, R)


def test_shipped_facet_jobs_are_what_the_generator_writes():
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_examples", JOBS / "make_examples.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    for name in gen.FACET_JOBS:
        assert (JOBS / name / "job.aml").read_text(encoding="utf-8") == gen.write_facet_job(name)
