"""The grid DP's in-edge runs, corner exits, corners of fixed paths, tracking costs and batch
backtracking against the straightforward versions (``tests/oracles/dp_steps.py``,
``grid.backtrack``, the whole cost array): the same paths, corners and values, bit for bit, on
random maps whose quantised costs make ties common; and a version broken on purpose (ties to the
other side) is told apart."""

import numpy as np
import pytest
from oracles import dp_steps as oracle
from synthetic_maps import random_costmap, short_edge_map, two_edge_map

from rmp.errors import InfeasibleTaskError
from rmp.planning import corner_dp, edge_dp, grid, start_goal
from rmp.planning.feasibility import blocking_of
from rmp.planning.grid import (
    DPSpec,
    backtrack,
    backtrack_batch,
    complete_corners_many,
    run_dp,
    solve_objective,
    solve_objective_batch,
)
from rmp.planning.planner import _TrackingCost, refine_in_tubes, snap_all
from rmp.planning.problem import prepare

EPS = 1e-3
OBJECTIVES = ("work", "mean", "max")


def _cases(n: int = 24):
    """Random maps with costs on four levels (many exact ties), rate windows of 0 to 3 columns
    (holds among them), corners with off-grid shifts; with their start, goal and a generator."""
    rng = np.random.default_rng(11)
    out = []
    for seed in range(3 * n):
        n_a = int(rng.choice([7, 12, 13]))
        edges = tuple(np.repeat(np.arange(rng.integers(2, 5)), rng.integers(3, 6)))
        mm = rng.choice([0.5, 15.0, 30.0, 45.0], size=len(edges))  # 0.5: rate window 0
        cm = random_costmap(seed, edges=edges, n_a=n_a, p_invalid=0.15, mm_per_k=mm)
        cm.cost_mm = np.ceil(cm.cost_mm * 4) / 4
        cm.corner_cost_mm = np.ceil(cm.corner_cost_mm * 4) / 4
        cm.corner_shift_deg = cm.corner_shift_deg + rng.choice([0.0, 12.5, -7.3])
        try:
            start, goal = start_goal(cm)
        except InfeasibleTaskError:
            continue
        out.append((cm, start, goal, np.random.default_rng(seed)))
        if len(out) == n:
            break
    return out


def _key(res):
    """A DP result (or ``(columns, corners)``) as comparable plain values."""
    if res is None:
        return None
    if isinstance(res, tuple):
        return (res[0].tolist(), res[1])
    return (res.value, res.columns.tolist(), res.corners, res.windings.tolist())


def _everything(cm, start, goal, rng) -> list:
    """Every DP the planners run on the map: grid optima (with and without a rotation limit),
    a batch over random masks, snapping, tube refinement and the feasibility check."""
    problem = prepare(cm, 2.0)
    n_k, n_a = problem.n_k, problem.n_a
    masks = rng.random((n_k, 4, n_a)) > 0.2
    targets = [cm.dalpha_deg[0] + cm.dalpha_step_deg * rng.uniform(0, n_a - 1, n_k)]
    targets.append(np.full(n_k, float(cm.dalpha_deg[start])) + rng.normal(0, 20.0, n_k))
    out = []
    for objective in OBJECTIVES:
        best = solve_objective(problem, objective, EPS, start, goal)
        out.append(_key(best))
        out.append(_key(solve_objective(problem, objective, EPS, start, goal, 200.0)))
        batch = solve_objective_batch(problem, objective, EPS, start, goal, masks)
        out += [_key(r) for r in batch]
        out += [_key(r) for r in snap_all(problem, targets, objective, EPS, start, goal, None)]
        if best is not None:
            paths = [np.clip(best.columns + rng.integers(-2, 3), 0, n_a - 1) for _ in range(3)]
            found = refine_in_tubes(problem, paths, objective, EPS, start, goal, None, 40.0)
            out += [_key(r) for r in found]
    blocked = blocking_of(problem, start, goal, None)
    out.append(None if blocked is None else blocked.message())
    return out


def _with(monkeypatch, edge_run, one_winding, cases) -> list:
    """``_everything`` on every case with the given in-edge run and corner-exit choice."""
    with monkeypatch.context() as m:
        m.setattr(grid, "edge_run", edge_run)
        m.setattr(corner_dp, "_one_winding", one_winding)
        return [
            _everything(cm, s, g, np.random.default_rng(n)) for n, (cm, s, g, _) in enumerate(cases)
        ]


def test_fast_dp_steps_give_the_oracles_numbers(monkeypatch):
    cases = _cases()
    assert len(cases) >= 20
    fast = _with(monkeypatch, edge_dp.edge_run, corner_dp._one_winding, cases)
    slow = _with(monkeypatch, oracle.edge_run, oracle.one_winding, cases)
    found = 0
    for got, want in zip(fast, slow, strict=True):
        assert got == want  # the same floats, columns and corner turns, not merely close ones
        found += sum(r is not None for r in want)
    assert found >= 200


