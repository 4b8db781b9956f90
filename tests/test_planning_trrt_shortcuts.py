"""Shortcuts of the T-RRT and the planners against their plain forms: the same trees, paths and
numbers (OMPL's generator is seeded once per process, so the trees are grown in fresh ones)."""

import numpy as np
import pytest
from conftest import run_json
from synthetic_maps import narrow_band_map, short_edge_map, synthetic_costmap, two_edge_map

from rmp.planning import plan, prepare, start_goal
from rmp.planning.prefix_sums import prefix_sum
from rmp.planning.trrt_map import MapModel, frame_offsets
from rmp.tolerances import TRRT_GRID, TRRT_ON_ROW

#: Grows the trees of one plan (``solve_trrt``) in a fresh process and prints each tree's
#: vertices and iterations and the run's counts. ``plain``: OMPL's termination condition is
#: the Python ``IterationBudget``; ``early``: the motion-check budget is armed one iteration
#: short (a broken shortcut, which the comparison must notice).
GROW = """
import json, sys
import synthetic_maps as sm
from rmp.planning import default_epsilon, prepare, start_goal, trrt
name, map_seed, seed, restart, mode = sys.argv[1:6]
cm = {"two_edge": lambda: sm.two_edge_map(int(map_seed)),
      "synthetic": lambda: sm.synthetic_costmap(n_edges=4, seed=int(map_seed)),
      "narrow": lambda: sm.narrow_band_map(int(map_seed))}[name]()
trrt.TRRTSearch.COUNT_IN_CHECKS = mode != "plain"
if mode == "early":
    arm = trrt.CheckBudget.arm
    trrt.CheckBudget.arm = lambda self, b, s: arm(self, None if b is None else b - 1, s)
settings = trrt.TRRTSettings(restart_after=int(restart) if restart != "none" else None)
trrt.seed_ompl(int(seed))
problem = prepare(cm, 2.0)
start, goal = start_goal(cm)
run = trrt.solve_trrt(problem, "work", default_epsilon(cm), start, goal, 60.0, settings)
print(json.dumps({
    "trees": [[s.k.tolist(), s.coordinate.tolist(), s.iterations, s.attempts]
              for s in run.solutions],
    "counts": [run.state_cost_calls, run.motion_checks, run.trees, run.attempts]}))
"""


def grow(*args):
    return run_json(GROW, *args, timeout=300)


CASES = [
    ("two_edge", 0, 1, 2000),
    ("two_edge", 2, 7, 15),  # most trees restart: the budget decides every search's end
    ("synthetic", 1, 3, 40),
    ("narrow", 0, 5, 2000),
]


@pytest.mark.ompl
@pytest.mark.parametrize(("name", "map_seed", "seed", "restart"), CASES)
def test_the_motion_check_budget_grows_the_trees_of_the_iteration_budget(
    name, map_seed, seed, restart
):
    counted = grow(name, map_seed, seed, restart, "counted")
    plain = grow(name, map_seed, seed, restart, "plain")
    assert counted == plain
    assert counted["trees"]  # the comparison saw solved trees


@pytest.mark.ompl
def test_a_budget_one_iteration_short_grows_other_trees():
    counted = grow("two_edge", 2, 7, 15, "counted")
    early = grow("two_edge", 2, 7, 15, "early")
    assert counted["counts"][3] > counted["counts"][2]  # restarts happened
    assert early != counted


def _same_plan(p, q) -> bool:
    return (
        np.array_equal(p.dalpha_deg, q.dalpha_deg)
        and p.corners == q.corners
        and p.value == q.value
        and p.valid == q.valid
    )


@pytest.mark.parametrize("objective", ["work", "mean", "max"])
def test_plans_sharing_a_prepared_map_are_those_of_a_fresh_one(objective):
    for cm in (synthetic_costmap(n_edges=4, seed=2), short_edge_map(), two_edge_map(1)):
        problem = prepare(cm, 2.0)
        first = plan(cm, "grid", objective, problem=problem)  # fills the problem's tables
        again = plan(cm, "grid", objective, problem=problem)
        fresh = plan(cm, "grid", objective)
        assert _same_plan(first, fresh) and _same_plan(again, fresh)
        limited = plan(cm, "grid", objective, rotation_limit_deg=200.0, problem=problem)
        assert _same_plan(limited, plan(cm, "grid", objective, rotation_limit_deg=200.0))


