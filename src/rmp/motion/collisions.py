"""Collisions along the whole motion: home → approach (PTP), every LIN of the program (plunge,
path, corner turns, retract) and back home (PTP).

Each move is sampled finely enough that no body point moves more than the clearance between
two samples (at least :data:`MIN_STEP_MM`): a PTP is interpolated in joint space, as the
controller does, with a step bounded by Σ ρ_i |Δq_i| (:func:`rmp.resource.collision.joint_reach`);
a LIN in Cartesian space (position linear, orientation along the shortest rotation), solved by
IK in the target's Status and then subdivided in joint space where the joints still move
further than one step. The samples go through the collision test of the map
(:func:`rmp.resource.collision.first_hits`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.errors import InfeasibleTaskError
from rmp.job.model import Job
from rmp.job.scene import collision_scene
from rmp.resource import ik_for_status, invert_pose, status_turn
from rmp.resource.collision import CollisionScene, first_hits, joint_reach
from rmp.tolerances import ZERO_ROTATION_RAD

#: Smallest sampling step, mm (a zero clearance still samples the moves).
MIN_STEP_MM = 1.0
#: Most samples of one move.
MAX_SAMPLES = 20_000


@dataclass(frozen=True)
class MoveHit:
    """The first collision of a motion: ``move`` (index of the target moved to; -1 the move
    home at the end), the colliding ``pair`` label and the ``fraction`` of the move."""

    move: int
    pair: str
    fraction: float


def _rotations_between(Ra: np.ndarray, Rb: np.ndarray, s: np.ndarray, move: np.ndarray):
    """Rotations (S, 3, 3) a fraction ``s (S,)`` along the shortest rotation Ra → Rb of move
    ``move (S,)`` (Ra, Rb (M, 3, 3)): Ra · exp(s θ [k]×) (Rodrigues), Ra itself where the
    rotation is smaller than ``ZERO_ROTATION_RAD``."""
    M = np.swapaxes(Ra, 1, 2) @ Rb
    trace = M[:, 0, 0] + M[:, 1, 1] + M[:, 2, 2]
    angle = np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))
    axis = np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], 1)
    norm = np.linalg.norm(axis, axis=1)
    still = (angle < ZERO_ROTATION_RAD) | (norm < ZERO_ROTATION_RAD)
    k = axis / np.where(still, 1.0, norm)[:, None]
    skew = np.zeros((len(k), 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    skew[:, 1, 0], skew[:, 2, 0], skew[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    t = (angle[move] * s)[:, None, None]
    R = np.eye(3) + np.sin(t) * skew[move] + (1.0 - np.cos(t)) * (skew @ skew)[move]
    return np.where(still[move][:, None, None], Ra[move], Ra[move] @ R)


def _subdivide(start: np.ndarray, end: np.ndarray, rho, step) -> tuple[np.ndarray, np.ndarray]:
    """Joint-space samples after ``start`` up to and including ``end`` of every interval
    (K, 6), each cut so that no body point moves more than ``step`` (Σ ρ_i |Δq_i| ≤ step):
    the samples (S, 6) and the interval of each (S,)."""
    dq = end - start
    n = np.clip(np.ceil(np.abs(dq) @ rho / step), 1, MAX_SAMPLES).astype(np.int64)
    of = np.repeat(np.arange(len(n)), n)
    j = np.arange(of.size) - np.repeat(np.cumsum(n) - n, n) + 1
    s = (j / n[of])[:, None]
    return start[of] + s * dq[of], of


def _lin_waypoints(scene, T_tcp_flange, qa, qb, Ta, Tb, rho, step):
    """The IK waypoints of M LINs Ta → Tb (TCP frames (M, 4, 4)) from joints ``qa`` to ``qb``
    (M, 6): position linear, orientation along the shortest rotation, every ``step`` of the
    Cartesian motion (the orientation's turn counted at the bodies' reach) or of the joints,
    solved by IK in the Status of ``qb`` in one call.

    Returns the waypoints (W, 6), the move of each (W,) and ``ok (M,)``: every waypoint of
    the move solved (a move that is not ok is sampled in joint space)."""
    if len(qa) == 0:
        return np.zeros((0, 6)), np.zeros(0, np.int64), np.zeros(0, bool)
    reach = float(np.max(np.linalg.norm(scene.half, axis=1))) + 1000.0
    M = np.swapaxes(Ta[:, :3, :3], 1, 2) @ Tb[:, :3, :3]
    trace = M[:, 0, 0] + M[:, 1, 1] + M[:, 2, 2]
    turn = np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))
    cart = np.linalg.norm(Tb[:, :3, 3] - Ta[:, :3, 3], axis=1) + turn * reach
    n = np.ceil(np.maximum(cart, np.abs(qb - qa) @ rho) / step)
    n = np.clip(n, 1, MAX_SAMPLES).astype(np.int64)
    move = np.repeat(np.arange(len(n)), n)
    first = np.cumsum(n) - n
    s = (np.arange(move.size) - first[move] + 1) / n[move]
    T = np.zeros((move.size, 4, 4))
    T[:, :3, :3] = _rotations_between(Ta[:, :3, :3], Tb[:, :3, :3], s, move)
    T[:, :3, 3] = Ta[move, :3, 3] + s[:, None] * (Tb[move, :3, 3] - Ta[move, :3, 3])
    T[:, 3, 3] = 1.0
    status, _ = status_turn(scene.robot, qb)
    q, ok = ik_for_status(scene.robot, T @ T_tcp_flange, status[move])
    line = qa[move] + s[:, None] * (qb[move] - qa[move])
    q = line + _wrap(q - line)
    return q, move, np.logical_and.reduceat(ok, first)


def _wrap(dq: np.ndarray) -> np.ndarray:
    return (dq + np.pi) % (2.0 * np.pi) - np.pi


def move_samples(scene, T_flange_tcp, q_home, q, T_tcp, commands):
    """Joint samples of home → targets → home: (S, 6) and the move of each sample (S,) (the
    target index; ``len(q)`` for the move home at the end); ``commands (N,)`` "PTP"/"LIN".

    Every move is a chain of joint waypoints cut into steps by :func:`_subdivide`: a PTP (and a
    LIN whose IK fails somewhere) from its start to its end, a LIN through its IK waypoints
    (:func:`_lin_waypoints`); all moves of the motion at once.
    """
    rho = joint_reach(scene)
    step = max(scene.clearance_mm, MIN_STEP_MM)
    T_tcp_flange = invert_pose(np.asarray(T_flange_tcp, float))
    home = np.asarray(q_home, float).reshape(1, 6)
    q = np.asarray(q, float).reshape(-1, 6)
    T_tcp = np.asarray(T_tcp, float).reshape(-1, 4, 4)
    starts, ends = np.concatenate([home, q]), np.concatenate([q, home])
    lin = np.zeros(len(starts), bool)
    lin[1 : len(q)] = np.asarray(commands)[1:] == "LIN"
    i_lin = np.flatnonzero(lin)
    w, w_move, ok = _lin_waypoints(
        scene, T_tcp_flange, starts[i_lin], ends[i_lin], T_tcp[i_lin - 1], T_tcp[i_lin], rho, step
    )
    keep = ok[w_move]
    w, w_move = w[keep], i_lin[w_move[keep]]
    # the end of every interval, in the order of the moves: a move's end, or its waypoints
    plain = np.setdiff1d(np.arange(len(starts)), i_lin[ok])
    moves = np.concatenate([plain, w_move])
    order = np.argsort(moves, kind="stable")
    end, of = np.concatenate([ends[plain], w])[order], moves[order]
    begin = np.concatenate([starts[:1], end[:-1]])
    head = np.ones(len(of), bool)
    head[1:] = of[1:] != of[:-1]
    begin[head] = starts[of[head]]
    samples, interval = _subdivide(begin, end, rho, step)
    return samples, of[interval]


def first_move_hit(scene: CollisionScene, T_flange_tcp, q_home, q, T_tcp, commands):
    """The first collision along the moves (:class:`MoveHit`), None when all are clear."""
    if scene.empty:
        return None
    samples, moves = move_samples(scene, T_flange_tcp, q_home, q, T_tcp, commands)
    return first_hit_of_samples(scene, samples, moves, len(q))


def first_hit_of_samples(scene: CollisionScene, samples, moves, n_points: int):
    """The first colliding sample of joint ``samples (S, 6)`` of the moves ``moves (S,)``
    (move ``n_points`` is the way back home) as a :class:`MoveHit`; None when all are clear."""
    hits = first_hits(scene, samples)
    bad = np.flatnonzero(hits >= 0)
    if bad.size == 0:
        return None
    j = int(bad[0])
    move = int(moves[j])
    in_move = np.flatnonzero(moves == move)
    fraction = (j - in_move[0] + 1) / len(in_move)
    return MoveHit(move if move < n_points else -1, scene.pair_label(hits[j]), float(fraction))


def _where(motion, hit: MoveHit) -> str:
    if hit.move < 0:
        return "in the PTP move home at the end"
    i = hit.move
    kind = str(motion.kind[i])
    if i == 0:
        return f"in the PTP move from home to the first {kind} point"
    where = f"in the {kind} move to point {i + 1}"
    if np.isfinite(motion.k[i]):
        where += f" (k {motion.k[i]:g}, edge {int(motion.edge[i]) + 1})"
    return where


def motion_hit_args(job: Job, motion, clearance_mm: float | None = None) -> tuple:
    """The arguments of :func:`first_move_hit` for ``motion`` (a
    :class:`~rmp.motion.build.Motion`) of ``job``: its collision scene, the flange-to-TCP
    frame, home, the joint values and TCP frames, and the commands (PTP to the approach point,
    LIN after it)."""
    kinds = np.asarray(motion.kind).astype(str)
    commands = np.where(kinds == "approach", "PTP", "LIN")
    T_flange_tcp = job.cell.end_effector.T_flange_tcp
    scene = collision_scene(job, clearance_mm)
    return scene, T_flange_tcp, job.cell.home_rad, motion.q, motion.T_base_tcp, commands


def check_motion_collisions(job: Job, motion, clearance_mm: float | None = None) -> None:
    """Raise InfeasibleTaskError naming the colliding pair, the move and where, when any move
    of ``motion`` (a :class:`~rmp.motion.build.Motion`) from home and back collides."""
    hit = first_move_hit(*motion_hit_args(job, motion, clearance_mm))
    if hit is not None:
        raise InfeasibleTaskError(
            f"collision: {hit.pair} {_where(motion, hit)}; the cost map avoids collisions only "
            "at its states (move the fixture, the home position or the approach height)",
            job.path,
        )
