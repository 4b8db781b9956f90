"""``rmp verify`` of a compensated program: the predicted loaded TCP must lie on the path.

A program written with ``rmp plan --compensate`` says so in its header
(:data:`rmp.krl.grammar.COMPENSATED_HEADER`, read into ``KrlProgram.compensated``). Its targets
are pre-deflected, so they lie off the path by the predicted deflection; what must lie on the
path is the TCP of the loaded robot. For every solved target the joints the controller moves to
(the plain inverse kinematics, or, when the cell's controller compensates the weights, the
joints whose TCP under the weights is the target) are loaded with the weights and, at cutting
targets, the process force in the feed frame of the path (x along the feed, z the tool axis; on
the arc round an outside corner its tangent, at a turn in place the feed of the arriving edge).
The path checks then run on those loaded TCP poses instead of the targets.
"""

from __future__ import annotations

import numpy as np

from rmp.motion.kinds import CUTTING, ENTRY_EXIT
from rmp.process import feed_frame, force_in_base
from rmp.resource import compensate, loaded_tcp_pose
from rmp.tolerances import OFFSET_MIN_MM

#: Fixed-point passes of the feed direction on corner arcs (it depends on where the TCP is).
ARC_PASSES = 3


def _feed_directions(job, motions, positions) -> np.ndarray:
    """Feed direction (n, 3) of every motion target at ``positions (n, 3)``: its edge's x axis,
    on a corner arc the arc's tangent (edge 1's x for the motions off the edges)."""
    product = job.product
    R = np.asarray(product.rotations, float)
    edge = np.array([m.edges[0] if m.kind in ("path", "corner") and m.edges else 0
                     for m in motions], int)  # fmt: skip
    x = R[edge, :, 0]
    offset = np.asarray(job.process.offset_mm, float).copy()
    offset[2] = 0.0
    if float(np.linalg.norm(offset)) <= OFFSET_MIN_MM:
        return _entry_directions(motions, positions, x)
    z = R[edge, :, 2]
    u = positions - np.asarray(product.ends_mm, float)[edge]
    u -= np.sum(u * z, axis=-1, keepdims=True) * z
    u0 = R[edge] @ offset  # the lateral offset where the arc starts: its tangent is +x there
    sign = np.sign(np.sum(np.cross(z, u0) * x, axis=-1, keepdims=True))
    t = sign * np.cross(z, u)
    norm = np.linalg.norm(t, axis=-1, keepdims=True)
    arc = np.array([m.kind == "corner" for m in motions], bool)[:, None] & (norm > OFFSET_MIN_MM)
    return _entry_directions(
        motions, positions, np.where(arc, t / np.where(norm > 0, norm, 1.0), x)
    )


def _entry_directions(motions, positions, x) -> np.ndarray:
    """``x (n, 3)`` with the entry and exit points' feed: the move arriving there
    (:mod:`rmp.motion.entry`), except at the first path point (its edge's)."""
    x = np.array(x, float)
    for i in range(1, len(motions)):
        nxt = motions[i + 1].kind if i + 1 < len(motions) else None
        if motions[i].kind in ENTRY_EXIT and nxt not in ("path", "corner"):
            x[i] = positions[i] - positions[i - 1]
    return x


def loaded_poses(job, motions, q, solved, T_tcp) -> np.ndarray:
    """Predicted loaded TCP poses (n, 4, 4) of the solved targets (NaN elsewhere)."""
    cell = job.cell
    robot, ee, g = cell.robot, cell.end_effector, cell.gravity_base_mm_s2
    out = np.full_like(T_tcp, np.nan)
    idx = np.flatnonzero(solved)
    if idx.size == 0:
        return out
    qs, T = q[idx], T_tcp[idx]
    if cell.controller_gravity:
        qs = compensate(robot, ee, T, qs, g, np.zeros(3)).q
    cut = np.array([motions[i].kind in CUTTING for i in idx], bool)
    F = np.asarray(job.process.force_vector_N, float)
    P = T[:, :3, 3]
    sub = [motions[i] for i in idx]
    for _ in range(ARC_PASSES):
        R_feed = feed_frame(_feed_directions(job, sub, P), T[:, :3, 2])
        force = np.where(cut[:, None], force_in_base(R_feed, F), 0.0)
        T_l = loaded_tcp_pose(robot, ee, qs, g, force)
        P = T_l[:, :3, 3]
    out[idx] = T_l
    return out


def path_poses(compensated: bool, job, motions, q, solved, T_tcp) -> np.ndarray:
    """The poses the path checks use: the targets, or for a compensated program
    (``KrlProgram.compensated``) the predicted loaded TCP poses."""
    if not compensated:
        return T_tcp
    return loaded_poses(job, motions, q, solved, T_tcp)
