"""The joint-speed layer's row steps: the per-row shortcut of
:func:`rmp.resource.timing.row_steps_too_fast` decides every step as
:func:`rmp.resource.timing.lin_joint_speeds` does on the flattened motions (its oracle)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PAPER_JOB

from rmp.job import load_job
from rmp.resource import ik_for_status
from rmp.resource.rotations import wrap_angle
from rmp.resource.timing import lin_joint_speeds, row_steps_too_fast
from rmp.rmpspace import RmpSpace
from rmp.rmpspace.build import WRIST_TURNS


@pytest.fixture(scope="module")
def rows():
    """Frames of 30 map rows around a corner of paper_square (every 7th k, every 5°) and their
    Status-2 joint values."""
    job = load_job(PAPER_JOB)
    space = RmpSpace.from_job(job)
    k = np.linspace(0.0, float(space.k_max), 30)
    T = space.grid_transform(k, np.arange(-90.0, 90.1, 5.0))
    q, _ = ik_for_status(job.cell.robot, T @ np.linalg.inv(job.cell.end_effector.T_flange_tcp), 2)
    dq = q[1:] - q[:-1]
    dq[..., WRIST_TURNS] = wrap_angle(dq[..., WRIST_TURNS])
    return T, dq


def _oracle(T, dq, v, ori, qdot_max):
    speed = lin_joint_speeds(
        T[:-1].reshape(-1, 4, 4), T[1:].reshape(-1, 4, 4), dq.reshape(-1, 6), v, ori, ori
    )
    with np.errstate(invalid="ignore"):
        return np.any(speed > qdot_max, axis=-1).reshape(dq.shape[:2])


@pytest.mark.parametrize("scale", [10.0, 1.0, 0.3, 0.1, 0.03])
def test_row_steps_decide_as_lin_joint_speeds(rows, scale):
    T, dq = rows
    qdot_max = np.full(6, scale)  # from none to nearly all steps too fast
    fast = row_steps_too_fast(T, dq, 50.0, 30.0, 30.0, qdot_max)
    expected = _oracle(T, dq, 50.0, 30.0, qdot_max)
    assert fast is not None
    np.testing.assert_array_equal(fast, expected)


def test_some_steps_are_decided_by_their_turn_about_the_tool_axis(rows):
    """At a slow orientation speed the turn about the tool axis sets the time of some steps:
    the exact second pass, not the row bound, decides them."""
    T, dq = rows
    qdot_max = np.full(6, 0.3)
    slow = _oracle(T, dq, 50.0, 0.5, qdot_max)
    assert slow.sum() != _oracle(T, dq, 50.0, 1e9, qdot_max).sum()
    np.testing.assert_array_equal(row_steps_too_fast(T, dq, 50.0, 0.5, 0.5, qdot_max), slow)


def test_rows_not_sharing_axis_and_position_are_refused(rows):
    T, dq = rows
    moved = T.copy()
    moved[3, 5, 0, 3] += 1e-9
    assert row_steps_too_fast(moved, dq, 50.0, 30.0, 30.0, np.ones(6)) is None
