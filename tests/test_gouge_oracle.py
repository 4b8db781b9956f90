"""The gouge check (groups of poses that cannot gouge left out first, the surface culled with
numpy) against the chunk-by-chunk oracle (``tests/oracles/gouge.py``): the same first gouge
(move, fraction, part, depth, surface point), hence the same message, or none in both.

On the nominal motion of every shipped job and the planned motion of the slot (no gouge), on
the constructed gouges of ``test_gouge.py`` (the cutter driven into a wall, a slot deeper than
a_p, flutes shorter than a_p, a wide shank in a deep pocket), on those motions split into five
times as many points, on single poses against a block and on a tool buried in it.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import JOBS, SHIPPED_JOBS
from oracles import gouge as oracle
from test_gouge import (
    BLOCK,
    CLIMB,
    SLOT,
    Y_OFFSET,
    Z_OFFSET,
    _cutter_edit,
    _deep_pocket_job,
    _make_job,
    _pose,
    _refined,
    _solid,
)

from rmp.job import load_job
from rmp.motion import MotionKind
from rmp.motion import gouge as G
from rmp.rmpspace import RmpSpace


def _same(got, want):
    assert (got is None) == (want is None), (got, want)
    if want is None:
        return
    assert (got.seg, got.t, got.part) == (want.seg, want.t, want.part)
    np.testing.assert_array_equal(got.depth_mm, want.depth_mm)
    np.testing.assert_array_equal(got.point_mm, want.point_mm)


def _check(job, T_base_tcp, kind, R_base_feed):
    """Fast and oracle on one motion of ``job``; the fast gouge."""
    T_part_base = np.linalg.inv(job.T_base_part)
    T = T_part_base @ np.asarray(T_base_tcp, float)
    R = T_part_base[:3, :3] @ np.asarray(R_base_feed, float)
    solid, strip = G.ToolSolid.of_job(job), G.Strip.of_job(job)
    sw = G.sweep(T, kind, R, solid)
    got = G.find_gouge(job.mesh, sw, solid, strip)
    _same(got, oracle.find_gouge(job.mesh, sw, solid, strip))
    return got


def _nominal(job, times: int = 1):
    T, kind, edge, k, R = G.nominal_motion(job, RmpSpace.from_job(job))
    if times > 1:
        T, kind, edge, k, R = _refined(T, kind, edge, k, R, times)
    return _check(job, T, kind, R)


@pytest.mark.parametrize("name", SHIPPED_JOBS)
def test_shipped_nominal_motions_agree(name):
    assert _nominal(load_job(JOBS / name / "job.aml")) is None


def test_planned_slot_agrees():
    from test_collisions_motion_oracle import _planned

    job = load_job(JOBS / "paper_square" / "job.aml")
    m = _planned(job)
    assert _check(job, m.T_base_tcp, m.kind, m.R_base_feed) is None


def _gouge_jobs(tmp_path):
    z = Z_OFFSET.replace('min="0" max="0" value="0"', 'value="0.5"')
    return {
        "wall": _make_job(
            tmp_path / "wall",
            "hex_boss",
            [("job/process.xml", Y_OFFSET, Y_OFFSET.replace("-4", "-3"))],
        ),
        "deep slot": _make_job(
            tmp_path / "deep", "paper_square", [("job/process.xml", Z_OFFSET, z)]
        ),
        "short flutes": _make_job(tmp_path / "short", "paper_square", [_cutter_edit(Length=0.6)]),
        "wide shank": _deep_pocket_job(tmp_path / "shank", Length=10, ShankDiameter=10),
        "slim shank": _deep_pocket_job(tmp_path / "slim", Length=10),
    }


@pytest.mark.parametrize("times", [1, 5])
def test_constructed_gouges_agree(tmp_path, times):
    for d in ("wall", "deep", "short", "shank", "slim"):
        (tmp_path / d).mkdir()
    parts = {}
    for name, path in _gouge_jobs(tmp_path).items():
        g = _nominal(load_job(path), times)
        parts[name] = None if g is None else g.part
    assert parts == {
        "wall": "cutter",
        "deep slot": "cutter",
        "short flutes": "shank",
        "wide shank": "shank",
        "slim shank": None,
    }


@pytest.mark.parametrize(
    "tip, cutting, strip",
    [
        ((0, -3.0, -5), True, CLIMB),
        ((0, -4.0, -5), True, CLIMB),
        ((0, -3.7, -5), True, CLIMB),
        ((0, -3.0, -12), True, CLIMB),
        ((0, -6.0, -12), True, CLIMB),
        ((0, 20.0, -0.6), True, SLOT),
        ((0, 20.0, -1.7), True, SLOT),
        ((0, -3.0, -5), False, CLIMB),
        ((10, 2.0, -3), True, G.Strip(5.0, -4.0, 4.0)),
    ],
)
def test_single_poses_against_a_block_agree(tip, cutting, strip):
    solid = _solid()
    T, R = _pose(np.asarray(tip, float))
    kind = [MotionKind.path.value] * 2 if cutting else [MotionKind.approach.value] * 2
    sw = G.sweep(np.stack([T, T]), np.array(kind), np.stack([R, R]), solid)
    _same(G.find_gouge(BLOCK, sw, solid, strip), oracle.find_gouge(BLOCK, sw, solid, strip))


def test_a_cut_across_the_block_agrees():
    """A straight climb cut along the block's wall sinking from clear to 1 mm beyond the strip
    (the gouge starts part way: the first gouging pose is found, not just a gouge)."""
    solid = _solid()
    xs = np.linspace(-15.0, 15.0, 31)
    poses = [_pose(np.array([x, -4.0 + (x + 15.0) / 30.0, -5.0])) for x in xs]
    T, R = np.stack([p[0] for p in poses]), np.stack([p[1] for p in poses])
    sw = G.sweep(T, np.array([MotionKind.path.value] * len(xs)), R, solid)
    g = G.find_gouge(BLOCK, sw, solid, CLIMB)
    _same(g, oracle.find_gouge(BLOCK, sw, solid, CLIMB))
    assert g is not None and g.part == "cutter" and 0 < g.seg < len(xs) - 2


def test_buried_tool_agrees():
    T, R = _pose(np.array([0.0, 20.0, -25.0]))
    solid = G.ToolSolid(2.0, 2.0, 2.0, 2.0)
    sw = G.sweep(np.stack([T, T]), np.array(["approach"] * 2), np.stack([R, R]), solid)
    strip = G.Strip(1.0, -2.0, 2.0)
    g = G.find_gouge(BLOCK, sw, solid, strip)
    assert g is not None and np.isnan(g.depth_mm)
    _same(g, oracle.find_gouge(BLOCK, sw, solid, strip))


def _tilted(tip, tilt_deg, feed_deg):
    """A TCP frame at ``tip`` whose axis leans ``tilt_deg`` from −z, and its feed frame (feed
    at ``feed_deg`` about z, made orthogonal to the axis)."""
    t, f = np.radians(tilt_deg), np.radians(feed_deg)
    z = np.array([np.sin(t), 0.0, -np.cos(t)])
    x = np.array([np.cos(f), np.sin(f), 0.0])
    x -= (x @ z) * z
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, tip
    return T, R


@pytest.mark.parametrize("seed", range(12))
def test_random_tilting_cuts_near_the_wall_agree(seed):
    """Random straight cuts past the block's wall and top face, the axis tilting and the feed
    turning along the way, as cuts, rapids or a plunge: the same first gouge or none."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 30))
    a, b = rng.uniform([-15, -8, -6], [15, 1, 1], (2, 3))
    tips = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    tilt = np.linspace(*rng.uniform(0.0, 20.0, 2), n)
    feed = np.linspace(*rng.uniform(-180.0, 180.0, 2), n)
    frames = [_tilted(p, t, f) for p, t, f in zip(tips, tilt, feed, strict=True)]
    T, R = np.stack([f[0] for f in frames]), np.stack([f[1] for f in frames])
    kinds = rng.choice(
        [MotionKind.path.value, MotionKind.approach.value, MotionKind.plunge.value], n
    )
    strip = G.Strip(float(rng.uniform(0.5, 5.0)), -4.0, float(rng.choice([4.0, -3.5])))
    solid = _solid(shank_r=float(rng.choice([3.0, 5.0])))
    sw = G.sweep(T, kinds, R, solid)
    _same(G.find_gouge(BLOCK, sw, solid, strip), oracle.find_gouge(BLOCK, sw, solid, strip))
