"""Joint compliance: torque → joint deflection, Eq. 6 and Eq. 8 (Tables 1 and 2)."""

from __future__ import annotations

import numpy as np

from rmp.resource.robot import JointCompliance


def deflection_deg(compliance: JointCompliance, tau_Nmm) -> np.ndarray:
    """Eq. 6 per joint in the published units: torque N·mm → deflection degrees.

    ``S_c τ + S_d`` for ``τ < S_min``; ``S_e τ³ + S_f τ² + S_g τ + S_h`` for
    ``S_min ≤ τ ≤ S_max``; ``S_a τ + S_b`` for ``τ > S_max``.

    Parameters
    ----------
    compliance : JointCompliance
    tau_Nmm : array-like, shape (..., 6)

    Returns
    -------
    ndarray, shape (..., 6), degrees
    """
    c = compliance
    t = np.asarray(tau_Nmm, dtype=float)
    low = c.s_c * t + c.s_d
    mid = ((c.s_e * t + c.s_f) * t + c.s_g) * t + c.s_h
    high = c.s_a * t + c.s_b
    return np.where(t < c.s_min, low, np.where(t > c.s_max, high, mid))


def joint_deflection(compliance: JointCompliance, tau_Nmm) -> np.ndarray:
    """Joint deflections δq = f_compl(τ) of Eq. 8, in radians.

    Parameters
    ----------
    compliance : JointCompliance
    tau_Nmm : array-like, shape (..., 6)
        Joint torques, N·mm.

    Returns
    -------
    ndarray, shape (..., 6), rad
    """
    return np.deg2rad(deflection_deg(compliance, tau_Nmm))


def breakpoint_jumps_deg(compliance: JointCompliance) -> np.ndarray:
    """Jumps of the published Eq. 6 at its breakpoints, degrees, shape (6, 2).

    Column 0: cubic minus lower line at ``S_min``; column 1: upper line minus cubic at ``S_max``.
    """
    c = compliance

    def cubic(t):
        return ((c.s_e * t + c.s_f) * t + c.s_g) * t + c.s_h

    at_min = cubic(c.s_min) - (c.s_c * c.s_min + c.s_d)
    at_max = (c.s_a * c.s_max + c.s_b) - cubic(c.s_max)
    return np.stack([at_min, at_max], axis=-1)
