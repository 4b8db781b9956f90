"""The LIN timing model of the KUKA controller: how fast a programmed LIN turns the axes.

A LIN from ``T0`` to ``T1`` takes the longest of its length / ``$VEL.CP``, its tool swivel /
``$VEL.ORI1`` and its turn about the tool axis / ``$VEL.ORI2``; its axis speeds are the joint
changes over that time. The cost map's ``joint_speed`` layer, the planner's motion
(``rmp.motion.timing.check_joint_speeds``) and ``rmp verify`` use the same model.
"""

from __future__ import annotations

import numpy as np

from rmp.tolerances import AXIS_NORMAL_MIN, JOINT_STILL_RAD


def angle_between(u, v) -> np.ndarray:
    """Angle between unit vectors, rad (robust near 0 and π), shape (..., 3) → (...)."""
    cross = np.linalg.norm(np.cross(u, v), axis=-1)
    return np.arctan2(cross, np.sum(u * v, axis=-1))


def _cross(a, b) -> tuple:
    """``a × b`` of vectors given as 3 component arrays (the operations of ``np.cross``)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    """``a · b`` of component vectors, summed in the order of ``np.sum(..., axis=-1)``."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm(a):
    """``|a|`` of a component vector, as ``np.linalg.norm(..., axis=-1)`` computes it."""
    return np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _components(m: np.ndarray, column: int) -> tuple:
    """Column ``column`` of matrices ``m (N, 3, >=3)`` as 3 contiguous component arrays (N,)."""
    return tuple(np.ascontiguousarray(m[:, i, column]) for i in range(3))


def orientation_change(R0, R1) -> tuple[np.ndarray, np.ndarray]:
    """Swivel (tool-axis direction change) and rotation about the tool axis between frames, rad.

    Computed component by component, with the operations (and their order) of the vector
    formulas: the shortest swivel turns z0 into z1 about ``z0 × z1`` (any perpendicular when
    z0 ∥ z1 — the angle is 0 or π then); ``rotation`` is the turn of the x axis about the new
    tool axis after that swivel (Rodrigues' formula for the turned x0).

    Parameters
    ----------
    R0, R1 : ndarray, shape (N, 3, 3)

    Returns
    -------
    swivel, rotation : ndarray, shape (N,)
    """
    R0, R1 = np.asarray(R0, float), np.asarray(R1, float)
    z0, z1 = _components(R0, 2), _components(R1, 2)
    x0, x1 = _components(R0, 0), _components(R1, 0)
    swivel, axis = _swivel(z0, z1)
    return swivel, _rotation_after(axis, swivel, x0, x1, z1)


def _swivel(z0, z1) -> tuple[np.ndarray, tuple]:
    """The swivel angle turning the tool axes ``z0`` into ``z1`` (component vectors) and its
    unit axis ``z0 × z1`` (any perpendicular of z0 when z0 ∥ z1): (swivel, axis components)."""
    axis = _cross(z0, z1)
    norm = _norm(axis)
    swivel = np.arctan2(norm, _dot(z0, z1))
    bad = ~(norm > AXIS_NORMAL_MIN)
    if bad.any():  # z0 ∥ z1: the axis is z0 × (x or y of the base frame)
        zb = tuple(c[bad] for c in z0)
        near_x = np.abs(zb[0]) < 0.9
        e = (np.where(near_x, 1.0, 0.0), np.where(near_x, 0.0, 1.0), np.zeros(near_x.shape))
        axis = tuple(c.copy() for c in axis)
        for c, f in zip(axis, _cross(zb, e), strict=True):
            c[bad] = f
    length = _norm(axis)
    return swivel, tuple(c / length for c in axis)


def _rotation_after(axis, swivel, x0, x1, z1) -> np.ndarray:
    """|turn| of ``x0`` about the new tool axis ``z1`` after the swivel about ``axis``
    (component vectors; ``axis`` and ``swivel`` may broadcast against the others), rad."""
    c, s = np.cos(swivel), np.sin(swivel)
    turn = _cross(axis, x0)
    along = _dot(axis, x0)
    one_c = 1 - c
    x0r = tuple(x * c + t * s + a * along * one_c for x, t, a in zip(x0, turn, axis, strict=True))
    return np.abs(np.arctan2(_dot(_cross(x0r, x1), z1), _dot(x0r, x1)))


#: Motions per chunk of :func:`lin_joint_speeds` (its temporaries stay in the CPU caches).
LIN_CHUNK = 8192


def lin_joint_speeds(T0, T1, dq, vel_mm_s, ori1_deg_s, ori2_deg_s) -> np.ndarray:
    """Axis speeds of LIN motions from ``T0`` to ``T1`` at their programmed speeds, rad/s.

    The time of a LIN is the largest of its length / ``$VEL.CP``, its tool swivel /
    ``$VEL.ORI1`` and its turn about the tool axis / ``$VEL.ORI2``.

    Parameters
    ----------
    T0, T1 : ndarray, shape (m, 4, 4)
        TCP frames at the start and the end of each motion.
    dq : ndarray, shape (m, 6)
        Joint change of each motion, rad.
    vel_mm_s, ori1_deg_s, ori2_deg_s : array-like, shape (m,) or scalar

    Returns
    -------
    ndarray, shape (m, 6)
        |dq| / time (inf for a joint change in zero time).
    """
    T0, T1, dq = np.asarray(T0, float), np.asarray(T1, float), np.asarray(dq, float)
    m = dq.shape[0]
    speeds = [np.asarray(v, float) for v in (vel_mm_s, ori1_deg_s, ori2_deg_s)]
    if m <= LIN_CHUNK:
        return _lin_joint_speeds(T0, T1, dq, *speeds)
    out = np.empty((m, 6))
    for start in range(0, m, LIN_CHUNK):
        sl = slice(start, start + LIN_CHUNK)
        part = [v[sl] if v.ndim else v for v in speeds]
        out[sl] = _lin_joint_speeds(T0[sl], T1[sl], dq[sl], *part)
    return out


