"""Named numerical tolerances of rmp, one place for each (lengths in mm, angles in rad unless
the name says ``_DEG``).

Every comparison against a small number in rmp uses a name from here, so a reader sees what the
number means and a change is made once. Sections follow the layers.
"""

from __future__ import annotations

# --- geometry and frames --------------------------------------------------------------------


# --- resource: kinematics, statics, compliance ----------------------------------------------


# --- product, process, job ------------------------------------------------------------------


# --- RMP space and planning -----------------------------------------------------------------


# --- motion, KRL and verification -----------------------------------------------------------
#: Below this, a lateral process offset (mm) counts as none, and a corner turn of the offset
#: (deg) as no turn: the tool centre stays on the edge.
OFFSET_MIN_MM = 1e-9
#: Slack when counting how many programmed steps an angle needs (deg): an angle that is a whole
#: number of steps within this needs no extra step.
ANGLE_STEP_TOL_DEG = 1e-9
#: Joint positions within this of a limit (rad) are inside it (the limit check of the motion).
LIMIT_TOL_RAD = 1e-9
#: A joint change below this (rad) over a motion of zero duration is no motion (not infinite
#: speed).
JOINT_STILL_RAD = 1e-9
#: Below this norm of ``z0 × z1`` two tool axes count as parallel (any swivel axis will do).
AXIS_NORMAL_MIN = 1e-12
#: A header ``TOOL_DATA`` equals the cell's tool frame within this (mm for X, Y, Z and deg for
#: the rotation): the header prints 4 and 5 decimals.
HEADER_FRAME_TOL = 1e-3
#: Joint values closer to 0 than this (rad) match either sign of the KUKA Turn.
TURN_ZERO_RAD = 1e-5
#: A joint-limit margin (deg) down to minus this still passes (the rounding of a written target).
LIMIT_MARGIN_TOL_DEG = 1e-7
#: Two tool axes closer than this (rad) are one axis: the tool rotation δα turns about it.
SAME_AXIS_RAD = 1e-9
#: Slack of the joint-speed check on the ratio of speed to the axis maximum (1 = the maximum).
SPEED_RATIO_TOL = 1e-9
#: Slack of the spindle check on the dwell (s) waited before cutting.
DWELL_TOL_S = 1e-9
