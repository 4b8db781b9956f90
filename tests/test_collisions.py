"""Collisions of the robot's envelopes, the tool's solids and the cutter with the table, the
fixtures and the workpiece: the geometry, the cost-map layer, the whole motion and verify."""

from __future__ import annotations

import json
import re
import shutil
from dataclasses import replace

import numpy as np
import pytest
import trimesh
from conftest import CELLS, JOBS, run_rmp

from rmp.errors import InfeasibleTaskError
from rmp.job import load_job
from rmp.job.model import StaticObject
from rmp.job.scene import collision_scene
from rmp.motion.collisions import check_motion_collisions
from rmp.resource import forward_kinematics, ik_for_status, invert_pose
from rmp.resource.collision import CollisionScene, Obstacle, first_hits
from rmp.resource.rotations import rot_axis
from rmp.resource.solids import box_solid
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap
from rmp.rmpspace.collision import collision_layer

CLAMPED = JOBS / "clamped_plate" / "job.aml"


@pytest.fixture(scope="module")
def clamped():
    return load_job(CLAMPED)


def _clamp_at(tmp_path, x: float, y: float):
    """A copy of the clamped-plate job with the clamp's top-face centre at (x, y) (part frame)."""
    for f in (JOBS / "clamped_plate").iterdir():
        shutil.copy(f, tmp_path / f.name)
    text = (tmp_path / "job.aml").read_text()
    head, clamp = text.split('Name="clamp_1"', 1)
    clamp = re.sub(r'(Name="x"[^>]*><Value>)[-\d.]+', rf"\g<1>{x:g}", clamp, count=1)
    clamp = re.sub(r'(Name="y"[^>]*><Value>)[-\d.]+', rf"\g<1>{y:g}", clamp, count=1)
    (tmp_path / "job.aml").write_text(head + 'Name="clamp_1"' + clamp)
    return tmp_path / "job.aml"


def _with_box(job, name, T_world_top, size):
    """The job with one more fixture: a box hanging below ``T_world_top``."""
    box = StaticObject(name, np.asarray(T_world_top, float), np.asarray(size, float))
    return replace(job, fixtures=(*job.fixtures, box))


def test_collision_geometry_is_read_from_the_cells_library(clamped):
    cell = clamped.cell
    assert {s.name for s in cell.tool_solids} == {"spindle body", "tool holder", "bracket"}
    assert [e.link for e in cell.robot_envelopes] == list(range(7))
    assert [f.name for f in clamped.fixtures] == ["clamp_1"]
    scene = collision_scene(clamped)
    labels = [o.label for o in scene.obstacles]
    assert labels == ["table 'Table'", "fixture 'clamp_1'", "workpiece"]
    # the spindle body, holder and cutter turn about the tool axis; the bracket does not
    coaxial = {b.name for b, c in zip(scene.bodies, scene.coaxial, strict=True) if c}
    assert coaxial == {"spindle body", "tool holder", "cutter"}
    # only the cutter may touch the workpiece
    allowed = {(scene.bodies[b].name, scene.obstacles[m].kind) for b, m in zip(
        *np.nonzero(~scene.allowed), strict=True)}  # fmt: skip
    assert allowed == {("cutter", "workpiece")}


def _spindle_body_frame(job, q):
    """World-independent: the spindle body's frame in the robot base at joint values q."""
    body = next(s for s in job.cell.tool_solids if s.name == "spindle body")
    return forward_kinematics(job.cell.robot, q) @ body.T_parent_solid, body


def _wall_beside(job, q, gap_mm):
    """A wall box whose face lies ``gap_mm`` from the spindle body's side, in the world."""
    T_body, body = _spindle_body_frame(job, q)
    r = body.dims_mm[0]
    side = T_body[:3, 1]  # a radial direction of the cylinder, away from the bracket
    T = np.eye(4)
    T[:3, :3] = T_body[:3, :3]
    T[:3, 3] = T_body[:3, 3] + side * (r + gap_mm + 50.0) + T_body[:3, 2] * 100.0
    return job.cell.T_world_base @ T  # top-face centre 100 mm up the body axis, 100 mm thick


@pytest.mark.parametrize("clearance", [2.0, 5.0, 20.0])
def test_spindle_body_driven_into_a_wall_and_the_clearance(clamped, clearance):
    q = np.array(clamped.cell.home_rad, float)
    for gap, hit in ((-10.0, True), (clearance - 0.5, True), (clearance + 0.5, False)):
        job = _with_box(clamped, "wall", _wall_beside(clamped, q, gap), [100.0, 100.0, 200.0])
        scene = collision_scene(job, clearance)
        got = first_hits(scene, q[None])[0]
        labels = scene.pair_label(got) if got >= 0 else None
        if hit:
            assert labels == "spindle body vs fixture 'wall'", (gap, labels)
        else:
            assert labels is None, (gap, labels)


