"""The ends of the plan: Eq. 15's pair when a feasible path joins it, else the reachable minimum.

Oracles: every start/goal pair checked by the reachability DP (``blocking_of``), and on maps
without corners a plain breadth-first search over the rate-limited grid steps.
"""

import json
import sys

import numpy as np
import pytest
from conftest import REPO
from synthetic_maps import costmap_from_arrays, random_costmap

from rmp import _ompl
from rmp.errors import InfeasibleTaskError
from rmp.planning import find_blocking, plan, start_goal
from rmp.planning.feasibility import (
    EQ15,
    REACHABLE_MINIMUM,
    best_start,
    blocking_of,
    plan_ends,
)
from rmp.planning.problem import prepare

PLANNERS = ("grid", "trrt") if _ompl.AVAILABLE else ("grid",)


def _one_edge_map(cost, valid, mm_per_k=0.5):
    """One straight edge, rows k = 0, 1, ..., δα = 0, 1, ... (n_a - 1)°: with 2 deg/mm and
    0.5 mm per row the rate window is one column per row."""
    n_k, n_a = cost.shape
    k = np.arange(n_k, dtype=float)
    return costmap_from_arrays(
        cost, valid, k, np.arange(n_a, dtype=float), np.zeros(n_k, np.int64), mm_per_k
    )


def _rule_by_pairs(problem, limit=None):
    """The rule by brute force: every start/goal pair joined or not (``blocking_of``)."""
    valid, cost = problem.valid, problem.cost
    starts = np.flatnonzero(valid[0])
    goals = np.flatnonzero(valid[-1])
    joined = {(s, g) for s in starts for g in goals if blocking_of(problem, s, g, limit) is None}
    return _rule_from_pairs(joined, cost, start_goal(problem.costmap))


def _rule_from_pairs(joined, cost, eq15):
    """The rule's (start, goal) given the set of joined pairs; None when it is empty."""
    s0, g0 = eq15
    if (s0, g0) in joined:
        return s0, g0
    if not joined:
        return None
    starts = [s0] if any(s == s0 for s, _ in joined) else sorted({s for s, _ in joined})
    start = min(starts, key=lambda s: (cost[0, s], s))
    goal = min((g for s, g in joined if s == start), key=lambda g: (cost[-1, g], g))
    return start, goal


def _bfs_pairs(valid, window):
    """Joined pairs of a map without corners: forward search row by row, |Δj| ≤ window[i]."""
    n_k, n_a = valid.shape
    joined = set()
    for s in np.flatnonzero(valid[0]):
        now = {int(s)}
        for i in range(n_k - 1):
            w = int(window[i])
            now = {j for c in now for j in range(c - w, c + w + 1) if 0 <= j < n_a}
            now = {j for j in now if valid[i + 1, j]}
        joined |= {(int(s), g) for g in now}
    return joined


def _goal_cut_off():
    """Eq. 15's start is column 10 and its goal column 0; the band of rows 10-20 keeps the path
    at columns ≥ 12, so by the last row (9 rows on) it reaches columns ≥ 3 only."""
    n_k, n_a = 30, 21
    rng = np.random.default_rng(3)
    cost = rng.uniform(1.0, 2.0, (n_k, n_a))
    cost[0, 10] = 0.5
    cost[-1, 0] = 0.1
    cost[-1, 7] = 0.6  # the cheapest reachable goal
    valid = np.ones((n_k, n_a), dtype=bool)
    valid[10:21, :12] = False
    return _one_edge_map(cost, valid)


def _start_cut_off():
    """Eq. 15's start is column 0; from row 5 only columns 15-20 are valid: within one column
    per row only starts at columns ≥ 10 get there. Columns 12 and 13 tie as the cheapest of
    them (column 11, as cheap, is invalid; column 5, cheaper, cannot get there)."""
    n_k, n_a = 20, 21
    rng = np.random.default_rng(5)
    cost = rng.uniform(1.0, 2.0, (n_k, n_a))
    cost[0, [0, 5, 11, 12, 13]] = 0.1, 0.2, 0.3, 0.3, 0.3
    valid = np.ones((n_k, n_a), dtype=bool)
    valid[0, 11] = False
    valid[5:, :15] = False
    cost[-1, 18] = 0.2
    return _one_edge_map(cost, valid)


def test_eq15_pair_is_kept_when_joined(two_edge_map):
    cm = two_edge_map(4, n_blobs=0)
    ends = plan_ends(prepare(cm))
    assert (ends.start, ends.goal) == start_goal(cm) and not ends.moved
    assert ends.rule("start") == ends.rule("goal") == EQ15 and ends.notes() == []
    p = plan(cm, "grid")
    assert p.extra["ends"] == ends and p.j[0] == ends.start and p.j[-1] == ends.goal


