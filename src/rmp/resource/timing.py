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


def orientation_change(R0, R1) -> tuple[np.ndarray, np.ndarray]:
    """Swivel (tool-axis direction change) and rotation about the tool axis between frames, rad.

    Parameters
    ----------
    R0, R1 : ndarray, shape (N, 3, 3)

    Returns
    -------
    swivel, rotation : ndarray, shape (N,)
        ``rotation`` is the turn of the x axis about the new tool axis after the shortest swivel.
    """
    z0, z1 = R0[..., :, 2], R1[..., :, 2]
    x0, x1 = R0[..., :, 0], R1[..., :, 0]
    swivel = angle_between(z0, z1)
    axis = np.cross(z0, z1)
    norm = np.linalg.norm(axis, axis=-1)
    # axis of the shortest swivel (any perpendicular when z0 ∥ z1 — the angle is 0 or π then)
    fallback = np.cross(z0, np.where(np.abs(z0[..., :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    axis = np.where(norm[..., None] > AXIS_NORMAL_MIN, axis, fallback)
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    c, s = np.cos(swivel)[..., None], np.sin(swivel)[..., None]
    x0r = x0 * c + np.cross(axis, x0) * s + axis * np.sum(axis * x0, -1, keepdims=True) * (1 - c)
    rotation = np.abs(
        np.arctan2(np.sum(np.cross(x0r, x1) * z1, axis=-1), np.sum(x0r * x1, axis=-1))
    )
    return swivel, rotation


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
    d = np.linalg.norm(T1[:, :3, 3] - T0[:, :3, 3], axis=-1)
    swivel, rotation = orientation_change(T0[:, :3, :3], T1[:, :3, :3])
    t = np.maximum.reduce(
        [d / vel_mm_s, np.degrees(swivel) / ori1_deg_s, np.degrees(rotation) / ori2_deg_s]
    )
    dq = np.abs(dq)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(
            t[:, None] > 0, dq / t[:, None], np.where(dq > JOINT_STILL_RAD, np.inf, 0.0)
        )
