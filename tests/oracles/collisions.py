"""The whole-motion collision check as it was first written: every move sampled on its own,
one IK call per LIN (:mod:`rmp.motion.collisions` does all moves at once). Test oracle."""

from __future__ import annotations

import numpy as np

from rmp.motion.collisions import MAX_SAMPLES, MIN_STEP_MM, first_hit_of_samples
from rmp.resource import ik_for_status, invert_pose, status_turn
from rmp.resource.collision import CollisionScene, joint_reach
from rmp.resource.rotations import rot_axis
from rmp.tolerances import ZERO_ROTATION_RAD


def _rotation_between(Ra: np.ndarray, Rb: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Rotations (S, 3, 3) a fraction ``s (S,)`` along the shortest rotation Ra → Rb."""
    M = Ra.T @ Rb
    angle = np.arccos(np.clip((np.trace(M) - 1.0) / 2.0, -1.0, 1.0))
    axis = np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    if angle < ZERO_ROTATION_RAD or np.linalg.norm(axis) < ZERO_ROTATION_RAD:
        return np.broadcast_to(Ra, (len(s), 3, 3)).copy()
    return Ra @ rot_axis(axis / np.linalg.norm(axis), angle * s)


def _joint_samples(qa, qb, rho, step) -> np.ndarray:
    """Joint-space samples (S, 6) after ``qa`` up to and including ``qb``."""
    n = int(np.clip(np.ceil(np.abs(qb - qa) @ rho / step), 1, MAX_SAMPLES))
    s = np.arange(1, n + 1)[:, None] / n
    return qa + s * (qb - qa)


def _lin_samples(scene, T_tcp_flange, qa, qb, Ta, Tb, rho, step) -> np.ndarray:
    """Samples (S, 6) of a LIN Ta → Tb (TCP frames) ending in joints ``qb``."""
    reach = float(np.max(np.linalg.norm(scene.half, axis=1))) + 1000.0
    turn = np.arccos(np.clip((np.trace(Ta[:3, :3].T @ Tb[:3, :3]) - 1.0) / 2.0, -1.0, 1.0))
    cart = np.linalg.norm(Tb[:3, 3] - Ta[:3, 3]) + turn * reach
    n = int(np.clip(np.ceil(max(cart, np.abs(qb - qa) @ rho) / step), 1, MAX_SAMPLES))
    s = np.arange(1, n + 1) / n
    T = np.zeros((n, 4, 4))
    T[:, :3, :3] = _rotation_between(Ta[:3, :3], Tb[:3, :3], s)
    T[:, :3, 3] = Ta[:3, 3] + s[:, None] * (Tb[:3, 3] - Ta[:3, 3])
    T[:, 3, 3] = 1.0
    status, _ = status_turn(scene.robot, qb)
    q, ok = ik_for_status(scene.robot, T @ T_tcp_flange, int(status))
    if not np.all(ok):
        return _joint_samples(qa, qb, rho, step)
    q = qa + s[:, None] * (qb - qa) + _wrap(q - (qa + s[:, None] * (qb - qa)))
    chain = np.concatenate([qa[None], q])
    parts = [_joint_samples(chain[i], chain[i + 1], rho, step) for i in range(n)]
    return np.concatenate(parts)


def _wrap(dq: np.ndarray) -> np.ndarray:
    return (dq + np.pi) % (2.0 * np.pi) - np.pi


def move_samples(scene, T_flange_tcp, q_home, q, T_tcp, commands):
    """Joint samples of home → targets → home: (S, 6) and the move of each sample (S,) (the
    target index; ``len(q)`` for the move home at the end); ``commands (N,)`` "PTP"/"LIN"."""
    rho = joint_reach(scene)
    step = max(scene.clearance_mm, MIN_STEP_MM)
    T_tcp_flange = invert_pose(np.asarray(T_flange_tcp, float))
    out, moves = [], []
    prev_q, prev_T = np.asarray(q_home, float), None
    for i in range(len(q)):
        if commands[i] == "LIN" and prev_T is not None:
            part = _lin_samples(scene, T_tcp_flange, prev_q, q[i], prev_T, T_tcp[i], rho, step)
        else:
            part = _joint_samples(prev_q, q[i], rho, step)
        out.append(part)
        moves.append(np.full(len(part), i))
        prev_q, prev_T = q[i], T_tcp[i]
    home = _joint_samples(prev_q, np.asarray(q_home, float), rho, step)
    out.append(home)
    moves.append(np.full(len(home), len(q)))
    return np.concatenate(out), np.concatenate(moves)


def first_move_hit(scene: CollisionScene, T_flange_tcp, q_home, q, T_tcp, commands):
    """The first collision along the moves (:class:`MoveHit`), None when all are clear."""
    if scene.empty:
        return None
    samples, moves = move_samples(scene, T_flange_tcp, q_home, q, T_tcp, commands)
    return first_hit_of_samples(scene, samples, moves, len(q))
