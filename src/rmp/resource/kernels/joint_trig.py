"""Kernel joint angles and their cosines and sines (section 4.3.1, angle names of
:mod:`rmp.resource.geometry`).

The kernels turn by ``t = (q1, θ2, θ3, q4, β, q6)`` with ``θ2 = s2·q2``, ``θ3 = s3·q3`` and
``β = q5 + φ``; :class:`JointTrig` holds ``(cos, sin)`` of each, arrays of shape (n,).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rmp.resource.geometry import ArmGeometry
from rmp.resource.kernels.soa import CosSin
from rmp.tolerances import SMALL_ANGLE_SERIES_MAX


class JointTrig(NamedTuple):
    """``(cos, sin)`` of the six kernel angles of a chunk of configurations."""

    q1: CosSin
    theta2: CosSin
    theta3: CosSin
    q4: CosSin
    beta: CosSin
    q6: CosSin


def kernel_angles(arm: ArmGeometry, q) -> list:
    """Kernel angles ``(q1, θ2, θ3, q4, β, q6)`` of joint values ``q``, 6 arrays of shape (n,)."""
    return [q[0], arm.s2 * q[1], arm.s3 * q[2], q[3], q[4] + arm.phi, q[5]]


def kernel_deltas(arm: ArmGeometry, dq) -> list:
    """Changes of the kernel angles for joint changes ``dq``, 6 arrays of shape (n,)."""
    return [dq[0], arm.s2 * dq[1], arm.s3 * dq[2], dq[3], dq[4], dq[5]]


def joint_trig(angles) -> JointTrig:
    """:class:`JointTrig` of six kernel angles (arrays of shape (n,))."""
    return JointTrig(*(CosSin(np.cos(t), np.sin(t)) for t in angles))


def joint_trig_of_q(arm: ArmGeometry, q) -> JointTrig:
    """:class:`JointTrig` of joint values given as 6 arrays of shape (n,)."""
    return joint_trig(kernel_angles(arm, q))


def _cos_sin_of_change(d: np.ndarray) -> CosSin:
    """``(cos d, sin d)``; a 5th-order series where every ``|d|`` is at most
    :data:`~rmp.tolerances.SMALL_ANGLE_SERIES_MAX` (error below 1e-19)."""
    # max |d| <= X, from the two extremes (NaN in either: the exact functions)
    if (
        d.size
        and float(d.max()) <= SMALL_ANGLE_SERIES_MAX
        and -float(d.min()) <= SMALL_ANGLE_SERIES_MAX
    ):
        d2 = d * d
        # 1 - d2 (1/2 - d2/24) and d (1 - d2 (1/6 - d2/120)), operation by operation in place
        c = d2 * (1.0 / 24.0)
        np.subtract(0.5, c, out=c)
        c *= d2
        np.subtract(1.0, c, out=c)
        s = d2 * (1.0 / 120.0)
        np.subtract(1.0 / 6.0, s, out=s)
        s *= d2
        np.subtract(1.0, s, out=s)
        np.multiply(d, s, out=s)
        return CosSin(c, s)
    return CosSin(np.cos(d), np.sin(d))


def add_angles(trig: JointTrig, deltas) -> JointTrig:
    """:class:`JointTrig` of ``t + dt`` from that of ``t`` (angle-addition theorems)."""
    out = []
    for (c, s), d in zip(trig, deltas, strict=True):
        cd, sd = _cos_sin_of_change(d)
        cos = c * cd  # c cd - s sd and s cd + c sd, into two new arrays
        cos -= s * sd
        sin = s * cd
        sin += c * sd
        out.append(CosSin(cos, sin))
    return JointTrig(*out)
