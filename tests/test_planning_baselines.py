"""The executable baseline: one tool orientation constant in the workpiece frame, the executable
one closest to δα = 0 at the start; checked against the shared evaluator on every candidate."""

import numpy as np
import pytest
from conftest import JOBS, SHIPPED_JOBS
from synthetic_maps import random_costmap, synthetic_costmap

from rmp.planning import CornerTurn, executable_baseline, path_metrics
from rmp.planning.baseline import constant_orientation_path
from rmp.planning.problem import prepare


def _constant_path(cm, phi):
    """δα = φ - S_m on edge m, zero turns: built here from the map's shifts alone."""
    shifts = np.concatenate([[0.0], np.cumsum(cm.corner_shift_deg)])
    segment = np.searchsorted(cm.junction_rows, np.arange(cm.n_k), side="left")
    a0 = float(cm.dalpha_deg[0])
    a = a0 + np.mod(phi - shifts[segment] - a0 + 1e-9, 360.0) - 1e-9
    turns = [
        CornerTurn(n, int(r), float(a[r]), float(a[r]), float(a[r + 1]), 0.0)
        for n, r in enumerate(cm.junction_rows)
    ]
    return a, turns


def _brute_force(cm):
    """The executable φ of least |φ| (then the lower), by the evaluator on every start column."""
    for j in np.lexsort((np.arange(cm.n_alpha), np.abs(cm.dalpha_deg))):
        a, turns = _constant_path(cm, float(cm.dalpha_deg[j]))
        if path_metrics(cm, a, turns).valid:
            return float(cm.dalpha_deg[j])
    return None


@pytest.mark.parametrize("shift", [95.0, 92.5])  # on the 5° grid, half a column off it
@pytest.mark.parametrize("seed", range(6))
def test_constant_orientation_is_the_executable_one_closest_to_zero(seed, shift):
    cm = synthetic_costmap(n_edges=4, rows_per_edge=20, n_alpha=73, shift_deg=shift, seed=seed)
    cm.valid[:, np.abs(cm.dalpha_deg) < 15 * (seed % 3)] = False  # push φ away from 0
    expected = _brute_force(cm)
    found = constant_orientation_path(cm)
    assert (found is None) == (expected is None)
    if found is not None:
        assert found[0] == expected
        p = executable_baseline(cm)
        assert p.valid and p.extra["dalpha_start_deg"] == expected
        np.testing.assert_allclose(p.rotation_deg, 0.0, atol=1e-9)  # no rotation at all
        assert all(turn.swept_deg == 0.0 for turn in p.corners)


@pytest.mark.parametrize("seed", range(20))
def test_constant_orientation_on_random_maps_agrees_with_the_evaluator(seed):
    cm = random_costmap(seed, edges=(0, 0, 1, 1, 2, 2), n_a=12, p_invalid=0.15)
    found = constant_orientation_path(cm)
    expected = _brute_force(cm)
    assert (None if found is None else found[0]) == expected
    assert (executable_baseline(cm) is None) == (expected is None)


def test_no_constant_orientation_when_the_edges_need_different_angles(two_edge_map):
    cm = two_edge_map(0, n_blobs=0)  # δα ∈ [-30, 30] on both edges and a 90° corner
    assert constant_orientation_path(cm) is None and executable_baseline(cm) is None


@pytest.mark.parametrize("job", SHIPPED_JOBS)
def test_the_executable_baseline_is_valid_on_every_shipped_job(job):
    from rmp.job import load_job
    from rmp.rmpspace import build_costmap

    the_job = load_job(JOBS / job / "job.aml")
    cm = build_costmap(the_job)
    p = executable_baseline(cm)
    assert p is not None and p.valid, job
    if cm.turn_deg_per_k is None:
        assert path_metrics(cm, *_constant_path(cm, p.extra["dalpha_start_deg"])).valid
    else:  # arcs: the frame turns along the path; the tool's angle in the workpiece is constant
        R = the_job.product.frames(cm.k)[:, :3, :3]
        e1, z = R[0, :, 0], R[0, :, 2]
        x = R[:, :, 0]
        frame = np.degrees(np.arctan2(x @ np.cross(z, e1), x @ e1))
        tool = np.mod(p.dalpha_deg + frame - p.extra["dalpha_start_deg"] + 180.0, 360.0) - 180.0
        np.testing.assert_allclose(tool, 0.0, atol=1e-6)
    rows = prepare(cm).valid[np.arange(cm.n_k), np.clip(p.j, 0, None)]
    assert np.all(rows[p.j >= 0])
