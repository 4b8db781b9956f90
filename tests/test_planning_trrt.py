"""T-RRT (OMPL) on synthetic maps: feasible paths, never better than the grid optimum, seeded."""

import numpy as np
import pytest
from conftest import run_json
from synthetic_maps import narrow_band_map, synthetic_costmap

from rmp import _ompl

if not _ompl.AVAILABLE:
    pytest.skip(f"T-RRT not available: {_ompl.UNAVAILABLE_REASON}", allow_module_level=True)

from rmp.planning import find_blocking, gap, path_metrics, plan
from rmp.planning.grid import DPSpec, backtrack, run_dp
from rmp.planning.planner import snap_to_grid
from rmp.planning.problem import default_epsilon, prepare, start_goal
from rmp.planning.trrt import TRRTSearch, TRRTSettings
from rmp.planning.trrt_map import MapModel


def assert_feasible(cm, p):
    k = np.asarray(cm.k)
    assert np.all(np.diff(p.k) > 0) and np.array_equal(p.k, k)  # every row once, forward
    assert np.all(p.j >= 0)  # snapped to the grid
    assert cm.valid[np.arange(cm.n_k), p.j].all()
    limit = p.rate_deg_per_mm * np.diff(k) * cm.mm_per_k[1:]
    moves = np.diff(p.dalpha_deg)
    for turn in p.corners:  # at a junction the rate applies from the corner exit
        moves[turn.row] = p.dalpha_deg[turn.row + 1] - turn.exit_deg
    assert np.all(np.abs(moves) <= limit + 1e-9)
    m = path_metrics(cm, p.dalpha_deg, p.corners, p.epsilon, p.rate_deg_per_mm)
    assert m.valid and p.valid, m.violations


@pytest.mark.parametrize("objective", ["work", "mean", "max"])
def test_trrt_paths_are_feasible_and_not_better_than_the_grid(objective, two_edge_map):
    gaps = []
    for map_seed, seed in ((0, 1), (1, 2), (2, 3)):
        cm = two_edge_map(map_seed)
        grid = plan(cm, "grid", objective)
        p = plan(cm, "trrt", objective, seed=seed, time_limit_s=10.0)
        assert_feasible(cm, p)
        assert p.value >= grid.value - 1e-12
        assert p.extra["state_cost_calls"] > 0  # the Python stateCost override is used
        assert p.extra["motion_checks"] > 0  # and the Python motion validator
        gaps.append(gap(p.value, grid.value))
    print(f"{objective}: T-RRT gap to the grid optimum {np.round(gaps, 3).tolist()}")


@pytest.mark.parametrize(("width", "first"), [(1, 5), (1, 30), (3, 50)])
def test_a_narrow_valid_band_after_a_corner_plans_with_trrt(width, first):
    cm = narrow_band_map(0, width, first)
    assert find_blocking(cm) is None
    grid = plan(cm, "grid")
    p = plan(cm, "trrt", seed=3, time_limit_s=20.0)
    assert_feasible(cm, p)
    after = np.asarray(cm.k) > cm.k[cm.junction_rows[0]]
    assert np.all(np.isin(p.j[after], np.arange(first, first + width)))  # inside the band
    assert p.extra["solved_trees"] == p.extra["trees"]  # every tree found the band
    assert grid.value - 1e-12 <= p.value <= grid.value + 0.05 * abs(grid.value)


def test_the_connect_goal_joins_any_state_with_a_valid_motion_into_rmp_goal():
    cm = narrow_band_map(0, 1, 30)
    problem = prepare(cm, 2.0)
    start, goal = start_goal(cm)
    search = TRRTSearch(problem, "work", default_epsilon(cm), start, goal, TRRTSettings())
    search.problem_definition()
    region = search.goal_region
    g = search.goal_values[0]
    k_goal = float(cm.k[-1])
    near = search.state(k_goal - 10.0, g)
    assert region.distanceGoal(near()) == 0.0  # holding the band's δα into the goal
    assert region.joined(near()) is not None
    off = search.state(k_goal - 10.0, g + 5.0)  # outside the one-column band
    assert region.distanceGoal(off()) >= 1.0 and region.joined(off()) is None
    far = search.state(k_goal - 2 * search.reach, g)  # beyond one extension
    assert region.joined(far()) is None


