"""The cost map's shortcuts give the bits of the direct route: the process force taken once per
row, flange frames multiplied out only where judged, LIN speeds in chunks, the pair layer in a
small integer type."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from conftest import JOBS, PAPER_JOB

from rmp.job import load_job
from rmp.job.scene import collision_scene
from rmp.process import force_in_base
from rmp.resource import rotations, timing
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap, feed_frames
from rmp.rmpspace.build import grid_forces
from rmp.rmpspace.collision import FlangeFrames, pair_dtype


def _bits(a) -> bytes:
    return np.ascontiguousarray(a).tobytes()


def _per_state_forces(job, space, k, T):
    return force_in_base(feed_frames(space, k[:, None], T), np.asarray(job.process.force_vector_N))


@pytest.fixture(scope="module")
def paper():
    job = load_job(PAPER_JOB)
    space = RmpSpace.from_job(job)
    k = np.linspace(0.0, space.k_max, 23)
    T = space.grid_transform(k, np.linspace(space.dalpha_min_deg, space.dalpha_max_deg, 37))
    return job, space, k, T


def test_forces_once_per_row_are_the_per_state_forces(paper):
    job, space, k, T = paper
    fast = grid_forces(job, space, k, T)
    assert fast.shape == T.shape[:-2] + (3,)
    assert fast.strides[1] == 0  # one force per row, broadcast over the columns
    assert _bits(fast) == _bits(_per_state_forces(job, space, k, T))


def test_forces_where_the_tool_axis_changes_along_a_row(paper):
    job, space, k, T = paper
    T = T.copy()
    T[4, 9, :3, :3] = T[4, 9, :3, :3] @ rotations.rot_axis(np.array([1.0, 0.0, 0.0]), 0.2)
    fast = grid_forces(job, space, k, T)
    assert _bits(fast) == _bits(_per_state_forces(job, space, k, T))
    assert not np.allclose(fast[4, 9], fast[4, 8])  # the turned tool axis turns the force


def test_flange_frames_are_the_bits_of_the_full_product():
    rng = np.random.default_rng(7)
    T = rng.normal(size=(9, 13, 4, 4))
    M = rng.normal(size=(4, 4))
    full = T @ M
    frames = FlangeFrames(T, M)
    mask = rng.random((9, 13)) < 0.3
    rows, cols = np.nonzero(mask)
    assert _bits(frames[mask]) == _bits(full[mask])
    assert _bits(frames[rows, cols]) == _bits(full[rows, cols])
    idx = np.flatnonzero(mask)
    assert _bits(frames.flat()[idx]) == _bits(full.reshape(-1, 4, 4)[idx])
    assert _bits(FlangeFrames(full)[mask]) == _bits(full[mask])


def test_lin_speeds_in_chunks_equal_one_pass(paper, monkeypatch):
    job, space, k, T = paper
    T0, T1 = T[:-1].reshape(-1, 4, 4), T[1:].reshape(-1, 4, 4)
    rng = np.random.default_rng(1)
    dq = rng.normal(scale=0.01, size=(len(T0), 6))
    dq[::17] = 0.0  # motions that turn no joint
    vel = rng.uniform(5.0, 50.0, len(T0))
    one = timing.lin_joint_speeds(T0, T1, dq, vel, 30.0, 40.0)
    monkeypatch.setattr(timing, "LIN_CHUNK", 50)
    chunked = timing.lin_joint_speeds(T0, T1, dq, vel, 30.0, 40.0)
    assert _bits(chunked) == _bits(one)
    assert np.isfinite(one).any() and (one > 0).any()


def test_the_pair_layer_type_holds_every_pair():
    job = load_job(JOBS / "clamped_plate" / "job.aml")
    grid = GridSpec(dk=5.0, dalpha_step_deg=5.0)
    cm = build_costmap(job, grid=grid)
    scene = collision_scene(job)
    pairs = np.asarray(cm.collision_pair)
    assert pairs.dtype == pair_dtype(scene) == np.int16
    assert (pairs >= 0).any() and pairs.max() < scene.allowed.size
    assert {cm.collision_label(p) for p in np.unique(pairs[pairs >= 0])}
    many = SimpleNamespace(allowed=np.zeros((400, 100), bool))
    assert pair_dtype(many) == np.int32 and pair_dtype(None) == np.int16


def test_collision_rows_judged_in_two_workers_are_the_same(monkeypatch):
    """The blocks judge their own rows in the worker processes (into the shared pair layer):
    the pair layer equals the one judged in one process."""
    from rmp.rmpspace import parallel

    job = load_job(JOBS / "clamped_plate" / "job.aml")
    grid = GridSpec(dk=1.0, dalpha_step_deg=1.0)
    monkeypatch.setattr(parallel, "PARALLEL_MIN_STATES", 0)
    maps = {}
    for threads in ("1", "2"):
        monkeypatch.setenv(parallel.THREADS_ENV, threads)
        maps[threads] = build_costmap(job, grid=grid)
    one, two = maps["1"], maps["2"]
    assert one.n_k > 2 * (65536 // one.n_alpha)  # several blocks
    assert (np.asarray(one.collision_pair) >= 0).any()
    assert _bits(one.collision_pair) == _bits(two.collision_pair)
    assert _bits(one.valid) == _bits(two.valid)
