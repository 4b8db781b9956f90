"""The Status choice counts, per KUKA Status, the sampled states within the joint limits and the
wrist margin from the IK alone; the oracle is the map's own state-cost chain on the same poses,
whose limit and wrist layers must give the same counts (and the same joint values, bit for bit).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import JOBS, SHIPPED_JOBS

from rmp.job import load_job
from rmp.resource import ik_tcp_for_status
from rmp.rmpspace import GridSpec, RmpSpace, grid_axes
from rmp.rmpspace.build import _evaluate, grid_forces, status_counts, status_sample


def _chain_counts(job, space, k, dalpha, margin_deg):
    """The counts and joint values through the whole state-cost chain (with the process force)."""
    ki, ai, T = status_sample(space, k, dalpha)
    force = grid_forces(job, space, k[ki], T.reshape(len(ki), len(ai), 4, 4)).reshape(-1, 3)
    counts, qs = [], []
    for status in range(8):
        _, _, _, limits, wrist, q = _evaluate(job, T, force, status, np.deg2rad(margin_deg))
        counts.append(int(np.count_nonzero(limits & wrist)))
        qs.append(q)
    return counts, qs, T


@pytest.mark.parametrize("name", SHIPPED_JOBS)
def test_status_counts_equal_the_chains_limit_and_wrist_layers(name):
    job = load_job(JOBS / name / "job.aml")
    space = RmpSpace.from_job(job)
    grid = GridSpec()
    k, dalpha = grid_axes(space, grid, job.path)
    expected, qs, T = _chain_counts(job, space, k, dalpha, grid.wrist_margin_deg)
    assert status_counts(job, T, grid.wrist_margin_deg) == expected
    assert max(expected) > 0 and len(set(expected)) > 1  # the choice decides something
    for status, q_chain in enumerate(qs):
        q, _ = ik_tcp_for_status(job.cell.robot, job.cell.end_effector, T, status)
        assert np.array_equal(q.view(np.int64), q_chain.view(np.int64))  # NaN where unreachable


def test_a_wider_wrist_margin_counts_fewer_states():
    job = load_job(JOBS / "paper_square" / "job.aml")
    space = RmpSpace.from_job(job)
    k, dalpha = grid_axes(space, GridSpec(), job.path)
    T = status_sample(space, k, dalpha)[2]
    narrow, wide = status_counts(job, T, 5.0), status_counts(job, T, 60.0)
    assert all(w <= n for w, n in zip(wide, narrow, strict=True)) and sum(wide) < sum(narrow)