def _lin_joint_speeds(T0, T1, dq, vel_mm_s, ori1_deg_s, ori2_deg_s) -> np.ndarray:
    """:func:`lin_joint_speeds` of one chunk of motions."""
    d = _norm(tuple(T1[:, i, 3] - T0[:, i, 3] for i in range(3)))
    swivel, rotation = orientation_change(T0[:, :3, :3], T1[:, :3, :3])
    t = _lin_time(d, swivel, rotation, vel_mm_s, ori1_deg_s, ori2_deg_s)
    return _axis_speeds(t[:, None], dq)


def _lin_time(d, swivel, rotation, vel_mm_s, ori1_deg_s, ori2_deg_s) -> np.ndarray:
    """The time of LINs: the largest of length ``d`` / ``$VEL.CP``, ``swivel`` / ``$VEL.ORI1``
    and ``rotation`` / ``$VEL.ORI2`` (broadcast together)."""
    return np.maximum(
        np.maximum(d / vel_mm_s, np.degrees(swivel) / ori1_deg_s),
        np.degrees(rotation) / ori2_deg_s,
    )


def _axis_speeds(t, dq) -> np.ndarray:
    """|dq| / t (..., 6) for times ``t`` broadcast against ``dq`` (inf for a joint change in
    zero time)."""
    dq = np.abs(dq)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(t > 0, dq / t, np.where(dq > JOINT_STILL_RAD, np.inf, 0.0))


def _row_speeds(dq: np.ndarray, t_row: np.ndarray) -> np.ndarray:
    """``|dq| / t_row`` of steps ``dq (r, c, 6)`` and row times ``t_row (r,)``, in one new
    array."""
    speed = np.abs(dq)
    speed /= t_row[:, None, None]
    return speed


def _any_over_joints(hit: np.ndarray) -> np.ndarray:
    """``np.any(hit, axis=-1)`` of ``hit (..., 6)`` bool as an OR of its six joint columns (a
    reduction over a short last axis is slow in numpy)."""
    b = hit.view(np.uint8)
    out = b[..., 0] | b[..., 1]
    for j in range(2, hit.shape[-1]):
        out |= b[..., j]
    return out.view(bool)


def row_steps_too_fast(T, dq, vel_mm_s, ori1_deg_s, ori2_deg_s, qdot_max) -> np.ndarray | None:
    """Whether the LIN from every frame of ``T (r, c, 4, 4)`` to the one below it,
    ``T[i, j] → T[i + 1, j]``, with joint changes ``dq (r - 1, c, 6)`` turns an axis faster
    than ``qdot_max (6,)``: (r - 1, c) bool, the decisions of :func:`lin_joint_speeds` ``>
    qdot_max``; None unless every row of ``T`` holds one tool axis and one position (frames
    turned about their tool axis by the column, as the rows of the cost map).

    The length and the swivel of a step are then the same along its row, computed once per
    row; their time ``t_row`` bounds the LIN's time from below, so a step whose
    ``|dq| / t_row`` keeps within every limit keeps within it at the true time too (rounded
    division is monotone). Only the other steps get their turn about the tool axis and their
    exact speeds, from the same bits as :func:`lin_joint_speeds` would use.
    """
    T = np.asarray(T, float)
    zp = T[..., :3, 2:4]  # tool axis and position
    if T.shape[1] > 1 and not bool((zp == zp[:, :1]).all()):  # np.array_equal's test
        return None
    z = tuple(np.ascontiguousarray(T[:, 0, i, 2]) for i in range(3))
    p = tuple(np.ascontiguousarray(T[:, 0, i, 3]) for i in range(3))
    d = _norm(tuple(b[1:] - b[:-1] for b in p))
    swivel, axis = _swivel(tuple(c[:-1] for c in z), tuple(c[1:] for c in z))
    t_row = np.maximum(d / vel_mm_s, np.degrees(swivel) / ori1_deg_s)
    qdot_max = np.asarray(qdot_max, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        fast = _any_over_joints(_row_speeds(dq, t_row) > qdot_max)
    i, j = np.nonzero(fast)
    if i.size:
        x0 = tuple(T[i, j, m, 0] for m in range(3))
        x1 = tuple(T[i + 1, j, m, 0] for m in range(3))
        z1 = tuple(c[1:][i] for c in z)
        rotation = _rotation_after(tuple(a[i] for a in axis), swivel[i], x0, x1, z1)
        t = _lin_time(d[i], swivel[i], rotation, vel_mm_s, ori1_deg_s, ori2_deg_s)
        with np.errstate(invalid="ignore"):
            fast[i, j] = np.any(_axis_speeds(t[:, None], dq[i, j]) > qdot_max, axis=-1)
    return fast
