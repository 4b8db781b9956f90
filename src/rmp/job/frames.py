"""Poses from the AutomationML ``Frame`` attributes of job and cell files.

A ``Frame`` (x, y, z, rx, ry, rz) is the pose ``R = Rz(rz) · Ry(ry) · Rx(rx)`` (extrinsic x,
then y, then z), i.e. KUKA (A, B, C) = (rz, ry, rx); the rotation helpers are
:mod:`rmp.resource.rotations`.
"""

from __future__ import annotations

import numpy as np

from rmp.io import caex
from rmp.resource.rotations import pose_from_xyzabc


def frame_pose(el, path, name: str = "Frame", required: bool = False) -> np.ndarray | None:
    """The pose ``T`` (4, 4) of an element's AutomationML ``Frame`` attribute (None if absent)."""
    values = caex.frame_values(el, path, name=name, required=required)
    if values is None:
        return None
    x, y, z, rx, ry, rz = values
    return pose_from_xyzabc([x, y, z, rz, ry, rx])
