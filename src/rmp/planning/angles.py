"""Angles in degrees on the circle."""

from __future__ import annotations

import numpy as np


def wrap_deg(angle_deg):
    """``angle_deg`` wrapped into [-180, 180): a float for a scalar, else an array of its shape."""
    if np.ndim(angle_deg) == 0:
        return (float(angle_deg) + 180.0) % 360.0 - 180.0
    return (np.asarray(angle_deg, dtype=float) + 180.0) % 360.0 - 180.0
