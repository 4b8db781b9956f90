"""The least body-obstacle distance of a state (scene.glb's pose of least clearance): measured
nearest bound first, with the pairs that cannot be the least left out, it is the number of
measuring every pair; and the bounding-sphere gaps are lower bounds of FCL's distances."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import JOBS, KIND_JOBS

from rmp.job import load_job
from rmp.job.scene import collision_scene
from rmp.resource.collision import clearance_bounds, clearances, parent_frames


def _every_pair(scene, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The oracle: FCL's distance of every tested pair, (N, B, M) (+inf where not tested),
    and its least per state clamped at 0 (N,)."""
    import fcl

    from rmp.resource.collision import _fcl_object

    parents = parent_frames(scene.robot, q)
    d = np.full((len(q), len(scene.bodies), len(scene.obstacles)), np.inf)
    obst = [_fcl_object(o.solid, o.solid.T_parent_solid) for o in scene.obstacles]
    for b, body in enumerate(scene.bodies):
        for n in range(len(q)):
            T = parents[n, body.link] @ body.T_parent_solid
            obj = _fcl_object(body, T)
            for m in np.flatnonzero(scene.allowed[b]):
                d[n, b, m] = fcl.distance(obj, obst[m], fcl.DistanceRequest(), fcl.DistanceResult())
    return d, np.maximum(d.min(axis=(1, 2)), 0.0)


def _states(job, n: int, seed: int) -> np.ndarray:
    """Joint values (n, 6) within the robot's limits, half of them near the job's home."""
    rng = np.random.default_rng(seed)
    lo, hi = (np.asarray(v, float) for v in (job.cell.robot.q_min, job.cell.robot.q_max))
    q = lo + (hi - lo) * rng.random((n, 6))
    home = np.asarray(job.cell.home_rad, float)
    q[: n // 2] = home + rng.normal(0.0, 0.3, (n // 2, 6))
    return np.clip(q, lo, hi)


@pytest.mark.parametrize("name", KIND_JOBS)
def test_least_distance_is_that_of_every_pair(name):
    job = load_job(JOBS / name / "job.aml")
    scene = collision_scene(job, 5.0)
    q = _states(job, 24, seed=len(name))
    d, least = _every_pair(scene, q)
    assert np.array_equal(clearances(scene, q), least)
    bound = clearance_bounds(scene, parent_frames(scene.robot, q))
    tested = np.isfinite(d)
    assert np.array_equal(np.isfinite(bound), tested)
    assert np.all(bound[tested] <= d[tested] + 1e-9)  # lower bounds of every distance


def test_no_obstacles_means_no_clearance_limit():
    job = load_job(JOBS / "paper_square" / "job.aml")
    scene = collision_scene(job, 5.0)
    empty = type(scene)(scene.robot, scene.bodies, (), scene.clearance_mm)
    assert np.all(np.isinf(clearances(empty, _states(job, 3, seed=1))))