@pytest.mark.ompl
def test_a_trrt_plan_on_a_shared_map_leaves_the_grid_optimum_unchanged():
    cm = two_edge_map(0)
    problem = prepare(cm, 2.0)
    trrt = plan(cm, "trrt", "work", seed=3, problem=problem)
    assert trrt.valid
    assert _same_plan(plan(cm, "grid", "work", problem=problem), plan(cm, "grid", "work"))


def test_a_map_prepared_from_another_map_or_rate_is_refused():
    cm, other = two_edge_map(0), two_edge_map(1)
    with pytest.raises(ValueError, match="another cost map"):
        plan(cm, "grid", problem=prepare(other, 2.0))
    with pytest.raises(ValueError, match="another cost map"):
        plan(cm, "grid", rate_deg_per_mm=3.0, problem=prepare(cm, 2.0))


def _plain_row_samples(model: MapModel):
    """The sampler's states row by row from the full table of planner coordinates."""
    valid = model.usable
    alpha = model.a0 + model.step * np.arange(model.n_a)
    t = (alpha[None, :] + np.asarray(model.off_row)[:, None])[valid]
    count = valid.sum(axis=1)
    return t, np.concatenate([[0], np.cumsum(count)[:-1]]), count


@pytest.mark.parametrize(
    "cm",
    [two_edge_map(0), synthetic_costmap(n_edges=4, seed=3), narrow_band_map(0), short_edge_map()],
)
def test_row_samples_are_the_valid_states_of_the_full_table(cm):
    problem = prepare(cm, 2.0)
    _, goal = start_goal(cm)
    model = MapModel(problem, frame_offsets(problem, "aligned"), goal)
    t, start, count = model.row_samples()
    want_t, want_start, want_count = _plain_row_samples(model)
    assert t.tobytes() == want_t.tobytes()
    assert np.array_equal(start, want_start) and np.array_equal(count, want_count)
    assert t.size > 0


def _plain_state_valid(model: MapModel, row, low, kv: float, tv: float) -> bool:
    """``MapModel.state_valid`` by prefix counts of the unusable columns (a range is usable
    when its count is 0): ``row``, ``low`` of ``row_bad``, ``lower_bad``."""
    r, fr = model.interval(kv)
    off = model.off_row[r] if fr <= TRRT_ON_ROW else model.off_up[r]
    if model.turning:
        off += model.turn_at(r, fr)
    av = model.to_dalpha(tv, off)
    if av < model.a0 - TRRT_GRID or av > model.a_max + TRRT_GRID:
        return False
    j0, j1 = model._cols(av, av)
    j1 += 1
    if fr <= TRRT_ON_ROW:
        return bool(row[r, j1] == row[r, j0])
    if fr >= 1 - TRRT_ON_ROW:
        return bool(row[r + 1, j1] == row[r + 1, j0])
    return bool(low[r, j1] == low[r, j0] and row[r + 1, j1] == row[r + 1, j0])


@pytest.mark.parametrize("cm", [two_edge_map(0), synthetic_costmap(n_edges=4, seed=3)])
def test_state_validity_reads_the_columns_the_prefix_counts_read(cm):
    problem = prepare(cm, 2.0)
    _, goal = start_goal(cm)
    model = MapModel(problem, frame_offsets(problem, "aligned"), goal)
    rng = np.random.default_rng(5)
    k = np.asarray(cm.k, dtype=float)
    rows = rng.integers(0, cm.n_k - 1, 3000)
    kv = np.where(rng.random(3000) < 0.5, k[rows], k[rows] + rng.random(3000) * np.diff(k)[rows])
    tv = rng.uniform(model.t_low - 5.0, model.t_high + 5.0, 3000)
    tv[::3] = np.rint(tv[::3] / cm.dalpha_step_deg) * cm.dalpha_step_deg  # on grid columns
    got = [model.state_valid(a, b) for a, b in zip(kv.tolist(), tv.tolist(), strict=True)]
    row, low = prefix_sum(model.row_bad), prefix_sum(model.lower_bad)
    want = [
        _plain_state_valid(model, row, low, a, b)
        for a, b in zip(kv.tolist(), tv.tolist(), strict=True)
    ]
    assert got == want
    assert 0 < sum(got) < len(got)