def test_motion_validator_rules(two_edge_map):
    cm = two_edge_map(0)
    cm.valid[:] = True
    cm.corner_valid[:] = True
    model = MapModel(prepare(cm, 2.0))
    rate = 2.0 * float(cm.mm_per_k[1])  # deg per path unit
    assert not model.motion_ok(10.0, 0.0, 10.0, 0.0)  # no progress
    assert not model.motion_ok(10.0, 0.0, 8.0, 0.0)  # backwards
    assert model.motion_ok(10.0, 0.0, 15.0, 5 * rate - 1e-6)
    assert not model.motion_ok(10.0, 0.0, 15.0, 5 * rate + 1e-3)
    # across the junction at k = 100 the tool turns in place: any change of δα is allowed
    assert model.motion_ok(95.0, -20.0, 105.0, 25.0)
    cm.valid[40, 10] = False  # row 40 is k = 80 (2 path units per row), column 10 δα = -20
    model = MapModel(prepare(cm, 2.0))
    assert not model.motion_ok(75.0, -20.0, 85.0, -20.0)  # crosses the invalid grid point
    assert model.motion_ok(75.0, -10.0, 85.0, -10.0)
    assert not model.motion_ok(75.0, -16.0, 85.0, -21.0)  # a crossed cell touches it
    assert model.motion_ok(75.0, -16.0, 85.0, -19.5)  # passes beside it
    assert not model.state_valid(80.5, -19.5) and model.state_valid(80.5, -18.5)
    assert model.state_valid(80.0, -19.0) and not model.state_valid(80.0, -20.0)
    cm.corner_valid[0, :] = False
    model = MapModel(prepare(cm, 2.0))
    assert not model.motion_ok(95.0, -20.0, 105.0, 25.0)  # no valid turn either way
    assert model.motion_ok(85.0, 0.0, 95.0, 0.0)


def test_corner_validator_finds_the_valid_sense(two_edge_map):
    cm = two_edge_map(0)
    cm.valid[:] = True
    cm.corner_valid[:] = True
    theta = np.asarray(cm.corner_alpha_deg)
    cm.corner_valid[0, (theta > 5) & (theta < 60)] = False  # blocks the positive turn 0 -> 90
    model = MapModel(prepare(cm, 2.0))
    assert model.corner_ok(0, 0.0, 90.0)  # the negative sense, -270 deg, is clear
    cm.corner_valid[0, (theta < -100) & (theta > -120)] = False
    model = MapModel(prepare(cm, 2.0))
    assert not model.corner_ok(0, 0.0, 90.0)
    assert model.corner_ok(0, 0.0, 3.0)


def test_bilinear_cost_between_rows_and_columns(two_edge_map):
    cm = two_edge_map(1)
    model = MapModel(prepare(cm, 2.0))
    c = np.where(cm.valid, cm.cost_mm, 0.0)
    i, j = 20, 30
    expect = 0.75 * (0.6 * c[i, j] + 0.4 * c[i, j + 1]) + 0.25 * (
        0.6 * c[i + 1, j] + 0.4 * c[i + 1, j + 1]
    )
    kq = float(cm.k[i] + 0.25 * (cm.k[i + 1] - cm.k[i]))
    aq = float(cm.dalpha_deg[j] + 0.4)
    assert model.cost(kq, aq) == pytest.approx(expect, rel=1e-12)
    # just after the junction the lower row is the corner seen from edge 2: θ = δα + shift
    jr = int(cm.junction_rows[0])
    theta = (float(cm.dalpha_deg[j]) + cm.corner_shift_deg[0] + 180.0) % 360.0 - 180.0
    q = int(np.argmin(np.abs(cm.corner_alpha_deg - theta)))
    corner = np.where(cm.corner_valid, cm.corner_cost_mm, 0.0)[0, q]
    kq = float(cm.k[jr] + 0.5 * (cm.k[jr + 1] - cm.k[jr]))
    assert model.cost(kq, float(cm.dalpha_deg[j])) == pytest.approx(
        0.5 * corner + 0.5 * c[jr + 1, j], rel=1e-12
    )


RUN = """
import json, sys
from rmp.planning import plan
from rmp.planning.trrt import TRRTSettings
from synthetic_maps import two_edge_map
cm = two_edge_map(2)
settings = TRRTSettings(restart_after=int(sys.argv[2])) if len(sys.argv) > 2 else None
p = plan(cm, "trrt", "work", seed=int(sys.argv[1]), settings=settings)
print(json.dumps({"k": p.extra["vertices_k"].tolist(),
                  "a": p.extra["vertices_coordinate_deg"].tolist(),
                  "rows": p.dalpha_deg.tolist(), "attempts": p.extra["attempts"],
                  "trees": p.extra["tree_values"]}))
"""


def run_fresh(*args):
    return run_json(RUN, *args, timeout=120)


def test_a_seed_reproduces_its_path_in_a_fresh_process():
    a, b, c = run_fresh(11), run_fresh(11), run_fresh(12)
    assert a == b
    assert a["k"] != c["k"]  # another seed, another tree


def test_restarts_count_iterations_so_a_seed_still_reproduces():
    a, b = run_fresh(5, 15), run_fresh(5, 15)  # 15 iterations: most trees restart
    assert a["attempts"] > 8 and a == b


def test_corner_check_matches_sample_by_sample_sweeps():
    cm = synthetic_costmap(n_edges=2, seed=1)
    model = MapModel(prepare(cm, 2.0))
    theta = np.asarray(cm.corner_alpha_deg)
    cv = cm.corner_valid[0]
    rng = np.random.default_rng(0)

    def sweep_ok(a, t, d):
        n = int(round((d * (t - a)) % 360.0))
        idx = [
            int(np.argmin(np.abs((theta - (a + d * i) + 180.0) % 360.0 - 180.0)))
            for i in range(n + 1)
        ]
        return bool(cv[idx].all())

    for a, t in rng.integers(-180, 180, size=(400, 2)).astype(float):
        assert model.corner_ok(0, a, t) == (sweep_ok(a, t, 1) or sweep_ok(a, t, -1))
    assert model.corner_ok(0, -1e-15, -1e-15) == bool(cv[np.argmin(np.abs(theta))])


