"""The joint values of every target of a KRL program: IK for its Status, then its Turn.

Every E6POS is taken from ``$BASE`` to the robot base frame and solved by inverse kinematics
for its Status; the Turn then picks A1..A6 among the ±360° alternatives (:func:`select_turn`).
An E6AXIS target is its own joint values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.krl.reader import KrlMotion
from rmp.resource import EndEffector, Robot, ik_for_status, pose_from_xyzabc, status_turn, tcp_pose
from rmp.tolerances import LIMIT_TOL_RAD, TURN_ZERO_RAD


@dataclass(frozen=True)
class Targets:
    """Every motion target solved (N motions).

    Attributes
    ----------
    is_pos : ndarray of bool, shape (N,)
        The target is an E6POS (else an E6AXIS).
    status, turn : ndarray of int, shape (N,)
        Programmed Status and Turn (-1: not given).
    q : ndarray, shape (N, 6)
        Joint values, rad (NaN where unsolved).
    solved : ndarray of bool, shape (N,)
    T_tcp : ndarray, shape (N, 4, 4)
        TCP frame in the robot base frame.
    turn_bad : ndarray of bool, shape (N,)
        The Turn fits no solved joint signs (or is missing).
    status_run : ndarray of int, shape (N,)
        Status the robot runs with: the programmed one of an E6POS, the solved one of an E6AXIS
        (-1: unknown).
    status_solved : ndarray of int, shape (N,)
        Status of the solved joint values (-1: unsolved).
    """

    is_pos: np.ndarray
    status: np.ndarray
    turn: np.ndarray
    q: np.ndarray
    solved: np.ndarray
    T_tcp: np.ndarray
    turn_bad: np.ndarray
    status_run: np.ndarray
    status_solved: np.ndarray


def select_turn(q, turn, q_min, q_max, q_start) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Choose every joint among ``q + 2πj`` (j = −1, 0, 1) by the programmed Turn.

    Preference: the sign the Turn bit asks for (bit i−1 set ⇔ Ai < 0) and within the limits,
    then within the limits alone (the Turn fits no valid solution), then the sign alone (the
    target is outside the limits); among equals the value nearest the previous point's.
    Joint values within :data:`~rmp.tolerances.TURN_ZERO_RAD` of 0 match either sign.

    Parameters
    ----------
    q : ndarray, shape (N, 6)
        IK solutions, rad.
    turn : ndarray of int, shape (N,)
    q_min, q_max : ndarray, shape (6,)
    q_start : ndarray, shape (6,)
        Joint values before the first point (tie-break only).

    Returns
    -------
    q_sel : ndarray, shape (N, 6)
    sign_ok : ndarray of bool, shape (N, 6)
        The chosen value has the Turn's sign.
    in_limits : ndarray of bool, shape (N, 6)
    """
    q = np.asarray(q, float)
    n = q.shape[0]
    cand = q[:, :, None] + 2 * np.pi * np.array([-1.0, 0.0, 1.0])  # (N, 6, 3)
    bits = ((np.asarray(turn, np.int64)[:, None] >> np.arange(6)) & 1).astype(bool)
    sign_ok = np.where(bits[:, :, None], cand < TURN_ZERO_RAD, cand > -TURN_ZERO_RAD)
    lim = (cand >= q_min[None, :, None] - LIMIT_TOL_RAD) & (
        cand <= q_max[None, :, None] + LIMIT_TOL_RAD
    )
    rank = np.where(sign_ok & lim, 0, np.where(lim, 1, np.where(sign_ok, 2, 3)))
    tied = rank == rank.min(axis=2, keepdims=True)  # (N, 6, 3)
    # default pick: among the tied, the one nearest the IK value itself
    pick = np.argmin(np.where(tied, np.abs(cand - q[:, :, None]), np.inf), axis=2)
    q_sel = np.take_along_axis(cand, pick[:, :, None], axis=2)[:, :, 0]
    ambiguous = tied.sum(axis=2) > 1
    if np.any(ambiguous):  # rare: ranges wider than 360°: nearest the previous point
        for i, j in zip(*np.nonzero(ambiguous), strict=True):
            prev = q_start[j] if i == 0 else q_sel[i - 1, j]
            d = np.where(tied[i, j], np.abs(cand[i, j] - prev), np.inf)
            pick[i, j] = int(np.argmin(d))
            q_sel[i, j] = cand[i, j, pick[i, j]]
    idx = pick[:, :, None]
    return (
        q_sel,
        np.take_along_axis(sign_ok, idx, axis=2)[:, :, 0] if n else np.zeros((0, 6), bool),
        np.take_along_axis(lim, idx, axis=2)[:, :, 0] if n else np.zeros((0, 6), bool),
    )


