"""The cost map's faster layers give the bits of the direct formulations they replace: the joint
limits judged on a chunk's columns, the chain writing into given arrays, the row-step speed
test, the anchors spread by broadcasting and the verdicts inherited at the open states only."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PAPER_JOB

from rmp.job import load_job
from rmp.resource import evaluate_tcp_poses, within_limits
from rmp.resource.inverse import within_limits_columns
from rmp.resource.kernels.soa import Vec3, mat_vec, weighted_sum
from rmp.resource.timing import _any_over_joints, _row_speeds
from rmp.rmpspace import RmpSpace
from rmp.rmpspace.collision import COARSE, _against_anchors, _any_body, _inherit


def _bits(a) -> bytes:
    return np.ascontiguousarray(a).tobytes()


@pytest.fixture(scope="module")
def paper():
    job = load_job(PAPER_JOB)
    space = RmpSpace.from_job(job)
    k = np.linspace(0.0, space.k_max, 29)
    T = space.grid_transform(k, np.linspace(space.dalpha_min_deg, space.dalpha_max_deg, 41))
    T = T.reshape(-1, 4, 4).copy()
    T[::9, 0, 3] += 4000.0  # out of reach
    return job, T


def test_limits_on_columns_are_within_limits(paper):
    job, _ = paper
    robot = job.cell.robot
    rng = np.random.default_rng(3)
    q = rng.uniform(robot.q_min - 0.3, robot.q_max + 0.3, size=(5000, 6))
    q[::7, 2] = robot.q_max[2] + 1e-9  # on the tolerance: inside
    q[::11, 4] = robot.q_min[4] - 2e-9  # beyond it: outside
    q[::13, 1] = np.nan
    ok = rng.random(5000) < 0.9
    fast = within_limits_columns(robot, [q[:, i] for i in range(6)], ok)
    assert np.array_equal(fast, ok & within_limits(robot, q))
    assert fast.any() and not fast.all()


@pytest.mark.parametrize("status", [0, 2, 5])
def test_chain_into_given_arrays_is_the_same_bits(paper, status):
    job, T = paper
    cell = job.cell
    force = np.broadcast_to([30.0, -80.0, 120.0], (len(T), 3))
    args = (cell.robot, cell.end_effector, T, force, cell.gravity_base_mm_s2, status)
    ref = evaluate_tcp_poses(*args, loads=False)
    dx, cost = np.full((len(T), 3), 7.0), np.full(len(T), 7.0)
    got = evaluate_tcp_poses(*args, loads=False, out=(dx, cost))
    assert np.shares_memory(got.dx_mm, dx) and np.shares_memory(got.cost_mm, cost)
    for name in ("q", "ok", "within_limits", "dx_mm", "cost_mm"):
        assert _bits(getattr(got, name)) == _bits(getattr(ref, name)), name
    assert (~ref.ok).any()  # NaN written into the given arrays where unreachable
    assert np.isnan(cost[~ref.ok]).all()


def test_constant_rows_as_floats_are_the_same_bits():
    rng = np.random.default_rng(5)
    v = Vec3(*(rng.normal(size=1000) for _ in range(3)))
    m = np.array([[0.0, -1.0, 2.5], [1e-17, 0.0, 0.0], [-3.0, 0.5, 1.0]])
    direct = [m[i, 0] * v.x + m[i, 1] * v.y + m[i, 2] * v.z for i in range(3)]
    got = mat_vec(m, v)
    assert _bits(got[0]) == _bits(-1.0 * v.y + 2.5 * v.z)  # the zero term skipped
    assert _bits(got[1]) == _bits(1e-17 * v.x)
    assert _bits(got[2]) == _bits(direct[2])
    assert _bits(weighted_sum(tuple(m[2]), v)) == _bits(direct[2])
    assert weighted_sum((0.0, 0.0, 0.0), v) == 0.0


def test_row_step_speed_test_is_numpy_any():
    rng = np.random.default_rng(11)
    dq = rng.normal(scale=0.02, size=(17, 23, 6))
    dq[3, 4] = 0.0
    dq[5, 6, 2] = np.nan
    t_row = rng.uniform(0.0, 0.05, 17)
    t_row[2] = 0.0
    qdot_max = np.array([1.0, 0.8, 0.9, 2.0, 2.0, 3.0])
    with np.errstate(divide="ignore", invalid="ignore"):
        ref = np.any(np.abs(dq) / t_row[:, None, None] > qdot_max, axis=-1)
        got = _any_over_joints(_row_speeds(dq, t_row) > qdot_max)
    assert got.dtype == bool and np.array_equal(got, ref)
    assert ref.any() and not ref.all()


def _spread(anchored, row_stride, shape):
    """The spread of the anchors by two repeats (the replaced formulation)."""
    rows = np.repeat(anchored, row_stride, axis=0)[: shape[0]]
    return np.repeat(rows, COARSE, axis=1)[:, : shape[1]]


@pytest.mark.parametrize(
    "shape, row_stride", [((17, 23), 4), ((16, 24), 4), ((5, 9), 1), ((3, 2), 4)]
)
def test_anchors_broadcast_over_cells_are_the_spread(shape, row_stride):
    rng = np.random.default_rng(sum(shape))
    n_ar, n_ac = -(-shape[0] // row_stride), -(-shape[1] // COARSE)
    values = rng.normal(size=shape + (6,))
    anchored = rng.normal(size=(n_ar, n_ac, 6))
    anchored[0, 0, 1] = -np.inf
    for op, dtype in ((np.subtract, float), (np.less, bool)):
        ref = op(values, _spread(anchored, row_stride, shape))
        got = _against_anchors(op, values, anchored, row_stride, dtype)
        assert got.dtype == ref.dtype and _bits(got) == _bits(ref)


def _inherit_everywhere(pair, tested, shape, row_stride):
    """The verdicts of the coarse cells at every state (the replaced formulation)."""

    def corner_indices(n, stride):
        i = np.arange(n)
        lo = (i // stride) * stride
        return lo, np.minimum(lo + stride, n - 1)

    r_lo, r_hi = corner_indices(shape[0], row_stride)
    c_lo, c_hi = corner_indices(shape[1], COARSE)
    corners = [pair[np.ix_(r, c)] for r in (r_lo, r_hi) for c in (c_lo, c_hi)]
    done = [tested[np.ix_(r, c)] for r in (r_lo, r_hi) for c in (c_lo, c_hi)]
    hit = [p >= 0 for p in corners]
    agree = np.all(done, axis=0) & (np.all(hit, axis=0) | ~np.any(hit, axis=0))
    return agree, corners[0]


@pytest.mark.parametrize("row_stride", [1, 4])
def test_inherited_verdicts_at_open_states_are_those_of_the_whole_grid(row_stride):
    rng = np.random.default_rng(row_stride)
    shape = (19, 26)
    pair = np.where(rng.random(shape) < 0.3, rng.integers(0, 5, shape), -1)
    tested = rng.random(shape) < 0.8
    open_ = np.flatnonzero(rng.random(shape) < 0.5)
    agree, verdict = _inherit(pair, tested, open_, shape, row_stride)
    ref_agree, ref_verdict = _inherit_everywhere(pair, tested, shape, row_stride)
    assert np.array_equal(agree, ref_agree.flat[open_])
    assert np.array_equal(verdict, ref_verdict.flat[open_])
    assert agree.any() and not agree.all()


def test_any_body_is_numpy_any():
    rng = np.random.default_rng(2)
    for b in (1, 2, 7):
        near = rng.random((9, 11, b)) < 0.2
        assert np.array_equal(_any_body(near), near.any(axis=-1))
