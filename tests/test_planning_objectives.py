"""Eq. 12 (mechanical work), mean and max on hand-made paths; validity and rotation reports."""

import numpy as np
import pytest
from synthetic_maps import corner_circle, costmap_from_arrays

from rmp.errors import InputError
from rmp.planning import CornerTurn, gap, path_metrics, plan


def line_map(costs, n_a=1, step=1.0, mm_per_k=1.0):
    costs = np.asarray(costs, dtype=float)
    cost = np.repeat(costs[:, None], n_a, axis=1) if costs.ndim == 1 else costs
    n_k = cost.shape[0]
    alpha = step * np.arange(cost.shape[1])
    return costmap_from_arrays(
        cost, np.ones_like(cost, bool), np.arange(n_k, dtype=float), alpha, np.zeros(n_k), mm_per_k
    )


def test_eq12_counts_only_the_rises_plus_eps_length():
    cm = line_map([1.0, 3.0, 2.0, 5.0])
    m = path_metrics(cm, np.zeros(4), (), epsilon=0.01)
    assert m.work == pytest.approx(2.0 + 3.0 + 0.01 * 3.0)
    assert m.mean_mm == pytest.approx(11.0 / 4) and m.max_mm == 5.0


def test_eq12_length_is_measured_in_k_and_degrees():
    cost = np.array([[1.0, 1.0], [1.0, 0.5], [2.0, 0.5]])
    cm = line_map(cost, n_a=2, step=1.5, mm_per_k=1.0)
    m = path_metrics(cm, np.array([0.0, 1.5, 0.0]), (), epsilon=0.1)
    assert m.valid
    # costs 1 -> 0.5 -> 2: one rise of 1.5; two moves of sqrt(1 + 1.5^2)
    assert m.work == pytest.approx(1.5 + 0.1 * 2 * np.hypot(1.0, 1.5))


def corner_map(shift=90.0):
    """Rows 0-1 on edge 1, rows 2-3 on edge 2, one column δα = 0, step 30°."""
    alpha = np.array([0.0, 30.0])
    cost = np.array([[1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0]])
    theta = corner_circle(alpha)  # 12 samples
    ccost = 1.0 + 0.1 * ((theta % 360.0) / 30.0)  # rises in the positive sense
    cvalid = np.ones(12, bool)
    return costmap_from_arrays(
        cost,
        np.ones((4, 2), bool),
        np.arange(4.0),
        alpha,
        [0, 0, 1, 1],
        100.0,
        [shift],
        ccost[None],
        cvalid[None],
    )


def test_corner_sweep_enters_work_and_max_but_not_mean():
    cm = corner_map(90.0)
    turn = CornerTurn(junction=0, row=1, from_deg=0.0, to_deg=90.0, exit_deg=0.0, swept_deg=90.0)
    m = path_metrics(cm, np.zeros(4), [turn], epsilon=0.01)
    assert m.valid, m.violations
    # samples at 0, 30, 60, 90 deg cost 1.0, 1.1, 1.2, 1.3; then back to 1.0 on row 2
    assert m.work == pytest.approx(0.3 + 0.01 * (90.0 + 3.0))
    assert m.max_mm == pytest.approx(1.3)
    assert m.mean_mm == pytest.approx(1.0)
    assert m.rotation_deg.tolist() == [0.0, 0.0, 90.0, 90.0]
    other = CornerTurn(0, 1, 0.0, -270.0, 0.0, -270.0)  # the long way round
    mo = path_metrics(cm, np.zeros(4), [other], epsilon=0.01)
    assert mo.valid and mo.rotation_deg[-1] == -270.0
    # 0 -> 330 (cost 1.0 -> 2.1 is a rise of 1.1), then falling to 1.3 at 90
    assert mo.work == pytest.approx(1.1 + 0.01 * (270.0 + 3.0))


def test_violations_name_the_band_and_corner():
    cm = corner_map(90.0)
    cm.valid[2, 0] = False
    cm.corner_valid[0, 1] = False  # 30 deg sample
    turn = CornerTurn(0, 1, 0.0, 90.0, 0.0, 90.0)
    m = path_metrics(cm, np.array([0.0, 30.0, 0.0, 0.0]), [turn], epsilon=0.0)
    assert not m.valid
    text = " | ".join(m.violations)
    assert "invalid states at k 2 (edge 2)" in text
    assert "invalid corner turn between edge 1 and edge 2 (k 1)" in text
    assert "corner" in text and "rotation rate" not in text  # 30 deg in 1 mm*100 is fine
    cm.mm_per_k[:] = 1.0  # now 30 deg per 1 mm exceeds 2 deg/mm
    m2 = path_metrics(
        cm, np.array([0.0, 30.0, 30.0, 30.0]), [CornerTurn(0, 1, 30.0, 120.0, 30.0, 90.0)]
    )
    assert any("rotation rate above the limit at k 0-1 (edge 1)" in v for v in m2.violations)


def test_rotation_limit_is_reported():
    cm = corner_map(90.0)
    turn = CornerTurn(0, 1, 0.0, 90.0, 0.0, 90.0)
    m = path_metrics(cm, np.zeros(4), [turn], epsilon=0.0, rotation_limit_deg=45.0)
    assert not m.rotation_ok and "exceeds ±45 deg" in m.violations[-1]


def test_gap():
    assert gap(1.1, 1.0) == pytest.approx(0.1)
    assert gap(0.0, 0.0) == 0.0 and gap(1.0, 0.0) == float("inf")
    assert gap(-0.9, -1.0) == pytest.approx(0.1)


def test_bad_arguments_raise_input_error():
    cm = corner_map()
    with pytest.raises(InputError):
        plan(cm, "astar")
    with pytest.raises(InputError):
        plan(cm, "grid", "length")
    with pytest.raises(InputError):
        plan(cm, "trrt", time_limit_s=0)
    with pytest.raises(InputError):
        plan(cm, "grid", rate_deg_per_mm=0.0)
    with pytest.raises(InputError):
        path_metrics(cm, np.zeros(3), ())


def test_a_turn_ending_between_corner_samples_is_interpolated():
    """θ = b + shift between samples (shift 75° on a 30° circle): the end state's cost is linear
    between its two samples, and it is valid only when both are."""
    cm = corner_map(75.0)
    turn = CornerTurn(0, 1, 0.0, 75.0, 0.0, 75.0)  # exit b = 0 holds δα into edge 2
    m = path_metrics(cm, np.zeros(4), [turn], epsilon=0.01)
    assert m.valid, m.violations
    # samples 0, 30, 60 cost 1.0, 1.1, 1.2; the end at 75° costs 1.25; back to 1.0 on row 2
    assert m.work == pytest.approx(0.25 + 0.01 * (75.0 + 3.0))
    assert m.max_mm == pytest.approx(1.25)
    assert m.rotation_deg.tolist() == [0.0, 0.0, 75.0, 75.0]
    cm.corner_valid[0, np.flatnonzero(np.isclose(cm.corner_alpha_deg, 90.0))] = False
    bad = path_metrics(cm, np.zeros(4), [turn], epsilon=0.01)
    assert not bad.corner_ok[0]  # the far neighbour of 75° (90°) is invalid