def _ties_high_best_offset(pad, w, m, extra):
    """``edge_dp._best_offset`` broken on purpose: ties go to the highest offset."""
    return _best_offset(pad, w, m, extra, prefer_high=True)


def _best_offset(pad, w, m, extra, prefer_high):
    """``edge_dp._best_offset`` written plainly; ``prefer_high``: ties to the highest offset."""
    cur = pad[:, 0:m] + extra[0] if extra is not None else pad[:, 0:m].copy()
    idx = np.zeros(cur.shape, dtype=np.int16)
    for n in range(1, 2 * w + 1):
        cand = pad[:, n : n + m] + extra[n] if extra is not None else pad[:, n : n + m]
        take = (cand <= cur) if prefer_high else (cand < cur)
        idx[take] = n
        cur = np.minimum(cur, cand)
    return cur, idx


def _longer_turn_one_winding(st, per_end, n_e):
    """``corner_dp._one_winding`` broken on purpose: of ends of equal value the longer turn."""
    longer = corner_dp._Best(per_end.value, per_end.winding, per_end.column, per_end.swept)
    shape = longer.value.shape
    keys = (np.broadcast_to(st.j_of, shape), -np.abs(longer.swept), longer.value)
    order = np.lexsort((*keys, np.broadcast_to(st.e_of, shape)))
    out = corner_dp._Best.empty(longer.value.shape[0], n_e)
    first = order[:, np.flatnonzero(np.r_[True, np.diff(np.sort(st.e_of)) != 0])]
    e = st.e_of[first[0]]
    out.value[:, e] = np.take_along_axis(longer.value, first, axis=1)
    out.column[:, e] = np.take_along_axis(longer.column, first, axis=1)
    out.swept[:, e] = np.take_along_axis(longer.swept, first, axis=1)
    out.winding[:, e] = np.arange(longer.value.shape[0])[:, None]
    return out


def _ties_high_one_column(pad, m, extra, lower, upper):
    """``edge_dp._one_column_window`` broken on purpose: ties go to the higher offset."""
    cur, idx = _best_offset(pad, 1, m, extra, prefer_high=True)
    lower[...] = idx == 1
    upper[...] = idx == 2
    return cur


@pytest.mark.parametrize("broken", ["edge", "one_column", "corner"])
def test_a_dp_step_broken_on_purpose_is_told_apart(monkeypatch, broken):
    cases = _cases(12)
    want = _with(monkeypatch, oracle.edge_run, oracle.one_winding, cases)
    with monkeypatch.context() as m:
        if broken == "edge":
            m.setattr(edge_dp, "_best_offset", _ties_high_best_offset)
            got = _with(m, edge_dp.edge_run, corner_dp._one_winding, cases)
        elif broken == "one_column":
            m.setattr(edge_dp, "_one_column_window", _ties_high_one_column)
            got = _with(m, edge_dp.edge_run, corner_dp._one_winding, cases)
        else:
            got = _with(m, edge_dp.edge_run, _longer_turn_one_winding, cases)
    assert got != want


def test_unbroken_reference_best_offset_matches():
    """The plain helper of the broken versions, unbroken, is ``edge_dp._best_offset`` and
    ``edge_dp._one_column_window``."""
    rng = np.random.default_rng(4)
    for w in (1, 2, 3):
        pad = np.ceil(rng.random((3, 20 + 2 * w)) * 3)
        pad[rng.random(pad.shape) < 0.2] = np.inf
        extra = np.ceil(rng.random((2 * w + 1, 20)) * 2)
        for x in (extra, None):
            cur, idx = edge_dp._best_offset(pad, w, 20, x)
            ref_cur, ref_idx = _best_offset(pad, w, 20, x, prefer_high=False)
            np.testing.assert_array_equal(cur, ref_cur)
            np.testing.assert_array_equal(idx, ref_idx)
            if w == 1:
                lower, upper = np.zeros((3, 20), np.int8), np.zeros((3, 20), bool)
                cur = edge_dp._one_column_window(pad.copy(), 20, x, lower, upper)
                np.testing.assert_array_equal(cur, ref_cur)
                np.testing.assert_array_equal(np.where(upper, 2, lower), ref_idx)


def test_work_tables_are_the_row_by_row_move_costs():
    for cm, _, _, _ in _cases(8) + [(two_edge_map(2), None, None, None)]:
        problem = prepare(cm, 2.0)
        k = np.asarray(cm.k, dtype=float)
        tables = edge_dp._work_tables(problem, EPS, cm.dalpha_step_deg)
        in_edge = (problem.junction_at[:-1] < 0) & (problem.window > 0)
        assert sorted(tables) == np.flatnonzero(in_edge).tolist()
        for i, table in tables.items():
            w, c = int(problem.window[i]), problem.cost
            want = edge_dp.work_extra(w, c[i], c[i + 1], EPS, k[i + 1] - k[i], cm.dalpha_step_deg)
            np.testing.assert_array_equal(table, want)


