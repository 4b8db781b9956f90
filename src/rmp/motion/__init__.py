"""Motion: from the planned path to the joint motion that executes it, and its loads.

Corner turns and arcs around the vertex, approach/plunge/retract, joint solutions with A4/A6
unwrapped and centred (:func:`build_motion`), the motion kinds (:class:`MotionKind`), the
controller's LIN timing model and the axis-speed check (:mod:`rmp.motion.timing`), and the
torques, deflections and deviations along the motion (:func:`path_loads`).
"""

from rmp.motion.build import (
    CORNER_CHORD_MM,
    CORNER_STEP_DEG,
    Motion,
    RmpStates,
    build_motion,
    centre_wrist_turns,
    corner_steps,
    rmp_states,
)
from rmp.motion.kinds import CUTTING, ENTERING, KINDS, ON_PATH, MotionKind, is_kind
from rmp.motion.loads import PathLoads, path_loads
from rmp.motion.timing import (
    angle_between,
    check_joint_speeds,
    lin_joint_speeds,
    orientation_change,
)

__all__ = [
    "CORNER_CHORD_MM",
    "CORNER_STEP_DEG",
    "CUTTING",
    "ENTERING",
    "KINDS",
    "ON_PATH",
    "Motion",
    "MotionKind",
    "PathLoads",
    "RmpStates",
    "angle_between",
    "build_motion",
    "centre_wrist_turns",
    "check_joint_speeds",
    "corner_steps",
    "is_kind",
    "lin_joint_speeds",
    "orientation_change",
    "path_loads",
    "rmp_states",
]