def _tool_only_scene(job, T_table_top_world, clearance):
    """The tool's coaxial solids and the cutter against the table alone."""
    base = collision_scene(job, clearance)
    coax = [b for b, c in zip(base.bodies, base.coaxial, strict=True) if c]
    table = StaticObject("Table", T_table_top_world, np.array([2000.0, 2000.0, 500.0]))
    T = invert_pose(job.cell.T_world_base) @ T_table_top_world
    T[2, 3] -= 250.0
    obst = (Obstacle(box_solid(table.name, table.size_mm, T), "table 'Table'", "table"),)
    return CollisionScene(job.cell.robot, tuple(coax), obst, clearance, "cutter",
                          job.cell.end_effector.T_flange_tcp)  # fmt: skip


def test_the_table_is_hit_when_the_tool_tilts_too_far(clamped):
    """A cut 30 mm above the table: the tool tilted by θ from the vertical meets the table
    where the lowest rim of one of its grown solids of revolution goes below the table top
    (h + a₀ cos θ − R sin θ < 0, a₀ the solid's lower end up the axis, R its grown radius)."""
    clearance, h = 5.0, 30.0
    job = clamped
    T_top = np.eye(4)
    T_top[:3, 3] = job.cell.T_world_base[:3, 3] + [1800.0, 0.0, 700.0]
    scene = _tool_only_scene(job, T_top, clearance)
    T_tcp_flange = invert_pose(job.cell.end_effector.T_flange_tcp)
    tcp = invert_pose(job.cell.T_world_base) @ T_top
    tcp[2, 3] += h
    # analytic threshold from the solids in the TCP frame
    thresholds = []
    for b in scene.grown:
        T_tcp_b = T_tcp_flange @ b.T_parent_solid
        a0 = -T_tcp_b[2, 3] - b.dims_mm[1] / 2.0  # lower end, measured up the axis (-z_tcp)
        R = b.dims_mm[0]
        th = np.radians(np.arange(0.0, 90.0, 0.01))
        low = h + a0 * np.cos(th) - R * np.sin(th)
        thresholds.append(np.degrees(th[np.argmax(low < 0)]) if np.any(low < 0) else 90.0)
    theta_star = min(thresholds)
    assert 10.0 < theta_star < 80.0
    for theta in np.arange(0.0, 89.0, 1.0):
        if abs(theta - theta_star) < 0.5:
            continue
        T = tcp.copy()
        T[:3, :3] = rot_axis([0.0, 1.0, 0.0], np.radians(180.0 + theta))  # tool z down, tilted
        hit = first_hits(scene, np.zeros((1, 6)), (T @ T_tcp_flange)[None])[0] >= 0
        assert hit == (theta > theta_star), (theta, theta_star)


def test_coarse_to_fine_layer_equals_testing_every_state(clamped):
    """The layer's coarse-to-fine verdicts against the exact test of every state."""
    cm = build_costmap(clamped, grid=GridSpec(dk=2.0, dalpha_step_deg=2.0))
    scene = collision_scene(clamped)
    assert np.any(cm.collision_pair >= 0) and np.any(cm.valid)
    space = RmpSpace.from_job(clamped)
    T = space.grid_transform(cm.k, cm.dalpha_deg)
    T_flange = T @ invert_pose(clamped.cell.end_effector.T_flange_tcp)
    q, ok = ik_for_status(clamped.cell.robot, T_flange, cm.status)
    check = np.asarray(cm.layers["joint_limits"], bool)
    brute = np.full(check.shape, -1)
    brute[check] = first_hits(scene, q[check], T_flange[check])
    layer = collision_layer(scene, np.nan_to_num(q), T_flange, check)
    assert np.array_equal(layer.pair >= 0, brute >= 0)
    assert layer.tested < 0.5 * check.sum()  # the refinement tests far fewer states


def test_a_larger_clearance_takes_out_more_states(clamped):
    grid = GridSpec(dk=4.0, dalpha_step_deg=4.0)
    hits = [
        build_costmap(clamped, grid=replace(grid, clearance_mm=c)).collision_pair >= 0
        for c in (0.0, 5.0, 40.0)
    ]
    assert np.all(hits[1] >= hits[0]) and np.all(hits[2] >= hits[1])
    assert hits[2].sum() > hits[1].sum() > hits[0].sum()
    off = build_costmap(clamped, grid=replace(grid, collisions=False))
    assert off.collision_pair is None and "collision" not in off.layers


def _in_world(scene, node):
    """The geometry of a scene node in the glTF world (m, y up)."""
    T, geom = scene.graph[node]
    return scene.geometry[geom].copy().apply_transform(T)


