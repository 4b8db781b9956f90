"""The shared numeric tables of the planners against direct computation: range extrema, prefix
sums, corner-circle interpolation and angle wrapping."""

import numpy as np
import pytest

from rmp.planning.angles import wrap_deg
from rmp.planning.corner_interpolation import on_corner_circle
from rmp.planning.prefix_sums import prefix_sum, variations
from rmp.planning.range_extremum import SparseTable, range_queries


def all_ranges(n):
    lo, hi = np.triu_indices(n)
    return lo.astype(np.int64), hi.astype(np.int64)


@pytest.mark.parametrize("n", [1, 2, 7, 16, 33])
def test_sparse_table_extrema_equal_a_scan_of_every_range(n):
    rng = np.random.default_rng(n)
    values = rng.integers(0, 4, (3, n)).astype(float)  # few levels: many ties
    lo, hi = all_ranges(n)
    q = range_queries(lo, hi)
    for kind, scan in (("min", np.min), ("max", np.max)):
        got = SparseTable(values, kind).extremum(q)
        want = np.array(
            [[scan(row[a : b + 1]) for a, b in zip(lo, hi, strict=True)] for row in values]
        )
        assert np.array_equal(got, want)
        got_1d = SparseTable(values[0], kind).extremum(q)
        assert np.array_equal(got_1d, want[0])


@pytest.mark.parametrize("prefer", ["low", "high"])
def test_sparse_table_argmin_breaks_ties_by_preference(prefer):
    rng = np.random.default_rng(1)
    values = rng.integers(0, 3, (4, 21)).astype(float)
    lo, hi = all_ranges(21)
    vals, idx = SparseTable(values, "min", prefer, with_index=True).arg_extremum(
        range_queries(lo, hi)
    )
    for r, row in enumerate(values):
        for n, (a, b) in enumerate(zip(lo, hi, strict=True)):
            at = a + np.flatnonzero(row[a : b + 1] == row[a : b + 1].min())
            assert vals[r, n] == row[a : b + 1].min()
            assert idx[r, n] == (at[0] if prefer == "low" else at[-1])


def test_prefix_sums_give_every_range_sum():
    rng = np.random.default_rng(2)
    bad = rng.uniform(size=(2, 40)) < 0.3
    s = prefix_sum(bad)
    assert s.shape == (2, 41) and s.dtype == np.int64 and np.all(s[:, 0] == 0)
    lo, hi = all_ranges(41)
    assert np.array_equal(
        s[:, hi] - s[:, lo], [[r[a:b].sum() for a, b in zip(lo, hi, strict=True)] for r in bad]
    )


def test_variations_split_every_cost_change_into_rise_and_fall():
    rng = np.random.default_rng(3)
    c = rng.uniform(0.0, 1.0, 50)
    var = variations(c)
    lo, hi = all_ranges(50)
    rises = [np.maximum(np.diff(c[a : b + 1]), 0.0).sum() for a, b in zip(lo, hi, strict=True)]
    assert np.allclose(var.up[hi] - var.up[lo], rises, rtol=0, atol=1e-12)
    # rises minus falls telescope to the net change
    assert np.allclose((var.up - var.down), c - c[0], rtol=0, atol=1e-12)


def test_corner_circle_interpolation_is_linear_and_periodic():
    rng = np.random.default_rng(4)
    n_c = 12
    cost = rng.uniform(0.0, 1.0, n_c)
    valid = rng.uniform(size=n_c) < 0.7
    pos = rng.uniform(-2 * n_c, 2 * n_c, 500)
    pos[:20] = np.rint(pos[:20])  # some exactly on samples
    c, ok = on_corner_circle(cost, valid, pos, 1e-9)
    ring = np.concatenate([cost, cost[:1]])
    u = np.mod(pos, n_c)
    assert np.allclose(c, np.interp(u, np.arange(n_c + 1), ring), rtol=0, atol=1e-12)
    q = np.floor(u + 1e-9).astype(int) % n_c
    on = np.abs(u - np.rint(u)) <= 1e-9
    assert np.array_equal(ok, valid[q] & (on | valid[(q + 1) % n_c]))


def test_wrap_deg_is_congruent_and_in_range():
    a = np.linspace(-1000.0, 1000.0, 2001)
    w = wrap_deg(a)
    assert np.all((w >= -180.0) & (w < 180.0))
    assert np.allclose(np.mod(w - a, 360.0) % 360.0, 0.0, atol=1e-9)
    assert isinstance(wrap_deg(190.0), float) and wrap_deg(190.0) == -170.0
