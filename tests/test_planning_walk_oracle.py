"""The evaluator's walk through all corners at once (``objectives._walk``) against the plain
walk corner by corner (each corner's samples by ``objectives._sweep_samples``, the one-corner
sweep the batch replaces in the walk): the same state sequence, so the same numbers to the
bit."""

import numpy as np
import pytest
from synthetic_maps import random_costmap, short_edge_map, synthetic_costmap

from rmp.planning import objectives
from rmp.planning.angles import wrap_deg
from rmp.planning.objectives import _Walk, best_turn, path_metrics
from rmp.planning.path import CornerTurn
from rmp.tolerances import PATH_CHECK_DEG


def _plain_walk(cm, a, row_cost, corners):
    """The walk corner by corner: rows of an edge, the corner's samples, the next edge."""
    k = np.asarray(cm.k, dtype=float)
    shifts = np.asarray(cm.corner_shift_deg, dtype=float)
    move = np.diff(a)
    increments = move.copy()
    corner_ok = np.ones(len(corners), dtype=bool)
    corner_swept = np.zeros(len(corners))
    seq_cost, seq_len, start = [], [], 0
    for n, turn in enumerate(corners):
        i = turn.row
        lead = (
            0.0
            if start == 0
            else np.hypot(k[start] - k[start - 1], a[start] - corners[n - 1].exit_deg)
        )
        seq_cost.append(row_cost[start : i + 1])
        seq_len.append(np.concatenate([[lead], np.hypot(np.diff(k[start : i + 1]), move[start:i])]))
        c, ok, ang = objectives._sweep_samples(cm, n, turn.from_deg, turn.swept_deg)
        seq_cost.append(c)
        seq_len.append(np.concatenate([[0.0], np.abs(np.diff(ang))]))
        consistent = (
            abs(turn.from_deg - a[i]) <= PATH_CHECK_DEG
            and abs(turn.to_deg - turn.from_deg - turn.swept_deg) <= PATH_CHECK_DEG
            and abs(wrap_deg(turn.to_deg - shifts[n] - turn.exit_deg)) <= PATH_CHECK_DEG
        )
        corner_ok[n] = consistent and bool(ok.all())
        move[i] = a[i + 1] - turn.exit_deg
        increments[i] = turn.swept_deg + move[i]
        corner_swept[n] = turn.swept_deg
        start = i + 1
    lead = 0.0 if start == 0 else np.hypot(k[start] - k[start - 1], move[start - 1])
    seq_cost.append(row_cost[start:])
    seq_len.append(np.concatenate([[lead], np.hypot(np.diff(k[start:]), move[start:])]))
    length = float(np.concatenate(seq_len).sum())
    return _Walk(np.concatenate(seq_cost), length, move, increments, corner_ok, corner_swept)


def _paths(cm, rng, n):
    """Random paths: grid and off-grid rows; best, random, zero and over-full turns, some
    inconsistent with their rows."""
    alpha = np.asarray(cm.dalpha_deg, dtype=float)
    jr = np.asarray(cm.junction_rows)
    c_step = 360.0 / np.asarray(cm.corner_alpha_deg).shape[0]
    for m in range(n):
        a = alpha[rng.integers(0, alpha.shape[0], cm.n_k)]
        if m % 2:
            a = a + rng.uniform(-0.5, 0.5, cm.n_k) * cm.dalpha_step_deg
        turns = []
        for jj, row in enumerate(jr.tolist()):
            kind = rng.integers(0, 5)
            if kind == 0:
                turns.append(best_turn(cm, jj, float(a[row]), float(a[row + 1])))
                continue
            swept = {1: 0.0, 2: c_step * rng.integers(-14, 15), 3: rng.uniform(-400.0, 400.0),
                     4: rng.uniform(-180.0, 180.0)}[int(kind)]  # fmt: skip
            start = float(a[row]) + (0.0 if m % 3 else rng.uniform(-1.0, 1.0))
            exit_deg = (
                float(a[row + 1])
                if kind != 4
                else wrap_deg(start + swept - cm.corner_shift_deg[jj])
            )
            turns.append(CornerTurn.turning(jj, row, start, swept, exit_deg))
        yield a, turns


MAPS = [
    random_costmap(0),
    random_costmap(1, edges=(0, 1, 2, 2, 3, 3, 3, 4)),  # an edge of one row
    random_costmap(2, edges=(0, 0, 0, 0)),  # no corner
    synthetic_costmap(n_edges=4, seed=1),
    short_edge_map(),
]


def _same(x, y) -> bool:
    x, y = np.asarray(x), np.asarray(y)
    return x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()


@pytest.mark.parametrize("cm", MAPS)
def test_the_walk_of_all_corners_at_once_is_the_plain_walk(cm, monkeypatch):
    rng = np.random.default_rng(7)
    seen = set()
    for a, turns in _paths(cm, rng, 24):
        fast = path_metrics(cm, a, turns, 0.01, 2.0, 500.0)
        row_cost = fast.cost_mm
        w1, w2 = (
            objectives._walk(cm, a, row_cost, tuple(turns)),
            _plain_walk(cm, a, row_cost, tuple(turns)),
        )
        for field in ("seq_cost", "move", "increments", "corner_ok", "corner_swept"):
            assert _same(getattr(w1, field), getattr(w2, field)), field
        assert w1.length == w2.length
        seen.update(w1.corner_ok.tolist())
        with monkeypatch.context() as mp:
            mp.setattr(objectives, "_walk", _plain_walk)
            plain = path_metrics(cm, a, turns, 0.01, 2.0, 500.0)
        assert (fast.work, fast.violations) == (plain.work, plain.violations)
        assert fast.mean_mm == plain.mean_mm or (np.isnan(fast.mean_mm) and np.isnan(plain.mean_mm))
        assert fast.max_mm == plain.max_mm or (np.isnan(fast.max_mm) and np.isnan(plain.max_mm))
        assert _same(fast.rotation_deg, plain.rotation_deg)
        assert _same(fast.corner_rotation_deg, plain.corner_rotation_deg)
    assert seen == ({True, False} if cm.junction_rows.size else set())  # both kinds of turn


def test_the_oracle_sees_a_walk_that_drops_the_last_corner_sample(monkeypatch):
    cm = random_costmap(0)
    real = objectives._all_sweep_samples

    def short(cm_, from_deg, swept):
        c, ok, ang, first = real(cm_, from_deg, swept)
        c = c.copy()
        c[-1] = c[-2] if c.shape[0] > 1 else c[-1]  # the end of the last turn misread
        return c, ok, ang, first

    monkeypatch.setattr(objectives, "_all_sweep_samples", short)
    rng = np.random.default_rng(3)
    differ = 0
    for a, turns in _paths(cm, rng, 12):
        row_cost = path_metrics(cm, a, turns, 0.01).cost_mm
        w1, w2 = (
            objectives._walk(cm, a, row_cost, tuple(turns)),
            _plain_walk(cm, a, row_cost, tuple(turns)),
        )
        differ += not _same(w1.seq_cost, w2.seq_cost)
    assert differ > 0