def test_unreachable_goal_moves_to_the_reachable_minimum():
    cm = _goal_cut_off()
    assert start_goal(cm) == (10, 0)
    problem = prepare(cm)
    assert blocking_of(problem, 10, 0) is not None
    ends = plan_ends(problem)
    assert (ends.start, ends.goal) == _rule_by_pairs(problem) == (10, 7)
    window = problem.window
    assert _rule_from_pairs(_bfs_pairs(problem.valid, window), problem.cost, (10, 0)) == (10, 7)
    assert ends.rule("start") == EQ15 and ends.rule("goal") == REACHABLE_MINIMUM
    assert ends.entry("goal") == {
        "rule": REACHABLE_MINIMUM,
        "deg": 7.0,
        "eq15_deg": 0.0,
        "reason": "Eq. 15's goal is not reachable from the start",
    }
    assert find_blocking(cm) is None  # a feasible path exists
    for planner in PLANNERS:
        p = plan(cm, planner, seed=1, time_limit_s=5.0)
        assert p.valid and p.j[0] == 10 and p.j[-1] == 7, planner
        assert p.extra["ends"] == ends


def test_start_moves_when_no_goal_is_reachable_from_eq15s():
    cm = _start_cut_off()
    problem = prepare(cm)
    assert start_goal(cm)[0] == 0
    ends = plan_ends(problem)
    assert (ends.start, ends.goal) == _rule_by_pairs(problem) == (12, 18)
    assert best_start(problem) == best_start(problem, rotation_limit_deg=1e3) == 12
    assert ends.rule("start") == REACHABLE_MINIMUM
    assert ends.notes() == [
        "start rotation 12 deg instead of Eq. 15's 0 deg: no goal is reachable from Eq. 15's "
        "start (the reachable minimum)",
    ]
    for planner in PLANNERS:
        p = plan(cm, planner, seed=1, time_limit_s=5.0)
        assert p.valid and p.j[0] == 12 and p.j[-1] == 18, planner


def test_no_joined_pair_is_still_infeasible():
    cm = _goal_cut_off()
    cm.valid[15, :] = False  # nothing crosses row 15
    b = find_blocking(cm)
    assert b is not None and b.first_row == b.last_row == 15
    assert b.message() == "no feasible path: no valid tool rotation at k 15 (edge 1)"
    assert best_start(prepare(cm)) is None
    for planner in PLANNERS:
        with pytest.raises(InfeasibleTaskError) as err:
            plan(cm, planner, time_limit_s=1.0)
        assert err.value.message == b.message()


def _random_map(seed):
    return random_costmap(seed, edges=(0,) * 4 + (1,) * 4 + (2,) * 3, n_a=9, p_invalid=0.45)


def _case(problem, limit=None) -> str:
    try:
        ends = plan_ends(problem, limit)
    except InfeasibleTaskError:
        return "infeasible"
    if ends.start != ends.eq15_start:
        return "start moved"
    return "goal moved" if ends.moved else "Eq. 15"


@pytest.mark.parametrize("limit", [None, 60.0])
@pytest.mark.parametrize("seed", range(40))
def test_rule_agrees_with_every_pair(seed, limit):
    """Random maps with corners and narrow windows (with and without a bound on the
    accumulated rotation): the rule's ends are the brute force's, the grid optimum runs between
    them, and no pair joined is infeasible."""
    cm = _random_map(seed)
    problem = prepare(cm)
    try:
        start_goal(cm)
    except InfeasibleTaskError:
        return  # an end row without a valid state
    expected = _rule_by_pairs(problem, limit)
    if expected is None:
        with pytest.raises(InfeasibleTaskError):
            plan_ends(problem, limit)
        assert find_blocking(cm, rotation_limit_deg=limit) is not None
        return
    ends = plan_ends(problem, limit)
    assert (ends.start, ends.goal) == expected
    p = plan(cm, "grid", rotation_limit_deg=limit)
    assert p.valid and (p.j[0], p.j[-1]) == expected


def test_random_maps_cover_every_case():
    """The maps of ``test_rule_agrees_with_every_pair`` hold each case of the rule."""
    cases = set()
    for seed in range(40):
        cm = _random_map(seed)
        if cm.valid[0].any() and cm.valid[-1].any():
            cases |= {_case(prepare(cm)), _case(prepare(cm), 60.0)}
    assert cases == {"Eq. 15", "goal moved", "start moved", "infeasible"}