def test_batch_backtrack_is_each_members_backtrack():
    checked = 0
    for cm, start, goal, rng in _cases(12):
        problem = prepare(cm, 2.0)
        masks = rng.random((problem.n_k, 5, problem.n_a)) > 0.2
        for mode in ("work", "sum"):
            spec = DPSpec(mode, problem.cost, masks & problem.valid[:, None, :], eps=EPS)
            trace = run_dp(problem, spec, start)
            for b, res in enumerate(backtrack_batch(problem, trace, goal)):
                assert _key(res) == _key(backtrack(problem, trace, goal, member=b))
                checked += res is not None
    assert checked >= 40


@pytest.mark.parametrize("objective", OBJECTIVES)
def test_corners_of_many_paths_are_each_paths_own(objective):
    checked = 0
    for cm, start, goal, rng in _cases(16):
        problem = prepare(cm, 2.0)
        best = solve_objective(problem, "work", EPS, start, goal)
        if best is None:
            continue
        moved = rng.integers(-2, 3, (6, problem.n_k)) * (rng.random((6, problem.n_k)) < 0.3)
        paths = list(np.clip(best.columns + moved, 0, problem.n_a - 1)) + [best.columns]
        many = complete_corners_many(problem, paths, objective, EPS)
        for path, got in zip(paths, many, strict=True):
            assert got == oracle.complete_corners(problem, path, objective, EPS)
            checked += got is not None
    assert checked >= 16


def test_tracking_costs_on_demand_are_the_whole_array():
    rng = np.random.default_rng(2)
    t1, t2 = rng.uniform(-1, 13, 9), rng.uniform(-1, 13, (9, 3))
    cols = np.arange(12)
    for t, whole in ((t1, np.abs(cols[None, :] - t1[:, None])),
                     (t2, np.abs(cols[None, None, :] - t2[:, :, None]))):  # fmt: skip
        lazy = _TrackingCost(t, 12)
        for i in range(9):
            np.testing.assert_array_equal(lazy[i], whole[i])
        np.testing.assert_array_equal(lazy[2:7], whole[2:7])
        np.testing.assert_array_equal(lazy[0][..., 5], whole[0][..., 5])


def test_snapping_tracks_as_with_the_whole_cost_array():
    """The tracking DP with its node costs row by row gives the path of the whole array."""
    for cm, start, goal, rng in _cases(12):
        problem = prepare(cm, 2.0)
        t = rng.uniform(0, problem.n_a - 1, problem.n_k)
        whole = np.abs(np.arange(problem.n_a)[None, :] - t[:, None])
        for node in (whole, _TrackingCost(t, problem.n_a)):
            spec = DPSpec(mode="sum", node=node, mask=problem.valid)
            res = backtrack(problem, run_dp(problem, spec, start), goal)
            if node is whole:
                want = _key(res)
        assert _key(res) == want


def test_corner_minima_from_the_finite_columns_are_the_whole_rows(monkeypatch):
    """Narrow tubes (f finite on a few columns at each junction): the corner step's range
    minima from a table of those columns and the move costs made for the tubes' columns row by
    row give the paths of whole-row tables."""
    checked = 0
    for seed in range(6):
        cm = two_edge_map(seed) if seed % 2 else short_edge_map(4)
        cm.cost_mm = np.ceil(cm.cost_mm * 20) / 20  # ties
        cm.corner_cost_mm = np.ceil(cm.corner_cost_mm * 20) / 20
        start, goal = start_goal(cm)
        problem = prepare(cm, 2.0)
        rng = np.random.default_rng(seed)
        best = solve_objective(problem, "work", EPS, start, goal)
        paths = [np.clip(best.columns + rng.integers(-3, 4), 0, problem.n_a - 1) for _ in range(5)]
        for objective in ("work", "mean"):
            args = (problem, paths, objective, EPS, start, goal, None, 4.0)
            with monkeypatch.context() as m:
                m.setattr(corner_dp, "_range_min", oracle.range_min)
                m.setattr(grid, "edge_run", oracle.edge_run)
                want = [_key(r) for r in refine_in_tubes(*args)]
            got = [_key(r) for r in refine_in_tubes(*args)]
            assert got == want
            checked += sum(r is not None for r in got)
    assert checked >= 30


def test_move_costs_of_a_span_are_those_of_the_row():
    rng = np.random.default_rng(8)
    for w in (1, 2, 3):
        c0, c1 = np.ceil(rng.random(15) * 4) / 4, np.ceil(rng.random(15) * 4) / 4
        whole = edge_dp.work_extra(w, c0, c1, EPS, 0.7, 2.5)
        for j0, j1 in ((0, 15), (0, 4), (3, 9), (11, 15), (7, 7)):
            got = edge_dp.span_work_extra(w, c0, c1, EPS, 0.7, 2.5, j0, j1)
            np.testing.assert_array_equal(got, whole[:, j0:j1])
