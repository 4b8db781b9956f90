"""Canonical OPW-type geometry derived from a robot's kinematic chain (section 4.3.1).

A 6R arm has a closed-form inverse kinematics with 8 branches when its chain is
ortho-parallel with a spherical wrist: axis 1 ⟂ axis 2, axis 2 ∥ axis 3, axes 4, 5 and 6
meet in one point (the wrist point) with axis 5 ⟂ axes 4 and 6. This module checks those
conditions on the chain of a robot file and derives, once per robot, the constants every
kinematics and statics kernel works with. No robot is special-cased: everything comes from
``joint_origins_mm``, ``joint_axes`` and ``flange_rotation``.

Coordinates used by the kernels (all right-handed, orthonormal):

* ``B'`` (canonical base): z' along axis 1, x' ⟂ axes 1 and 2 pointing to the front of the arm
  (towards the shoulder offset, or the wrist point at the zero pose when there is no offset),
  y' = z' × x' (± axis 2). ``C0`` holds x', y', z' as columns in base coordinates.
* ``L1, L2, L3``: B' turned with links 1, 2, 3 (rotations Rz(q1), Ry(θ2), Ry(θ3)).
* ``W``: link 3 with wrist axes z_w = axis 4, y_w = axis 5 (``Q = Cwᵀ C0`` maps L3 to W).
* ``K5 = Rz(q4)ᵀ W`` (link 4), ``K6 = Ry(β)ᵀ K5`` (link 5, tilted so axis 6 is z),
  ``K7 = Rz(q6)ᵀ K6`` (link 6), with ``β = q5 + φ`` and φ the zero-pose angle from axis 4 to
  axis 6 about axis 5.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.errors import InputError
from rmp.tolerances import AXIS_ALIGNMENT_TOL, AXIS_DISTANCE_TOL_MM


@dataclass(frozen=True, eq=False)
class ArmGeometry:
    """Constants of an OPW-type arm in the kernel coordinates (see module docstring).

    Attributes
    ----------
    c0 : ndarray, shape (3, 3)
        Columns x', y', z' of the canonical base frame B' in robot base coordinates.
    p1 : ndarray, shape (3,)
        A point of axis 1 (joint 1 origin) in base coordinates, mm.
    d2, d3, d4 : ndarray, shape (3,)
        Zero-pose vectors joint 1 → joint 2, joint 2 → joint 3, joint 3 → wrist point in B', mm.
    s2, s3 : float
        ±1: joint 2 (3) turns by ``q·s`` about y'.
    b : float
        Lateral offset of the wrist point from axis 1 along y', mm.
    l2, l3 : float
        Lengths of joint 2 → joint 3 and joint 3 → wrist point in the arm plane, mm.
    gamma0 : float
        Zero-pose angle from (joint 2 → 3) to (joint 3 → wrist) in the arm plane, rad.
    q3_stretched : float
        Joint-3 value at which upper arm and forearm are aligned (elbow boundary), rad.
    cw : ndarray, shape (3, 3)
        Columns x_w, y_w = axis 5, z_w = axis 4 in base (= link 3) coordinates at the zero pose.
    q : ndarray, shape (3, 3)
        ``Cwᵀ C0``: maps L3 coordinates to W coordinates.
    phi : float
        Angle from axis 4 to axis 6 about axis 5 at the zero pose, rad.
    phi_wrist : float
        φ reduced to (-π/2, π/2]; the wrist flips sign at ``q5 = -phi_wrist``.
    wrist_sign : float
        +1 when ``phi == phi_wrist`` else -1 (axis 6 anti-parallel to axis 4 when aligned).
    wrist_point_zero : ndarray, shape (3,)
        Wrist point at the zero pose in base coordinates, mm.
    k6_from_link5, k7_from_link6 : ndarray, shape (3, 3)
        Map link-5 (link-6) frame coordinates to K6 (K7); ``Ry(-φ) Cwᵀ``.
    k7_from_flange : ndarray, shape (3, 3)
        Maps $FLANGE coordinates to K7: ``Ry(-φ) Cwᵀ R_flange``.
    flange_from_wrist_k7 : ndarray, shape (3,)
        Wrist point → flange origin in K7 coordinates, mm.
    """

    c0: np.ndarray
    p1: np.ndarray
    d2: np.ndarray
    d3: np.ndarray
    d4: np.ndarray
    s2: float
    s3: float
    b: float
    l2: float
    l3: float
    gamma0: float
    q3_stretched: float
    cw: np.ndarray
    q: np.ndarray
    phi: float
    phi_wrist: float
    wrist_sign: float
    wrist_point_zero: np.ndarray
    k6_from_link5: np.ndarray
    k7_from_link6: np.ndarray
    k7_from_flange: np.ndarray
    flange_from_wrist_k7: np.ndarray


def _ry(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _closest_points(p, u, r, v):
    """Closest points of lines p + s·u and r + t·v (unit u, v, not parallel)."""
    w0 = p - r
    b = float(u @ v)
    d, e = float(u @ w0), float(v @ w0)
    den = 1.0 - b * b
    s = (b * e - d) / den
    t = (e - b * d) / den
    return p + s * u, r + t * v


def _line_distance(point, p, u):
    w = point - p
    return float(np.linalg.norm(w - (w @ u) * u))


def _fail(what: str):
    raise InputError(f"chain: {what} (not an OPW-type 6R arm with a spherical wrist)")


def derive_arm_geometry(joint_origins_mm, joint_axes, flange_rotation) -> ArmGeometry:
    """Check the chain is OPW-type and derive its :class:`ArmGeometry`.

    Parameters
    ----------
    joint_origins_mm : array-like, shape (6, 3)
        Origin of joint i in the frame of link i-1 at the zero pose, mm.
    joint_axes : array-like, shape (6, 3)
        Unit axis of joint i in the frame of link i-1.
    flange_rotation : array-like, shape (3, 3)
        $FLANGE orientation in the link-6 frame.

    Raises
    ------
    InputError
        ``chain: ...`` when the chain does not have the required structure.
    """
    o = np.asarray(joint_origins_mm, dtype=float)
    a = np.asarray(joint_axes, dtype=float)
    rf = np.asarray(flange_rotation, dtype=float)
    # All link frames are parallel to the base at the zero pose: points add up.
    pts = np.cumsum(o, axis=0)
    wrist = _wrist_point(a, pts)
    c0 = _canonical_base(a, pts, wrist)
    s2 = float(np.sign(a[1] @ c0[:, 1]))
    s3 = float(np.sign(a[2] @ c0[:, 1]))
    d2 = c0.T @ (pts[1] - pts[0])
    d3 = c0.T @ (pts[2] - pts[1])
    d4 = c0.T @ (wrist - pts[2])
    l2, l3, gamma0 = _arm_plane(d3, d4)
    cw, phi, phi_wrist, wrist_sign = _wrist_frame(a)
    k_link = _ry(-phi) @ cw.T
    return ArmGeometry(
        c0=c0,
        p1=pts[0].copy(),
        d2=d2,
        d3=d3,
        d4=d4,
        s2=s2,
        s3=s3,
        b=float(d2[1] + d3[1] + d4[1]),
        l2=l2,
        l3=l3,
        gamma0=gamma0,
        q3_stretched=float(s3 * -gamma0),
        cw=cw,
        q=cw.T @ c0,
        phi=phi,
        phi_wrist=phi_wrist,
        wrist_sign=wrist_sign,
        wrist_point_zero=wrist,
        k6_from_link5=k_link,
        k7_from_link6=k_link,
        k7_from_flange=k_link @ rf,
        flange_from_wrist_k7=k_link @ (pts[5] - wrist),
    )


def _wrist_point(a: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Check the axes are ortho-parallel with a spherical wrist; the wrist point (3,), mm."""
    a1, a2, a3, a4, a5, a6 = a
    if abs(a1 @ a2) > AXIS_ALIGNMENT_TOL:
        _fail("axis 2 is not perpendicular to axis 1")
    if np.linalg.norm(np.cross(a2, a3)) > AXIS_ALIGNMENT_TOL:
        _fail("axis 3 is not parallel to axis 2")
    if abs(a4 @ a5) > AXIS_ALIGNMENT_TOL:
        _fail("axis 5 is not perpendicular to axis 4")
    if abs(a5 @ a6) > AXIS_ALIGNMENT_TOL:
        _fail("axis 6 is not perpendicular to axis 5")
    w4, w5 = _closest_points(pts[3], a4, pts[4], a5)
    if np.linalg.norm(w4 - w5) > AXIS_DISTANCE_TOL_MM:
        _fail("axes 4 and 5 do not intersect")
    wrist = 0.5 * (w4 + w5)
    if _line_distance(wrist, pts[5], a6) > AXIS_DISTANCE_TOL_MM:
        _fail("axis 6 does not pass through the intersection of axes 4 and 5")
    return wrist


