"""Named numerical tolerances of rmp, one place for each (lengths in mm, angles in rad unless
the name says ``_DEG``).

Every comparison against a small number in rmp uses a name from here, so a reader sees what the
number means and a change is made once. Sections follow the layers.
"""

from __future__ import annotations

# --- geometry and frames --------------------------------------------------------------------


# --- resource: kinematics, statics, compliance ----------------------------------------------


# --- product, process, job ------------------------------------------------------------------
#: A selected edge no longer than this (mm) has zero length: its start and end are one point (a
#: typing error in Start/End rather than a CAD sliver, and reported as such).
ZERO_LENGTH_MM = 1e-9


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