def test_clamped_plate_plans_around_the_clamp_and_verifies(tmp_path):
    out = tmp_path / "out"
    res = run_rmp("plan", CLAMPED, "--out", out, "--quiet")
    assert res.returncode == 0, res.stderr
    scene = trimesh.load(out / "scene.glb")
    nodes = set(scene.graph.nodes)
    for name in ("table", "fixture:clamp_1", "workpiece", "path"):
        assert name in nodes
    for pose in ("start", "middle", "end", "closest"):
        assert {f"robot@{pose}/spindle body", f"robot@{pose}/forearm (link 4)"} <= nodes
    # the cutter at the start pose holds the path's first point (within its radius)
    first = _in_world(scene, "path").vertices[0]
    cutter = _in_world(scene, "robot@start/cutter")
    assert np.min(np.linalg.norm(cutter.vertices - first, axis=1)) < 0.0045  # m: r 4 mm + facets
    # the clamp in the scene is where the job puts it, 82 mm beside the path's side D-A
    clamp = _in_world(scene, "fixture:clamp_1").bounds
    path = _in_world(scene, "path").vertices
    assert np.isclose(path[:, 0].min() - clamp[1, 0], 0.082, atol=1e-6)
    res = run_rmp("verify", out / "clamped_plate.src", "--job", CLAMPED, "--json")
    assert res.returncode == 0, res.stdout + res.stderr
    report = json.loads(res.stdout)
    check = next(c for c in report["checks"] if c["name"] == "collisions")
    assert check["ok"] and "fixture 'clamp_1'" in check["text"]


def test_the_plan_avoids_states_it_would_use_without_the_layer(clamped):
    from rmp import planning

    grid = GridSpec(dk=2.0, dalpha_step_deg=2.0)
    with_layer = build_costmap(clamped, grid=grid)
    without = build_costmap(clamped, grid=replace(grid, collisions=False))
    rows = np.arange(with_layer.n_k)
    free = planning.plan(without, planner="grid")
    assert np.any(with_layer.collision_pair[rows, free.j] >= 0)  # it would drive into the clamp
    safe = planning.plan(with_layer, planner="grid")
    assert safe.valid and np.all(with_layer.collision_pair[rows, safe.j] < 0)


def test_the_clamp_moved_onto_the_path_is_infeasible_naming_the_pair(tmp_path):
    job = _clamp_at(tmp_path, 50.0, 30.0)
    res = run_rmp("plan", job, "--out", tmp_path / "out", "--cells", CELLS, "--quiet")
    assert res.returncode == 3, res.stderr
    assert "spindle body vs fixture 'clamp_1'" in res.stderr
    assert re.search(r"k \d+-\d+", res.stderr)
    assert not (tmp_path / "out").exists()


def test_verify_finds_a_program_that_drives_into_a_fixture(tmp_path):
    out = tmp_path / "out"
    assert run_rmp("plan", CLAMPED, "--out", out, "--quiet", "--no-plots").returncode == 0
    moved = tmp_path / "moved"
    moved.mkdir()
    job = _clamp_at(moved, 50.0, 30.0)
    res = run_rmp("verify", out / "clamped_plate.src", "--job", job, "--cells", CELLS, "--json")
    assert res.returncode != 0
    check = next(c for c in json.loads(res.stdout)["checks"] if c["name"] == "collisions")
    assert not check["ok"] and "vs fixture 'clamp_1'" in check["text"]


def test_the_move_from_home_is_checked(clamped):
    """A fixture in the air where the tool passes at HOME: no map state meets it, the PTP
    from home does."""
    from rmp.motion import build_motion
    from rmp.settings import PlanOptions, resolve_settings

    grid = GridSpec(dk=2.0, dalpha_step_deg=2.0)
    cell = clamped.cell
    T_home = cell.T_world_base @ forward_kinematics(cell.robot, cell.home_rad)
    top = np.eye(4)
    top[:3, 3] = T_home[:3, 3] + [0.0, 0.0, 60.0]
    job = _with_box(clamped, "crane hook", top, [120.0, 120.0, 120.0])
    space = RmpSpace.from_job(job)
    cm = build_costmap(job, space, grid)
    settings = resolve_settings(job, PlanOptions(planner="grid", dk=2.0, dalpha_step_deg=2.0))
    from rmp import planning

    plan = planning.plan(cm, planner="grid")
    motion = build_motion(job, space, cm, plan, settings)
    check_motion_collisions(clamped, motion)  # clear without the hook
    with pytest.raises(InfeasibleTaskError, match="fixture 'crane hook' in the PTP move from home"):
        check_motion_collisions(job, motion)
