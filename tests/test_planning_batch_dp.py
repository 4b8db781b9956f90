"""The batch DP (one forward pass for several masks) against one DP per mask."""

import numpy as np
import pytest
from synthetic_maps import random_costmap, two_edge_map

from rmp.errors import InfeasibleTaskError
from rmp.planning import start_goal
from rmp.planning.grid import solve_objective, solve_objective_batch
from rmp.planning.planner import refine_in_tube, refine_in_tubes
from rmp.planning.problem import prepare

EPS = 1e-3


def _cases():
    """Random maps (several edges, full circle or not, hold runs) and their start and goal."""
    rng = np.random.default_rng(3)
    out = []
    for seed in range(40):
        n_a = int(rng.choice([7, 12, 13]))
        edges = tuple(np.repeat(np.arange(rng.integers(2, 5)), rng.integers(2, 5)))
        mm = rng.choice([0.5, 5.0, 15.0, 30.0], size=len(edges))  # 0.5: rate window 0 (holds)
        cm = random_costmap(seed, edges=edges, n_a=n_a, p_invalid=0.15, mm_per_k=mm)
        cm.corner_shift_deg = cm.corner_shift_deg + rng.choice([0.0, 12.5, -7.3])
        try:
            start, goal = start_goal(cm)
        except InfeasibleTaskError:
            continue
        out.append((cm, start, goal, rng))
    return out


def _same(one, batch):
    assert (one is None) == (batch is None)
    if one is None:
        return
    assert batch.value == one.value  # the same numbers, not merely close ones
    np.testing.assert_array_equal(batch.columns, one.columns)
    assert batch.corners == one.corners


@pytest.mark.parametrize("objective", ["work", "mean", "max"])
def test_batch_dp_gives_every_mask_the_result_of_its_own_dp(objective):
    cases = _cases()
    assert len(cases) >= 20
    found = 0
    for cm, start, goal, rng in cases:
        problem = prepare(cm, 2.0)
        masks = rng.random((5, problem.n_k, problem.n_a)) > 0.25
        masks[0] = True  # one member with the whole map: the grid optimum
        batch = solve_objective_batch(problem, objective, EPS, start, goal, masks.swapaxes(0, 1))
        for mask, res in zip(masks, batch, strict=True):
            one = solve_objective(problem, objective, EPS, start, goal, None, mask)
            _same(one, res)
            found += one is not None
    assert found >= 40


def _same_as_one_by_one(many: list, one_by_one: list) -> None:
    """Each batch result ``(columns, value)`` or None is the one computed alone."""
    assert len(many) == len(one_by_one)
    for got, want in zip(many, one_by_one, strict=True):
        assert (want is None) == (got is None)
        if want is not None:
            np.testing.assert_array_equal(got[0], want[0])
            assert got[1] == want[1]


def test_tube_refinement_of_many_paths_equals_one_by_one():
    cm = two_edge_map(5)
    problem = prepare(cm, 2.0)
    start, goal = start_goal(cm)
    best = solve_objective(problem, "work", EPS, start, goal).columns
    rng = np.random.default_rng(0)
    paths = [np.clip(best + rng.integers(-6, 7), 0, problem.n_a - 1) for _ in range(4)]
    for objective in ("work", "mean", "max"):
        args = (objective, EPS, start, goal, None, 10.0)
        many = refine_in_tubes(problem, paths, *args)
        _same_as_one_by_one(many, [refine_in_tube(problem, cols, *args) for cols in paths])


def test_median_is_numpys_median():
    from rmp.median import median

    rng = np.random.default_rng(1)
    for n in (1, 2, 3, 10, 11, 1000, 1001):
        v = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4)
        v[rng.random(n) < 0.3] = v[0]  # ties
        assert median(v) == float(np.median(v))


def test_snapping_many_targets_equals_one_by_one():
    """``snap_all`` (the tracking DPs side by side) against ``snap_to_grid`` of each target:
    targets off the valid states, so most need the tracking DP."""
    from rmp.planning.planner import snap_all, snap_to_grid

    for seed in range(6):
        cm = two_edge_map(seed)
        problem = prepare(cm, 2.0)
        start, goal = start_goal(cm)
        rng = np.random.default_rng(seed)
        alpha = np.asarray(cm.dalpha_deg, dtype=float)
        targets = [rng.uniform(alpha[0], alpha[-1]) + np.zeros(problem.n_k) for _ in range(5)]
        targets += [alpha[solve_objective(problem, "work", EPS, start, goal).columns] + 7.3]
        for objective in ("work", "max"):
            args = (objective, EPS, start, goal, None)
            many = snap_all(problem, targets, *args)
            _same_as_one_by_one(many, [snap_to_grid(problem, t, *args) for t in targets])
