"""The grid optimum (dynamic programming) against exhaustive enumeration on small random maps."""

import itertools

import numpy as np
import pytest
from synthetic_maps import random_costmap as random_map

from rmp.errors import InfeasibleTaskError
from rmp.planning import CornerTurn, corner_dp, find_blocking, path_metrics, plan, start_goal
from rmp.planning.grid import solve_objective
from rmp.planning.problem import prepare

EPS = 1e-3


def all_paths(cm, start, goal, rate=2.0, rotation_limit=None, epsilon=1e-3):
    """Every valid path from ``start`` to ``goal`` (rows and corner turns) with its metrics.

    A corner turn ends at ``θ = b + shift`` for an exit ``b`` on the δα grid of the next edge
    within the rate limit of the next row, in either sense (θ need not be a corner sample).
    """
    n_k, n_a = cm.n_k, cm.n_alpha
    alpha = np.asarray(cm.dalpha_deg)
    step = cm.dalpha_step_deg
    jr = list(np.asarray(cm.junction_rows))
    inner = np.array(list(itertools.product(range(n_a), repeat=n_k - 2)), dtype=int)
    cols = np.column_stack([np.full(len(inner), start), inner, np.full(len(inner), goal)])
    ok = np.asarray(cm.valid)[np.arange(n_k)[None, :], cols].all(axis=1)
    limit = rate * np.diff(cm.k) * np.asarray(cm.mm_per_k)[1:]
    steps_ok = np.abs(np.diff(alpha[cols], axis=1)) <= limit + 1e-9
    steps_ok[:, jr] = True
    cols = cols[ok & steps_ok.all(axis=1)]
    out = []
    for row_cols in cols:
        a = alpha[row_cols]
        options = []
        for n, i in enumerate(jr):
            opts = []
            lo = int(np.ceil((a[i + 1] - limit[i] - alpha[0]) / step - 1e-9))
            hi = int(np.floor((a[i + 1] + limit[i] - alpha[0]) / step + 1e-9))
            for col in range(lo, hi + 1):
                b = alpha[col] if 0 <= col < n_a else alpha[0] + step * col
                forward = (b + cm.corner_shift_deg[n] - a[i]) % 360.0
                if min(forward, 360.0 - forward) < 1e-9:
                    forward = 0.0
                for swept in [forward] + ([forward - 360.0] if forward > 0 else []):
                    opts.append(CornerTurn(n, int(i), a[i], a[i] + swept, b, swept))
            options.append(opts)
        for turns in itertools.product(*options):
            m = path_metrics(cm, a, turns, epsilon, rate, rotation_limit)
            if m.valid:
                out.append((row_cols, turns, m))
    return out


CASES = [(seed, (0, 0, 0, 1, 1), None, 0.0, None) for seed in range(10)]
CASES += [(seed, (0, 0, 0, 1, 1), 60.0, 0.0, None) for seed in range(10, 16)]
CASES += [
    (seed, (0, 0, 1, 1, 2, 2), lim, 0.0, None) for seed, lim in ((40, None), (41, 90.0), (42, None))
]
# shifts off the δα grid (θ between corner samples) and rate windows below one column (20° per
# row for 30° columns: δα can only stay constant within an edge), alone and mixed with wider ones
CASES += [(seed, (0, 0, 0, 1, 1), None, 12.5, 10.0) for seed in (50, 52, 54, 55, 56, 57)]
CASES += [(seed, (0, 0, 1, 1, 2), None, -7.3, 10.0) for seed in (50, 53, 54, 57, 62, 66)]
CASES += [(seed, (0, 0, 0, 1, 1), 75.0, 12.5, 10.0) for seed in (57, 58, 60, 62)]
CASES += [
    (seed, (0, 0, 1, 1, 2, 2), None, 21.0, (10.0, 15.0, 30.0)) for seed in (51, 52, 54, 60, 66, 67)
]


@pytest.mark.parametrize(("seed", "edges", "limit", "offset", "mm_per_k"), CASES)
def test_dp_equals_brute_force(seed, edges, limit, offset, mm_per_k):
    if isinstance(mm_per_k, tuple):
        mm_per_k = np.random.default_rng(seed).choice(mm_per_k, size=len(edges))
    p_invalid = 0.1 if offset else 0.25
    cm = random_map(seed, edges=edges, p_invalid=p_invalid, mm_per_k=mm_per_k)
    cm.corner_shift_deg = cm.corner_shift_deg + offset
    try:
        start, goal = start_goal(cm)
    except InfeasibleTaskError:
        pytest.skip("random map without a valid end row")
    paths = all_paths(cm, start, goal, rotation_limit=limit, epsilon=EPS)
    assert paths or not offset  # the off-grid cases are chosen feasible
    problem = prepare(cm, 2.0)
    for objective in ("work", "mean", "max"):
        res = solve_objective(problem, objective, EPS, start, goal, limit)
        if not paths:
            assert res is None
            continue
        best = min(m.value(objective) for _, _, m in paths)
        assert res is not None
        assert res.value == pytest.approx(best, rel=1e-12, abs=1e-12)
        m = path_metrics(cm, cm.dalpha_deg[res.columns], res.corners, EPS, 2.0, limit)
        assert m.valid, m.violations
        assert m.value(objective) == pytest.approx(best, rel=1e-12, abs=1e-12)
        if objective == "max":  # among the bottleneck-optimal paths, the lowest mean
            tied = [p for p in paths if p[2].max_mm <= best + 1e-12]
            assert m.mean_mm == pytest.approx(min(p[2].mean_mm for p in tied), rel=1e-12)
    if offset:  # the optimum turns to θ between corner samples
        frac = [(t.to_deg - cm.corner_alpha_deg[0]) / cm.dalpha_step_deg % 1.0 for t in res.corners]
        assert np.all(np.abs(np.asarray(frac) - 0.5) < 0.5 - 1e-6)


