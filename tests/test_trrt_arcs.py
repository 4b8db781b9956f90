"""The T-RRT on paths whose frame turns along arcs (``CostMap.turn_deg_per_k``).

The planner coordinate follows the frame's turn (``trrt_map.along_turn_deg``), so a valid band
that turns with the frame is level and crosses the ±180° seam of δα as a periodic coordinate;
states from which no rate-limited path reaches the goal are invalid to the tree. Oracles: the
exact grid optimum (an independent DP) is a path the T-RRT's motion model must accept, and the
shipped arc jobs plan with the T-RRT itself (no grid fallback) close to that optimum.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from conftest import JOBS, run_rmp
from synthetic_maps import costmap_from_arrays, edges_of_rows

from rmp.planning import plan
from rmp.planning.angles import wrap_deg
from rmp.planning.problem import prepare, start_goal
from rmp.planning.trrt_map import MapModel, along_turn_deg, frame_offsets, leads_to_goal

ARC_JOBS = ["hex_boss", "pocket_wall", "tessellated_arcs"]
#: The gap to the grid optimum the default T-RRT plan of an arc job stays within.
GAP_BOUND = 0.10


def turning_map():
    """Two edges of 150 rows; the frame turns -1°/k along both (300° in all), the valid band
    (120° wide) turns with it: centred on the ±180° seam of δα at the corner, so a path must
    wrap there (its part above the seam in the second edge is a dead end)."""
    n_k, l = 301, 150.0
    k = np.arange(n_k, dtype=float)
    alpha = np.linspace(-180.0, 180.0, 181)  # both ends: a full circle (as the shipped maps)
    turn = np.full(n_k, -1.0)
    turn[0] = 0.0
    band = 30.0 + np.concatenate([[0.0], np.cumsum(-turn[1:])])  # the band's centre (δα)
    off = wrap_deg(alpha[None, :] - band[:, None])
    valid = np.abs(off) <= 60.0
    cost = 1.0 + 1e-3 * off**2 + 0.05 * np.sin(k / 17.0)[:, None]
    cm = costmap_from_arrays(cost, valid, k, alpha, edges_of_rows(k, l), 0.5, [0.0])
    return dataclasses.replace(cm, turn_deg_per_k=turn)


def test_the_grid_optimum_is_a_path_of_the_motion_model():
    cm = turning_map()
    problem = prepare(cm, 2.0)
    start, goal = start_goal(cm)
    best = plan(cm, planner="grid", rate_deg_per_mm=2.0)
    offsets = frame_offsets(problem, "aligned")
    model = MapModel(problem, offsets, goal)
    assert model.turning and model.wrap
    usable = leads_to_goal(problem, goal)
    rows = np.arange(cm.n_k)
    assert usable[rows, best.j].all()  # the optimum never passes a dead end
    t = best.dalpha_deg + offsets[problem.segment] + along_turn_deg(problem)
    k = np.asarray(cm.k, dtype=float)
    for i in range(cm.n_k - 1):
        if problem.junction_at[i] >= 0:  # across the corner: from the row before it
            assert model.motion_ok(k[i - 1], t[i - 1], k[i + 1], t[i + 1])
        else:
            assert model.motion_ok(k[i], t[i], k[i + 1], t[i + 1]), i
    # the band crosses the seam: δα of the optimum jumps by about 360° at the corner only
    assert np.abs(np.diff(best.dalpha_deg)).max() > 180.0


def test_dead_ends_are_states_no_path_leaves_for_the_goal():
    cm = turning_map()
    problem = prepare(cm, 2.0)
    _, goal = start_goal(cm)
    usable = leads_to_goal(problem, goal)
    assert (usable <= problem.valid).all()
    # the band in the second edge is cut by the seam: its part above it is a dead end
    assert (problem.valid & ~usable).sum() > 0
    # every usable state has a usable successor within the rate limit (or is in the last row)
    step = cm.dalpha_step_deg
    reach = np.ceil(problem.step_limit_deg / step - 1e-9).astype(int)
    for i in range(cm.n_k - 1):
        if problem.junction_at[i] >= 0:
            continue
        nxt = np.flatnonzero(usable[i + 1])
        for j in np.flatnonzero(usable[i]):
            assert np.any(np.abs(nxt - j) <= reach[i])


@pytest.mark.ompl
def test_the_tree_plans_a_turning_map_without_giving_up():
    cm = turning_map()
    grid = plan(cm, planner="grid", rate_deg_per_mm=2.0)
    got = plan(cm, planner="trrt", seed=3, time_limit_s=10.0, rate_deg_per_mm=2.0)
    assert got.valid
    assert got.extra["solved_trees"] == got.extra["trees"]
    assert got.value <= grid.value * (1 + GAP_BOUND)


@pytest.mark.ompl
@pytest.mark.parametrize("job", ARC_JOBS)
def test_arc_jobs_plan_with_the_trrt_close_to_the_optimum(job, tmp_path, cli):
    out = tmp_path / job
    res = run_rmp("plan", JOBS / job / "job.aml", "--out", out, "--quiet", "--no-plots")
    assert res.returncode == 0, res.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["planner"] == "trrt"
    assert summary["planner_fallback"] is None and summary["plan"]["fallback"] is None
    assert not [w for w in summary["warnings"] if "T-RRT" in w]
    assert summary["optimum"]["gap"] <= GAP_BOUND
    check = cli("verify", out / f"{job}.src", "--job", JOBS / job / "job.aml")
    assert check.returncode == 0, check.stdout + check.stderr