def _ik_by_status(robot: Robot, T_flange: np.ndarray, status: np.ndarray):
    """IK of flange frames (M, 4, 4), each for its Status (M,): q (M, 6) and ok (M,)."""
    q = np.full((status.size, 6), np.nan)
    ok = np.zeros(status.size, bool)
    for s in np.unique(status):
        if s < 0:
            continue
        sel = status == s
        qs, oks = ik_for_status(robot, T_flange[sel], int(s))
        q[sel] = np.asarray(qs, float)
        ok[sel] = np.asarray(oks, bool) & np.all(np.isfinite(qs), axis=-1)
    return q, ok


def solve_targets(
    motions: list[KrlMotion], robot: Robot, ee: EndEffector, T_base_krlbase: np.ndarray
) -> Targets:
    """Joint values and TCP frames of every motion target, in program order.

    E6POS: ``T_base_tcp = T_base_krlbase · pose(X..C)``, IK of ``T_base_tcp · T_flange_tcp⁻¹``
    for the Status, then :func:`select_turn` (tie-break: the previous point, the first one
    after an E6AXIS start or the robot's home).
    """
    n = len(motions)
    is_pos = np.array([m.target == "E6POS" for m in motions], bool)
    values = np.array([m.values for m in motions], float).reshape(n, 6)
    status = np.array([-1 if m.status is None else m.status for m in motions], np.int64)
    turn = np.array([-1 if m.turn is None else m.turn for m in motions], np.int64)
    q, solved, T_tcp = np.full((n, 6), np.nan), np.zeros(n, bool), np.full((n, 4, 4), np.nan)
    turn_bad = np.zeros(n, bool)
    axis = ~is_pos
    if np.any(axis):
        q[axis], solved[axis] = np.radians(values[axis]), True
        T_tcp[axis] = tcp_pose(robot, ee, q[axis])
    pos = np.flatnonzero(is_pos)
    if pos.size:
        T_tcp[pos] = T_base_krlbase @ pose_from_xyzabc(values[pos])
        T_flange = T_tcp[pos] @ np.linalg.inv(np.asarray(ee.T_flange_tcp, float))
        q_ik, ok_ik = _ik_by_status(robot, T_flange, status[pos])
        solved[pos] = ok_ik
        good = pos[ok_ik]
        q_start = q[0] if n and not is_pos[0] else np.asarray(robot.home, float)
        q_min, q_max = np.asarray(robot.q_min, float), np.asarray(robot.q_max, float)
        q_sel, sign_ok, _ = select_turn(
            np.nan_to_num(q_ik[ok_ik]), np.where(turn[good] < 0, 0, turn[good]), q_min, q_max,
            np.nan_to_num(q_start),
        )  # fmt: skip
        q[good] = q_sel
        turn_bad[good] = ~np.all(sign_ok, axis=1) | (turn[good] < 0)
    status_solved = np.full(n, -1, np.int64)
    if np.any(solved):
        status_solved[solved] = np.asarray(status_turn(robot, q[solved])[0], np.int64)
    status_run = np.where(is_pos, status, status_solved)
    return Targets(is_pos, status, turn, q, solved, T_tcp, turn_bad, status_run, status_solved)
