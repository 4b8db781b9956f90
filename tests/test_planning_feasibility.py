"""Infeasible maps name the blocking band; the baseline reports invalidity without raising."""

import numpy as np
import pytest
from synthetic_maps import synthetic_costmap

from rmp import _ompl
from rmp.errors import InfeasibleTaskError
from rmp.planning import PlannerGaveUp, find_blocking, plan


@pytest.fixture
def open_map(two_edge_map):
    """The 2-edge map without invalid blobs."""
    return two_edge_map(4, n_blobs=0)


def test_fully_invalid_band_is_named_by_every_planner(open_map):
    cm = open_map
    cm.valid[60:66] = False  # k 120-130 on edge 2 (50 rows per 100 path units)
    b = find_blocking(cm)
    assert (b.first_row, b.last_row, b.edge) == (60, 65, 1)
    assert b.message() == "no feasible path: no valid tool rotation at k 120-130 (edge 2)"
    for planner in ("grid", "trrt") if _ompl.AVAILABLE else ("grid",):
        with pytest.raises(InfeasibleTaskError, match=r"k 120-130 \(edge 2\)"):
            plan(cm, planner, time_limit_s=0.2)


def test_a_trrt_miss_is_told_apart_from_an_infeasible_task(open_map):
    cm = open_map
    with pytest.raises(PlannerGaveUp, match=r"a feasible path exists"):
        plan(cm, "trrt", time_limit_s=1e-9)  # no time for a tree: the grid would find a path
    cm.valid[60:66] = False
    with pytest.raises(InfeasibleTaskError) as blocked:
        plan(cm, "trrt", time_limit_s=1e-9)
    assert not isinstance(blocked.value, PlannerGaveUp)
    assert blocked.value.message == find_blocking(cm).message()


def test_rate_limit_blocking_is_explained(open_map):
    cm = open_map
    cm.valid[:, :] = True
    cm.valid[20:, :40] = False  # at k 40 the valid region jumps far beyond the rate limit
    cm.valid[:20, 20:] = False
    b = find_blocking(cm)
    assert b is not None and b.first_row == 20 and "2 deg/mm" in b.reason
    assert find_blocking(cm, rate_deg_per_mm=50.0) is None


def test_blocked_corner_is_explained(open_map):
    cm = open_map
    cm.corner_valid[:] = False
    b = find_blocking(cm)
    assert b.first_row == int(cm.junction_rows[0]) + 1 and "corner turn" in b.reason


def test_feasible_map_has_no_blocking(open_map):
    assert find_blocking(open_map) is None


def test_baseline_reports_invalid_states_without_raising(open_map):
    cm = open_map
    col0 = int(np.flatnonzero(cm.dalpha_deg == 0.0)[0])
    cm.valid[30:35, col0] = False
    p = plan(cm, "none", "work")
    assert not p.valid and p.planner == "none"
    assert p.invalid_rows.tolist() == [30, 31, 32, 33, 34]
    assert "invalid states at k 60-68 (edge 1)" in p.violations
    assert np.all(p.dalpha_deg == 0.0) and np.isfinite(p.mean_mm) and np.isfinite(p.work)
    # the corner turns by the shift (90 deg) in the valid, cheaper sense
    assert abs(p.corners[0].swept_deg) in (90.0, 270.0)
    assert p.rotation_deg[-1] == p.corners[0].swept_deg


def test_baseline_outside_the_range_is_invalid_everywhere():
    cm = synthetic_costmap(
        n_edges=1,
        rows_per_edge=20,
        n_alpha=31,
        dalpha_min_deg=10.0,
        dalpha_max_deg=40.0,
        n_blobs=0,
        seed=1,
    )
    p = plan(cm, "none", "max")
    assert not p.valid and p.invalid_rows.size == cm.n_k


def test_blocking_inside_a_run_of_constant_rotation(open_map):
    """Below one column per row the rotation can only stay constant: a valid region that moves
    by one column in mid-edge blocks exactly at the row where it moves."""
    cm = open_map
    cm.valid[:, :] = True
    cm.valid[:33, 31:] = False  # rows 0-32 valid in columns 0-30
    cm.valid[33:, :31] = False  # from row 33 (k 66, edge 1) only in columns 31-60
    slow = 0.2  # 0.2 deg/mm x 1.72 mm per row = 0.344 deg per row < the 1 deg step
    b = find_blocking(cm, rate_deg_per_mm=slow)
    assert (b.first_row, b.edge) == (33, 0) and "0.2 deg/mm" in b.reason
    with pytest.raises(InfeasibleTaskError, match=r"at k 66 \(edge 1\)"):
        plan(cm, "grid", rate_deg_per_mm=slow)
    assert find_blocking(cm) is None  # 3.44 deg per row at 2 deg/mm steps over
