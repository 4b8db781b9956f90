"""Milling force (paper section 4.2.1) and its mean direction (mechanistic model).

Scalar force of the paper, per engaged cutting edge (ISO names: ``a_p`` axial depth = DeepCut,
``a_e`` radial engagement, ``d`` tool diameter, ``z`` teeth)::

    f_z = V_f / (n·z)                       feed per tooth, mm
    cos Δφ = 1 − 2·a_e/d                    engagement angle
    h_m = (360°/(π·Δφ[°]))·(a_e/d)·f_z      mean chip thickness, mm
    k_c = k_c1.1 · h_m^(−m_c)               Kienzle, N/mm²
    F = a_p · h_m · k_c                     mean tangential force on one engaged edge, N

Mean force vector over one revolution in the process frame (x = feed direction, z = tool axis
pointing *into* the workpiece, y = z × x). Conventions, pinned by tests:

* the spindle turns clockwise seen from above the tool (from the spindle towards the tip, M3):
  positive rotation about +z; a tooth at angle θ (from +x towards +y) has chip thickness
  ``h = f_z·cos θ`` and cuts for θ in the engagement arc;
* slot (a_e = d): θ ∈ [−90°, 90°]; climb (down) milling: material on the +y side,
  θ ∈ [90° − Δφ, 90°] (each tooth enters at the thick end of the chip); conventional (up)
  milling: material on the −y side, θ ∈ [−90°, −90° + Δφ];
* the force is what the workpiece exerts on the tool (what the robot carries): per tooth
  ``a·h·(−K_t·t̂ − K_r·r̂ + K_a·ẑ)`` with t̂ the cutting-speed direction, r̂ radially out and
  ``+K_a·ẑ`` along the tool axis towards the tip (a right-hand helix pulls the cutter into the
  work);
* K_t = k_c at h_m, so the mean tangential force per engaged tooth is exactly F above.

For a slot this gives ``F̄ = (−N·a·f_z·K_r/4, −N·a·f_z·K_t/4, N·a·f_z·K_a/π)``: the feed is
resisted (−x) and the tool is pushed against the cutting speed of the teeth at its front (−y
in this frame, i.e. to the left of the feed direction seen from above the tool).
"""

from __future__ import annotations

import numpy as np


def feed_per_tooth(feed_mm_min, spindle_rpm, teeth):
    """``f_z = V_f/(n·z)`` in mm (array-like inputs broadcast)."""
    return np.asarray(feed_mm_min, float) / (np.asarray(spindle_rpm, float) * teeth)


def engagement_angle_deg(a_e_mm, d_mm):
    """Engagement angle Δφ in degrees from ``cos Δφ = 1 − 2·a_e/d``, 0 < a_e ≤ d."""
    ratio = np.asarray(a_e_mm, float) / np.asarray(d_mm, float)
    return np.degrees(np.arccos(np.clip(1.0 - 2.0 * ratio, -1.0, 1.0)))


def mean_chip_thickness(f_z_mm, a_e_mm, d_mm):
    """``h_m = (360°/(π·Δφ))·(a_e/d)·f_z`` in mm (Δφ in degrees)."""
    dphi = engagement_angle_deg(a_e_mm, d_mm)
    return 360.0 / (np.pi * dphi) * (np.asarray(a_e_mm, float) / d_mm) * f_z_mm


def kienzle_kc(h_m_mm, kc11_N_mm2, mc):
    """Specific cutting force ``k_c = k_c1.1·h_m^(−m_c)`` in N/mm² (h_m in mm)."""
    return kc11_N_mm2 * np.asarray(h_m_mm, float) ** (-mc)


def tangential_force(a_p_mm, h_m_mm, kc_N_mm2):
    """The paper's ``F = a_p·h_m·k_c`` in N: mean tangential force on one engaged edge."""
    return np.asarray(a_p_mm, float) * h_m_mm * kc_N_mm2


def engagement_arc_rad(a_e_mm: float, d_mm: float, mode: str = "climb") -> tuple[float, float]:
    """Tooth angles (θ_entry, θ_exit) in rad of the cut, conventions in the module docstring."""
    dphi = np.radians(float(engagement_angle_deg(a_e_mm, d_mm)))
    if mode == "climb":
        return np.pi / 2 - dphi, np.pi / 2
    if mode == "conventional":
        return -np.pi / 2, -np.pi / 2 + dphi
    raise ValueError("mode must be 'climb' or 'conventional'")


def tooth_force(theta_rad, a_p_mm, f_z_mm, K_t, K_r, K_a):
    """Force of the workpiece on one tooth at angle θ (array (...,)) -> (..., 3), process frame.

    Zero where the chip thickness ``f_z·cos θ`` is not positive. The engagement arc is not
    applied here (callers mask the teeth that are out of the material).
    """
    th = np.asarray(theta_rad, float)
    h = np.maximum(f_z_mm * np.cos(th), 0.0)
    t_hat = np.stack([-np.sin(th), np.cos(th), np.zeros_like(th)], axis=-1)
    r_hat = np.stack([np.cos(th), np.sin(th), np.zeros_like(th)], axis=-1)
    z_hat = np.broadcast_to([0.0, 0.0, 1.0], t_hat.shape)
    return (a_p_mm * h)[..., None] * (-K_t * t_hat - K_r * r_hat + K_a * z_hat)


def mean_force_vector(teeth, a_p_mm, f_z_mm, K_t, K_r, K_a, theta_entry, theta_exit):
    """Mean force over a revolution (N, shape (3,)) in the process frame; closed form of
    ``(N/2π)·∫ tooth_force dθ`` over the engagement arc."""
    t1, t2 = float(theta_entry), float(theta_exit)
    i_sc = 0.5 * (np.sin(t2) ** 2 - np.sin(t1) ** 2)  # ∫ sinθ cosθ
    i_cc = 0.5 * (t2 - t1) + 0.25 * (np.sin(2 * t2) - np.sin(2 * t1))  # ∫ cos²θ
    i_c = np.sin(t2) - np.sin(t1)  # ∫ cosθ
    c = teeth * a_p_mm * f_z_mm / (2 * np.pi)
    return c * np.array([K_t * i_sc - K_r * i_cc, -K_t * i_cc - K_r * i_sc, K_a * i_c])


def feed_frame(feed_direction, tool_axis) -> np.ndarray:
    """The frame of the mean force: z the tool axis, x the feed made orthogonal to it, y = z × x.

    The mean milling force is set by the feed direction, the engagement and the cutter, not by
    how the spindle body is turned about the tool axis, so this frame does not depend on δα.

    Parameters
    ----------
    feed_direction, tool_axis : array-like, shape (..., 3)
        Direction the tool centre moves and the tool axis (into the work), robot base frame.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Columns x (feed), y, z (tool axis).
    """
    z = np.asarray(tool_axis, float)
    z = z / np.linalg.norm(z, axis=-1, keepdims=True)
    x = np.asarray(feed_direction, float)
    x = x - np.sum(x * z, axis=-1, keepdims=True) * z
    x = x / np.linalg.norm(x, axis=-1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], axis=-1)


def force_in_base(R_base_feed, force_feed_N) -> np.ndarray:
    """The mean force in the robot base frame: ``R_base_feed (..., 3, 3) @ F (3,)`` → (..., 3)."""
    return np.asarray(R_base_feed, float) @ np.asarray(force_feed_N, float)
