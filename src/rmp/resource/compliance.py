"""Joint compliance: torque → joint deflection, Eq. 6 and Eq. 8 (Tables 1 and 2)."""

from __future__ import annotations

from dataclasses import fields
from typing import NamedTuple

import numpy as np

from rmp.resource.robot import JointCompliance

#: Eq. 6 coefficients of :class:`JointCompliance` as (6, 1) columns, for torques laid out joint
#: by joint, shape (6, n): the same fields as :class:`JointCompliance`.
ComplianceColumns = NamedTuple(
    "ComplianceColumns", [(f.name, np.ndarray) for f in fields(JointCompliance)]
)


def compliance_columns(compliance: JointCompliance) -> ComplianceColumns:
    """:class:`ComplianceColumns` of ``compliance``."""
    return ComplianceColumns(*(getattr(compliance, f)[:, None] for f in ComplianceColumns._fields))


def _pieces(c, t):
    """The three pieces of Eq. 6 at torques ``t``: lower line, cubic, upper line."""
    low = c.s_c * t + c.s_d
    mid = ((c.s_e * t + c.s_f) * t + c.s_g) * t + c.s_h
    high = c.s_a * t + c.s_b
    return low, mid, high


def eq6_deflection_deg(c: JointCompliance | ComplianceColumns, t: np.ndarray) -> np.ndarray:
    """Eq. 6 with coefficients ``c`` broadcast against torques ``t`` (N·mm) → degrees.

    ``S_c τ + S_d`` for ``τ < S_min``; ``S_e τ³ + S_f τ² + S_g τ + S_h`` for
    ``S_min ≤ τ ≤ S_max``; ``S_a τ + S_b`` for ``τ > S_max``.
    """
    t = np.asarray(t, float)
    if t.ndim == 0:
        low, mid, high = _pieces(c, t)
        return np.where(t < c.s_min, low, np.where(t > c.s_max, high, mid))
    # the operations of _pieces in place (three arrays instead of ten)
    out = c.s_e * t
    out += c.s_f
    out *= t
    out += c.s_g
    out *= t
    out += c.s_h
    line = c.s_a * t
    line += c.s_b
    np.copyto(out, line, where=t > c.s_max)
    np.multiply(c.s_c, t, out=line)
    line += c.s_d
    np.copyto(out, line, where=t < c.s_min)
    return out


def deflection_deg(compliance: JointCompliance, tau_Nmm) -> np.ndarray:
    """Eq. 6 per joint in the published units: torque N·mm → deflection degrees.

    Parameters
    ----------
    compliance : JointCompliance
    tau_Nmm : array-like, shape (..., 6)

    Returns
    -------
    ndarray, shape (..., 6), degrees
    """
    return eq6_deflection_deg(compliance, np.asarray(tau_Nmm, dtype=float))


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
    low, mid_at_min, _ = _pieces(c, c.s_min)
    _, mid_at_max, high = _pieces(c, c.s_max)
    return np.stack([mid_at_min - low, high - mid_at_max], axis=-1)
