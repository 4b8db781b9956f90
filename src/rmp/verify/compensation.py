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
from rmp.verify.path import point_segment_distance

#: Fixed-point passes of the feed direction on corner arcs (it depends on where the TCP is).
ARC_PASSES = 3


def _feed_directions(job, motions, positions) -> np.ndarray:
    """Feed direction (n, 3) of every motion target at ``positions (n, 3)``: the product frame's
    x at the nearest point of its segment of the tool-centre path (the tangent on an arc or a
    smooth chain; segment 1's start for the motions off the path)."""
    product = job.product
    edge = np.array([m.edges[0] if m.kind in ("path", "corner") and m.edges else 0
                     for m in motions], int)  # fmt: skip
    x = np.array(product.rotations[edge, :, 0], float)
    P, KR, seg = product.knots_mm, product.knot_rotations, product.knot_segment
    for e in np.unique(edge):
        sel = edge == e
        idx = np.flatnonzero(seg == e)
        a, b = P[idx[:-1]], P[idx[1:]]
        d, s = point_segment_distance(positions[sel][:, None], a[None], b[None])
        j = np.argmin(d, axis=1)
        t = s[np.arange(len(j)), j] / np.linalg.norm(b[j] - a[j], axis=1)
        xa, xb = KR[idx[j], :, 0], KR[idx[j + 1], :, 0]
        v = (1 - t)[:, None] * xa + t[:, None] * xb
        x[sel] = v / np.linalg.norm(v, axis=1, keepdims=True)
    return _entry_directions(motions, positions, x)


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
