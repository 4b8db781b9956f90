"""Rotations: axis-angle (Rodrigues), KUKA A, B, C (Z, Y', X''), angle wrapping, poses.

KUKA orientation convention: ``R = Rz(A) · Ry(B) · Rx(C)`` with A, B, C in degrees.
"""

from __future__ import annotations

import numpy as np

from rmp.tolerances import GIMBAL_LOCK_COS

TWO_PI = 2.0 * np.pi


def wrap_angle(angle):
    """Wrap angles in radians to the interval (-π, π].

    Parameters
    ----------
    angle : array-like, any shape

    Returns
    -------
    ndarray, same shape
    """
    a = np.asarray(angle, dtype=float)
    return a - TWO_PI * np.ceil((a - np.pi) / TWO_PI)


def rot_x(angle):
    """Rotation about x by ``angle`` (rad), shape (...) -> (..., 3, 3)."""
    return rot_axis((1.0, 0.0, 0.0), angle)


def rot_y(angle):
    """Rotation about y by ``angle`` (rad), shape (...) -> (..., 3, 3)."""
    return rot_axis((0.0, 1.0, 0.0), angle)


def rot_z(angle):
    """Rotation about z by ``angle`` (rad), shape (...) -> (..., 3, 3)."""
    return rot_axis((0.0, 0.0, 1.0), angle)


def rot_axis(axis, angle):
    """Rotation about a fixed unit ``axis`` by ``angle`` (Rodrigues' formula).

    Parameters
    ----------
    axis : array-like, shape (3,)
        Unit rotation axis.
    angle : array-like, shape (...)
        Angle in radians, positive counter-clockwise about ``axis``.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    k = np.asarray(axis, dtype=float)
    t = np.asarray(angle, dtype=float)
    kx, ky, kz = k
    skew = np.array([[0.0, -kz, ky], [kz, 0.0, -kx], [-ky, kx, 0.0]])
    c = np.cos(t)[..., None, None]
    s = np.sin(t)[..., None, None]
    return np.eye(3) + s * skew + (1.0 - c) * (skew @ skew)


def matrix_from_abc(abc_deg):
    """Rotation matrix of KUKA angles, ``R = Rz(A) · Ry(B) · Rx(C)``.

    Parameters
    ----------
    abc_deg : array-like, shape (..., 3)
        A, B, C in degrees.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    abc = np.deg2rad(np.asarray(abc_deg, dtype=float))
    ca, cb, cc = np.cos(abc[..., 0]), np.cos(abc[..., 1]), np.cos(abc[..., 2])
    sa, sb, sc = np.sin(abc[..., 0]), np.sin(abc[..., 1]), np.sin(abc[..., 2])
    r = np.empty(abc.shape[:-1] + (3, 3))
    r[..., 0, 0] = ca * cb
    r[..., 0, 1] = ca * sb * sc - sa * cc
    r[..., 0, 2] = ca * sb * cc + sa * sc
    r[..., 1, 0] = sa * cb
    r[..., 1, 1] = sa * sb * sc + ca * cc
    r[..., 1, 2] = sa * sb * cc - ca * sc
    r[..., 2, 0] = -sb
    r[..., 2, 1] = cb * sc
    r[..., 2, 2] = cb * cc
    return r


def abc_from_matrix(rotation):
    """KUKA angles A, B, C (degrees) of rotation matrices, inverse of :func:`matrix_from_abc`.

    B is in [-90°, 90°], A and C in (-180°, 180°]. At gimbal lock (``cos B`` below
    :data:`~rmp.tolerances.GIMBAL_LOCK_COS`) only A − C (B = +90°) or A + C (B = −90°) is
    defined: C is set to 0 and A carries the whole rotation about the tool axis, so the result is
    deterministic.

    Parameters
    ----------
    rotation : array-like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    r = np.asarray(rotation, dtype=float)
    cb = np.hypot(r[..., 0, 0], r[..., 1, 0])
    b = np.arctan2(-r[..., 2, 0], cb)
    locked = cb < GIMBAL_LOCK_COS
    a = np.where(
        locked, np.arctan2(-r[..., 0, 1], r[..., 1, 1]), np.arctan2(r[..., 1, 0], r[..., 0, 0])
    )
    c = np.where(locked, 0.0, np.arctan2(r[..., 2, 1], r[..., 2, 2]))
    b = np.where(locked, np.copysign(np.pi / 2.0, -r[..., 2, 0]), b)
    out = np.stack([wrap_angle(a), b, wrap_angle(c)], axis=-1)
    return np.rad2deg(out)


def pose_from_xyzabc(xyzabc):
    """Homogeneous pose of KUKA ``X, Y, Z`` (mm) and ``A, B, C`` (deg).

    Parameters
    ----------
    xyzabc : array-like, shape (..., 6)

    Returns
    -------
    ndarray, shape (..., 4, 4)
    """
    v = np.asarray(xyzabc, dtype=float)
    t = np.zeros(v.shape[:-1] + (4, 4))
    t[..., :3, :3] = matrix_from_abc(v[..., 3:6])
    t[..., :3, 3] = v[..., 0:3]
    t[..., 3, 3] = 1.0
    return t


def xyzabc_from_pose(pose):
    """KUKA ``X, Y, Z, A, B, C`` (mm, deg) of homogeneous poses.

    Parameters
    ----------
    pose : array-like, shape (..., 4, 4)

    Returns
    -------
    ndarray, shape (..., 6)
    """
    t = np.asarray(pose, dtype=float)
    return np.concatenate([t[..., :3, 3], abc_from_matrix(t[..., :3, :3])], axis=-1)


def invert_pose(pose):
    """Inverse of rigid homogeneous poses, shape (..., 4, 4) -> (..., 4, 4)."""
    t = np.asarray(pose, dtype=float)
    rt = np.swapaxes(t[..., :3, :3], -1, -2)
    out = np.zeros_like(t)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out