def test_rotation_limit_changes_the_optimum_somewhere():
    """The limit is not vacuous: on some maps the unlimited optimum turns beyond it."""
    changed = 0
    for seed in range(30):
        cm = random_map(seed, p_invalid=0.1)
        try:
            start, goal = start_goal(cm)
        except InfeasibleTaskError:
            continue
        problem = prepare(cm, 2.0)
        free = solve_objective(problem, "work", EPS, start, goal, None)
        bound = solve_objective(problem, "work", EPS, start, goal, 30.0)
        if free is None:
            continue
        m = path_metrics(cm, cm.dalpha_deg[free.columns], free.corners, EPS)
        if np.abs(np.concatenate([m.rotation_deg, m.corner_rotation_deg])).max() > 30.0:
            changed += 1
            if bound is not None:
                mb = path_metrics(cm, cm.dalpha_deg[bound.columns], bound.corners, EPS, 2.0, 30.0)
                assert mb.valid and mb.work >= m.work - 1e-12
    assert changed >= 3


def test_start_and_goal_are_the_valid_minima_of_the_end_rows():
    cm = random_map(3, p_invalid=0.3)
    start, goal = start_goal(cm)
    for row, col in ((0, start), (-1, goal)):
        ok = cm.valid[row]
        assert ok[col] and cm.cost_mm[row, col] == cm.cost_mm[row][ok].min()


def test_no_valid_start_names_the_row_and_edge():
    cm = random_map(3)
    cm.valid[0] = False
    with pytest.raises(InfeasibleTaskError, match=r"start \(k 0, edge 1\)"):
        plan(cm, "grid")


def test_grid_is_deterministic_and_the_same_for_equal_maps():
    cm = random_map(5, p_invalid=0.1)
    a, b = plan(cm, "grid", "max"), plan(random_map(5, p_invalid=0.1), "grid", "max")
    assert np.array_equal(a.dalpha_deg, b.dalpha_deg) and a.corners == b.corners


def test_short_edges_with_off_grid_shifts_have_feasible_optima(short_edge_map):
    cm = short_edge_map()
    problem = prepare(cm, 2.0)
    assert problem.window.max() == 0  # δα can only stay constant within an edge
    assert find_blocking(cm) is None
    edge = np.asarray(cm.edge)
    for objective in ("work", "mean", "max"):
        p = plan(cm, "grid", objective)
        assert p.valid, p.violations
        for m in range(int(edge.max()) + 1):  # one column per edge
            assert np.ptp(p.dalpha_deg[edge == m]) == 0.0
        for turn in p.corners:  # the tool leaves the corner at the next row's δα exactly ...
            assert turn.exit_deg == p.dalpha_deg[turn.row + 1]
            # ... so the turn ends at θ = b - 3.6°, 0.4° past a corner sample
            frac = (turn.to_deg - cm.corner_alpha_deg[0]) % cm.dalpha_step_deg
            assert frac == pytest.approx(0.4, abs=1e-6)


def test_separable_corner_step_equals_the_dense_sweep_tables(monkeypatch):
    """The range-minimum junction step (sum, work) against the n_a x n_e tables (max's path)."""
    rng = np.random.default_rng(0)
    cases = []
    for seed in range(60):
        n_a = int(rng.choice([7, 12, 13]))  # 12 and 13 columns of 30° cover the full circle
        edges = tuple(np.repeat(np.arange(rng.integers(2, 5)), rng.integers(2, 5)))
        cm = random_map(
            seed,
            edges=edges,
            n_a=n_a,
            p_invalid=0.15,
            mm_per_k=rng.choice([5.0, 10.0, 15.0, 30.0], size=len(edges)),
        )
        cm.corner_shift_deg = cm.corner_shift_deg + rng.choice([0.0, 12.5, -7.3, 0.001])
        try:
            start, goal = start_goal(cm)
        except InfeasibleTaskError:
            continue
        cases.append((cm, start, goal, [None, 60.0, 200.0][seed % 3]))
    values = {}
    for dense in (False, True):
        if dense:
            monkeypatch.setattr(corner_dp, "separable_step", corner_dp.dense_step)
        for n, (cm, start, goal, limit) in enumerate(cases):
            for objective in ("work", "mean"):
                res = solve_objective(prepare(cm, 2.0), objective, EPS, start, goal, limit)
                values.setdefault((n, objective), []).append(None if res is None else res.value)
    feasible = [v for v in values.values() if v[0] is not None]
    assert len(feasible) >= 40
    for fast, slow in values.values():
        assert (fast is None) == (slow is None)
        if fast is not None:
            assert fast == pytest.approx(slow, rel=1e-12, abs=1e-12)