def test_trrt_keeps_the_best_of_its_trees(two_edge_map):
    cm = two_edge_map(1)
    p = plan(cm, "trrt", "mean", seed=4)
    values = p.extra["tree_values"]
    assert p.extra["trees"] == 8 and len(values) == p.extra["solved_trees"] == 8
    assert p.value == pytest.approx(min(values), rel=1e-12)
    assert values[p.extra["chosen_tree"]] == min(values)
    one = plan(cm, "trrt", "mean", seed=4, settings=TRRTSettings(trees=1))
    assert one.extra["trees"] == 1 and len(one.extra["tree_values"]) == 1


def test_snapping_returns_the_closest_feasible_grid_path(short_edge_map):
    """The nearest grid path (one column per run of rate window 0) when it is feasible, else
    the tracking DP: either way no feasible grid path is closer in Σ |j - t|."""
    cm = short_edge_map(6)
    problem = prepare(cm, 2.0)
    start, goal = start_goal(cm)
    eps = default_epsilon(cm)
    rng = np.random.default_rng(1)
    alpha = np.asarray(cm.dalpha_deg)
    best = plan(cm, "grid", "mean").dalpha_deg
    for scale in (0.3, 3.0, 30.0):  # near a feasible path, then further off it
        target = best + np.cumsum(rng.normal(0.0, scale / 10, cm.n_k))
        cols, corners = snap_to_grid(problem, target, "work", eps, start, goal, None)
        m = path_metrics(cm, alpha[cols], corners, eps)
        assert m.valid, m.violations
        t = (target - alpha[0]) / cm.dalpha_step_deg
        tracking = np.abs(np.arange(cm.n_alpha)[None, :] - t[:, None])
        spec = DPSpec(mode="sum", node=tracking, mask=problem.valid)
        optimum = backtrack(problem, run_dp(problem, spec, start), goal).value
        assert np.abs(cols - t).sum() == pytest.approx(optimum, rel=1e-12)


def test_trrt_plans_short_edges_below_one_column_per_row(short_edge_map):
    """The 100-edge pocket's geometry (0.376° per row, -3.6° corner shifts) on 6 edges."""
    cm = short_edge_map(6)
    for objective in ("work", "max"):
        grid = plan(cm, "grid", objective)
        p = plan(cm, "trrt", objective, seed=2)
        assert_feasible(cm, p)
        assert p.value >= grid.value - 1e-12
        print(f"{objective}: short edges, T-RRT gap {gap(p.value, grid.value):.3f}")


def test_transition_test_sees_the_cost_rise_of_a_motion(two_edge_map):
    """By default T-RRT's transition test gets the positive cost variation alone (no ε·length,
    no absolute cost level); ``transition="objective"`` hands it OMPL's motion cost."""
    cm = two_edge_map(0)
    problem = prepare(cm, 2.0)
    model = MapModel(problem)
    c1, c2 = model.cost(10.0, 0.0), model.cost(20.0, 5.0)
    assert c1 > c2  # downhill from (10, 0) to (20, 5)
    eps = default_epsilon(cm)
    start, goal = start_goal(cm)

    def motion_costs(objective, transition):
        settings = TRRTSettings(frame="edge", dalpha_scale=1.0, transition=transition)
        search = TRRTSearch(problem, objective, eps, start, goal, settings)
        s1, s2 = search.state(10.0, 0.0), search.state(20.0, 5.0)
        obj = search.objective
        return obj.motionCost(s1(), s2()).value(), obj.motionCost(s2(), s1()).value()

    for objective in ("work", "mean", "max"):
        down, up = motion_costs(objective, "rise")
        assert down == 0.0 and up == pytest.approx(c1 - c2, rel=1e-12)
    down, _ = motion_costs("work", "objective")
    assert down == pytest.approx(eps * np.hypot(10.0, 5.0))


def test_a_trrt_miss_on_a_feasible_map_is_told_apart_from_an_infeasible_task(
    monkeypatch, two_edge_map
):
    """A T-RRT miss on a map the grid solves is ``PlannerGaveUp`` (``rmp plan`` then writes the
    grid optimum, tests/test_cli_plan.py), not a plain infeasible task."""
    from types import SimpleNamespace

    from rmp.planning import PlannerGaveUp, trrt

    monkeypatch.setattr(trrt, "solve_trrt", lambda *a, **k: SimpleNamespace(exact=False))
    with pytest.raises(PlannerGaveUp) as err:
        plan(two_edge_map(0), "trrt", "work", seed=1, time_limit_s=0.5)
    text = str(err.value)
    assert "T-RRT found no path within 0.5 s (a feasible path exists)" in text
    assert "\n" not in text