def _canonical_base(a: np.ndarray, pts: np.ndarray, wrist: np.ndarray) -> np.ndarray:
    """``C0`` (3, 3): z' = axis 1, x' ⟂ axes 1, 2 towards the front, y' = z' × x'."""
    z = a[0] / np.linalg.norm(a[0])
    x = np.cross(a[1], z)
    x /= np.linalg.norm(x)
    front = float((pts[1] - pts[0]) @ x)
    if abs(front) < AXIS_DISTANCE_TOL_MM:
        front = float((wrist - pts[0]) @ x)
    if abs(front) < AXIS_DISTANCE_TOL_MM:
        _fail("neither joint 2 nor the wrist point is off axis 1 at the zero pose")
    if front < 0:
        x = -x
    return np.column_stack([x, np.cross(z, x), z])


def _arm_plane(d3: np.ndarray, d4: np.ndarray) -> tuple[float, float, float]:
    """Upper-arm and forearm lengths and the zero-pose elbow angle γ0 in the arm plane."""
    # Arm plane coordinates (X, Y) = (x', -z'): Ry(θ) is a counter-clockwise turn there.
    l2x, l2y = d3[0], -d3[2]
    l3x, l3y = d4[0], -d4[2]
    l2 = float(np.hypot(l2x, l2y))
    l3 = float(np.hypot(l3x, l3y))
    if l2 < AXIS_DISTANCE_TOL_MM or l3 < AXIS_DISTANCE_TOL_MM:
        _fail("upper arm or forearm has zero length in the arm plane")
    gamma0 = float(np.arctan2(l3y, l3x) - np.arctan2(l2y, l2x))
    return l2, l3, float(np.arctan2(np.sin(gamma0), np.cos(gamma0)))


def _wrist_frame(a: np.ndarray) -> tuple[np.ndarray, float, float, float]:
    """Wrist frame ``Cw`` (z_w = axis 4, y_w = axis 5) and φ, φ reduced, the wrist sign."""
    zw = a[3] / np.linalg.norm(a[3])
    yw = a[4] / np.linalg.norm(a[4])
    cw = np.column_stack([np.cross(yw, zw), yw, zw])
    a6w = cw.T @ a[5]
    phi = float(np.arctan2(a6w[0], a6w[2]))
    if phi > np.pi / 2:
        return cw, phi, phi - np.pi, -1.0
    if phi <= -np.pi / 2:
        return cw, phi, phi + np.pi, -1.0
    return cw, phi, phi, 1.0
