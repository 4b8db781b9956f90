"""The RMP space (k, δα) and its cost map, each checked against an independent route.

A cost-map cell is the state-cost chain of section 5.2 (``evaluate_tcp_poses``) evaluated at the
commanded frame f(k, δα) of Eq. 7 (``RmpSpace.transform``); the grid axes follow the grid steps;
the arm configuration the map picks is the one with the most valid states.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import JOBS, PAPER_JOB

from rmp.errors import InfeasibleTaskError, InputError
from rmp.job import load_job
from rmp.product import build_product_model
from rmp.resource import evaluate_tcp_poses, matrix_from_abc
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap, choose_status, grid_axes

COARSE = GridSpec(dk=10.0, dalpha_step_deg=10.0, wrist_margin_deg=5.0)


@pytest.fixture(scope="module")
def paper():
    job = load_job(PAPER_JOB)
    space = RmpSpace.from_job(job)
    return job, space, build_costmap(job, space, COARSE)


def state_cost(job, space, k, T, status):
    """The state-cost chain at frames ``T (N, 4, 4)`` of path parameters ``k (N,)``; the process
    force acts in the product frame ``T_W^p(k)`` (x along the feed, z the tool axis: the feed
    frame wherever the commanded tool axis is the product's z, as on paper_square)."""
    cell = job.cell
    R_path = space.product.frames(np.asarray(k, float))[:, :3, :3]
    np.testing.assert_allclose(T[:, :3, 2], R_path[:, :, 2], atol=1e-12)
    force_base = R_path @ np.asarray(job.process.force_vector_N, float)
    return evaluate_tcp_poses(
        cell.robot, cell.end_effector, T, force_base, cell.gravity_base_mm_s2, status
    )


def test_a_map_cell_is_the_state_cost_chain_at_the_eq7_frame(paper):
    job, space, cm = paper
    rng = np.random.default_rng(3)
    i = rng.integers(0, cm.n_k, 60)
    j = rng.integers(0, cm.n_alpha, 60)
    T = space.transform(cm.k[i], cm.dalpha_deg[j])
    ev = state_cost(job, space, cm.k[i], T, cm.status)
    ok = np.asarray(ev.ok, bool)
    assert ok.any()
    np.testing.assert_allclose(cm.cost_mm[i, j][ok], ev.cost_mm[ok], rtol=1e-12)
    np.testing.assert_allclose(cm.dx_mm[i, j][ok], ev.dx_mm[ok], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(cm.dx_mm[i, j][ok], axis=1), ev.cost_mm[ok])
    assert np.isnan(cm.cost_mm[i, j][~ok]).all()
    wrist = np.abs(ev.q[:, 4]) >= np.deg2rad(COARSE.wrist_margin_deg)
    np.testing.assert_array_equal(cm.layers["reachable"][i, j], ok)
    np.testing.assert_array_equal(cm.layers["joint_limits"][i, j], ok & ev.within_limits)
    np.testing.assert_array_equal(cm.layers["wrist"][i, j], ok & wrist)
    np.testing.assert_array_equal(cm.valid[i, j], ok & ev.within_limits & wrist)


def test_corner_turn_cells_are_the_chain_at_the_ending_edges_frame(paper):
    job, space, cm = paper
    assert len(cm.junction_rows) == job.product.n_edges - 1
    np.testing.assert_allclose(np.diff(cm.corner_alpha_deg), cm.dalpha_step_deg)
    assert cm.corner_alpha_deg[0] == -180.0 and len(cm.corner_alpha_deg) == 36
    for jj, row in enumerate(cm.junction_rows):
        assert cm.edge[row] != cm.edge[row + 1]
        T = space.transform(np.full(36, cm.k[row]), cm.corner_alpha_deg)
        ev = state_cost(job, space, np.full(36, cm.k[row]), T, cm.status)
        ok = np.asarray(ev.ok, bool)
        np.testing.assert_allclose(cm.corner_cost_mm[jj][ok], ev.cost_mm[ok], rtol=1e-12)
        wrist = np.abs(ev.q[:, 4]) >= np.deg2rad(COARSE.wrist_margin_deg)
        np.testing.assert_array_equal(cm.corner_valid[jj], ok & ev.within_limits & wrist)


def test_corner_shift_maps_the_next_edges_rotation_into_the_ending_edges_frame(paper):
    # CostMap: rotation b in the next edge's frame is b + ψ in the frame of the ending edge
    _, space, cm = paper
    b = np.array([-170.0, -30.0, 0.0, 45.0, 120.0])
    for jj, row in enumerate(cm.junction_rows):
        R_next = space.transform(np.full(b.shape, cm.k[row + 1]), b)[:, :3, :3]
        R_end = space.transform(np.full(b.shape, cm.k[row]), b + cm.corner_shift_deg[jj])
        np.testing.assert_allclose(R_end[:, :3, :3], R_next, atol=1e-9)


def test_eq7_turns_the_frame_about_its_own_tool_axis(paper):
    _, space, cm = paper
    k = np.linspace(0.0, space.k_max, 9)
    a, b = 25.0, -70.0
    R_a = space.transform(k, np.full(k.shape, a))[:, :3, :3]
    R_b = space.transform(k, np.full(k.shape, b))[:, :3, :3]
    Rz = matrix_from_abc(np.array([b - a, 0.0, 0.0]))  # KUKA A = rotation about z
    np.testing.assert_allclose(
        np.swapaxes(R_a, 1, 2) @ R_b, np.broadcast_to(Rz, R_a.shape), atol=1e-12
    )
    np.testing.assert_allclose(space.grid_transform(k, [a, b])[:, 1], space.transform(k, b))


def test_grid_axes_span_the_bounds_in_the_grid_steps(paper):
    _, space, _ = paper
    k, da = grid_axes(space, GridSpec(dk=4.0, dalpha_step_deg=7.5))
    assert (k[0], k[-1]) == (0.0, space.k_max) and len(k) == space.k_max / 4.0 + 1
    np.testing.assert_allclose(np.diff(k), 4.0)
    assert (da[0], da[-1]) == (space.dalpha_min_deg, space.dalpha_max_deg)
    np.testing.assert_allclose(np.diff(da), 7.5)


@pytest.mark.parametrize(
    ("grid", "words"),
    [
        (GridSpec(dk=0.0), "dk must be positive"),
        (GridSpec(dalpha_step_deg=-1.0), "dalpha must be positive"),
        (GridSpec(dk=3.0), "must divide l"),
        (GridSpec(dalpha_step_deg=7.0), "must divide the rotation range"),
        (GridSpec(dk=0.01, dalpha_step_deg=0.25), "exceeds the limit"),
        (GridSpec(dalpha_step_deg=0.125), "tool rotations exceeds the limit"),
    ],
)
def test_bad_grid_steps_are_bad_input_naming_the_job(paper, grid, words):
    job, space, _ = paper
    with pytest.raises(InputError, match=words) as info:
        grid_axes(space, grid, job.path)
    assert str(info.value.path) == str(job.path)


def test_the_chosen_status_has_the_most_valid_states(paper):
    # on the coarse grid, the sampling sub-grid of choose_status is the whole map
    job, space, cm = paper
    counts = [int(build_costmap(job, space, COARSE, status=s).valid.sum()) for s in range(8)]
    assert cm.status == int(np.argmax(counts)) and counts[cm.status] > 0
    k, da = grid_axes(space, COARSE)
    assert choose_status(job, space, k, da, COARSE, named=5) == 5
    assert build_costmap(job, space, COARSE, status=5).status == 5


def test_a_workpiece_out_of_reach_is_an_infeasible_task():
    job = load_job(JOBS / "paper_square" / "job.aml")
    far = np.array(job.T_base_part)
    far[:3, 3] += [20_000.0, 0.0, 0.0]
    product = build_product_model(job.selected, far, job.settings["l"])
    space = RmpSpace.from_job(dataclasses.replace(job, product=product))
    k, da = grid_axes(space, COARSE)
    with pytest.raises(InfeasibleTaskError, match="no arm configuration"):
        choose_status(job, space, k, da, COARSE)
