"""Homogeneous frames from the angles files give (AutomationML ``Frame``, KUKA A, B, C).

One rotation convention everywhere: ``R = Rz(a) · Ry(b) · Rx(c)`` — rotate about the fixed x axis
by c, then the fixed y axis by b, then the fixed z axis by a (extrinsic x, y, z; the same as
intrinsic z, y', x''). For KUKA (A, B, C) that is (a, b, c) = (A, B, C); for an AutomationML
``Frame`` (x, y, z, rx, ry, rz) it is (a, b, c) = (rz, ry, rx).
"""

from __future__ import annotations

import numpy as np


def rotation_zyx(a_deg, b_deg, c_deg) -> np.ndarray:
    """``Rz(a)·Ry(b)·Rx(c)``; angles array-like (broadcast), degrees -> shape (..., 3, 3)."""
    a, b, c = np.broadcast_arrays(
        np.radians(np.asarray(a_deg, float)),
        np.radians(np.asarray(b_deg, float)),
        np.radians(np.asarray(c_deg, float)),
    )
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    R = np.empty(a.shape + (3, 3))
    R[..., 0, 0] = ca * cb
    R[..., 0, 1] = ca * sb * sc - sa * cc
    R[..., 0, 2] = ca * sb * cc + sa * sc
    R[..., 1, 0] = sa * cb
    R[..., 1, 1] = sa * sb * sc + ca * cc
    R[..., 1, 2] = sa * sb * cc - ca * sc
    R[..., 2, 0] = -sb
    R[..., 2, 1] = cb * sc
    R[..., 2, 2] = cb * cc
    return R


def frame_matrix(x, y, z, rx_deg, ry_deg, rz_deg) -> np.ndarray:
    """AutomationML ``Frame`` -> homogeneous ``T`` (4, 4): ``R = Rz(rz)·Ry(ry)·Rx(rx)``, mm."""
    T = np.eye(4)
    T[:3, :3] = rotation_zyx(rz_deg, ry_deg, rx_deg)
    T[:3, 3] = [x, y, z]
    return T


def invert_frame(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms ``T`` of shape (..., 4, 4)."""
    T = np.asarray(T, float)
    R = T[..., :3, :3]
    Rt = np.swapaxes(R, -1, -2)
    out = np.zeros_like(T)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out