@pytest.mark.parametrize("seed", range(20))
def test_rule_agrees_with_a_search_of_the_grid(seed):
    """Maps without corners: the joined pairs by a plain search give the same ends."""
    rng = np.random.default_rng(100 + seed)
    n_k, n_a = 25, 15
    cost = rng.uniform(0.1, 1.0, (n_k, n_a))
    valid = rng.uniform(size=(n_k, n_a)) > 0.5
    valid[0] |= ~valid[0].any()
    valid[-1] |= ~valid[-1].any()
    cm = _one_edge_map(cost, valid, mm_per_k=rng.choice([0.5, 1.0], n_k))
    problem = prepare(cm)
    joined = _bfs_pairs(problem.valid, problem.window)
    expected = _rule_from_pairs(joined, problem.cost, start_goal(cm))
    if expected is None:
        with pytest.raises(InfeasibleTaskError):
            plan_ends(problem)
    else:
        ends = plan_ends(problem)
        assert (ends.start, ends.goal) == expected


def test_family_job_with_an_unreachable_goal_plans_and_verifies(tmp_path, rmp):
    """``fam02_boss32`` of ``job_family(seed=11)``: Eq. 15's goal 150° is cut off at the end;
    the default planner's plan (the grid optimum when the T-RRT misses within its second) ends
    at the reachable minimum, reports it, and ``rmp verify`` passes."""
    sys.path.insert(0, str(REPO / "benchmarks"))
    import _jobgen

    jobs = _jobgen.job_family(tmp_path / "fam", 3, seed=11)
    job = jobs[2]
    assert job.parent.name == "fam02_boss32"
    out = tmp_path / "out"
    proc = rmp("plan", str(job), "--no-plots", "--time-limit", "1", "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "goal rotation 153 deg instead of Eq. 15's 150 deg" in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    goal = summary["plan"]["goal"]
    assert goal["rule"] == REACHABLE_MINIMUM and goal["eq15_deg"] == 150.0
    assert summary["plan"]["start"]["rule"] == EQ15
    path = np.loadtxt(out / "path.csv", delimiter=",", skiprows=1, usecols=1)
    assert path[-1] == goal["deg"] == 153.0
    proc = rmp("verify", str(out / "fam02_boss32.src"), "--job", str(job))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "all" in proc.stdout and "checks passed" in proc.stdout


@pytest.mark.skipif(not _ompl.AVAILABLE, reason="needs OMPL")
def test_trrt_checks_the_ends_only_when_its_first_search_misses(two_edge_map, monkeypatch):
    """A T-RRT whose first search joins Eq. 15's pair has proved it joined (no reachability DP);
    one whose first search misses checks the ends once and grows its trees between the new
    ends."""
    import rmp.planning.planner as planner_module

    checks = []
    real = planner_module.plan_ends

    def counted(*args, **kwargs):
        checks.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(planner_module, "plan_ends", counted)
    cm = two_edge_map(4, n_blobs=0)
    p = plan(cm, "trrt", seed=1, time_limit_s=5.0)
    assert p.valid and checks == [] and p.extra["attempts"] == p.extra["trees"]
    assert p.extra["ends"] == plan_ends(prepare(cm)) and not p.extra["ends"].moved
    checks.clear()
    p = plan(_goal_cut_off(), "trrt", seed=1, time_limit_s=5.0)
    assert checks == [1] and p.extra["ends"].moved
    assert (p.extra["start_column"], p.extra["goal_column"]) == (10, 7) == (p.j[0], p.j[-1])


@pytest.mark.skipif(not _ompl.AVAILABLE, reason="needs OMPL")
def test_trrt_trees_that_cannot_be_snapped_check_the_ends(two_edge_map, monkeypatch):
    """The trees join their ends on the T-RRT's own continuous model; when no tree's path can
    be snapped to the grid, or no tree is solved, a T-RRT that has not checked its ends does,
    so a cut-off Eq. 15 goal is a planner miss (the grid fallback plans between other ends),
    not an infeasible task."""
    import rmp.planning.planner as planner_module
    from rmp.planning import trrt
    from rmp.planning.planner import PlannerGaveUp

    checks = []
    real_ends, real_solve = planner_module.plan_ends, trrt.solve_trrt

    def counted(*args, **kwargs):
        checks.append(1)
        return real_ends(*args, **kwargs)

    monkeypatch.setattr(planner_module, "plan_ends", counted)
    monkeypatch.setattr(planner_module, "_best_tree", lambda *args: (None, [], []))
    with pytest.raises(PlannerGaveUp, match="cannot be made feasible"):
        plan(two_edge_map(4, n_blobs=0), "trrt", seed=1, time_limit_s=5.0)
    assert checks == [1]
    checks.clear()
    unchecked = lambda *args: real_solve(*args[:7])  # noqa: E731 (no check when it misses)
    monkeypatch.setattr(trrt, "solve_trrt", unchecked)
    with pytest.raises(PlannerGaveUp, match="found no path"):
        plan(_goal_cut_off(), "trrt", seed=1, time_limit_s=0.3)
    assert checks == [1]
