"""The kinds of motion points of a milling program, defined once.

Every point of a :class:`~rmp.motion.Motion` (and of a KRL program) is one of
:class:`MotionKind`; the groups below say which points cut, which lie on the nominal path and
which move at the entering feed.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np


class MotionKind(StrEnum):
    """Kind of a motion point, in program order: approach, plunge, lead-in arc or ramp,
    path/corner, overlap, lead-out, retract (:mod:`rmp.motion.entry`)."""

    approach = "approach"
    plunge = "plunge"
    leadin = "leadin"
    ramp = "ramp"
    path = "path"
    corner = "corner"
    overlap = "overlap"
    leadout = "leadout"
    retract = "retract"


#: Every kind, in program order.
KINDS = tuple(k.value for k in MotionKind)
#: Points reached while the cutter is in the material (the process force acts).
CUTTING = tuple(k.value for k in MotionKind if k not in (MotionKind.approach, MotionKind.retract))
#: Points on the nominal path (a corner point may lie on an arc around the vertex).
ON_PATH = (MotionKind.plunge.value, MotionKind.path.value)
#: Points moved to at the entering feed rather than the cutting feed.
ENTERING = tuple(
    k.value for k in (MotionKind.plunge, MotionKind.leadin, MotionKind.ramp, MotionKind.retract)
)
#: Points of the entry and exit moves around the path (not on an edge section).
ENTRY_EXIT = tuple(
    k.value for k in (MotionKind.leadin, MotionKind.ramp, MotionKind.overlap, MotionKind.leadout)
)
#: Width of the kind strings in arrays.
KIND_DTYPE = "<U8"


def is_kind(kinds, group) -> np.ndarray:
    """Which points belong to ``group`` (one of the tuples above): ``kinds (N,)`` → bool (N,)."""
    return np.isin(np.asarray(kinds), group)
