"""Named numerical tolerances of rmp, one place for each (lengths in mm, angles in rad unless
the name says ``_DEG``).

Every comparison against a small number in rmp uses a name from here, so a reader sees what the
number means and a change is made once. Sections follow the layers.
"""

from __future__ import annotations

# --- geometry and frames --------------------------------------------------------------------


# --- resource: kinematics, statics, compliance ----------------------------------------------

#: Robot and tool files: largest deviation of a given unit vector's norm from 1, of ``R·Rᵀ`` from
#: the identity, and of the dot product of two axes said to be perpendicular.
FILE_ORTHONORMAL_TOL = 1e-6
#: Robot chain (OPW-type check): largest ``|a·b|`` of axes said to be perpendicular and
#: ``|a×b|`` of axes said to be parallel (unit vectors).
AXIS_ALIGNMENT_TOL = 1e-7
#: Robot chain: largest distance of axis lines said to intersect; smallest link length, mm.
AXIS_DISTANCE_TOL_MM = 1e-6
#: Joint limits: a joint value this far outside its limit still counts as inside, rad.
JOINT_LIMIT_TOL = 1e-9
#: Inverse kinematics: the wrist is singular (axes 4 and 6 aligned) where ``|sin β|`` is below
#: this; q4 is then set to 0.
WRIST_SINGULAR_SIN = 1e-12
#: Inverse kinematics: a wrist point this far (squared distance, mm²) inside the cylinder of
#: radius ``b`` around axis 1 is taken as on it (reachable).
REACH_AXIS1_TOL_MM2 = 1e-6
#: Inverse kinematics: an elbow cosine this far beyond ±1 (wrist point on the outer or inner
#: reach limit) is clipped to ±1 (reachable).
REACH_ELBOW_COS_TOL = 1e-12
#: Joint deflections up to this size (rad) take cos/sin from a 5th-order series, error < 1e-19.
SMALL_ANGLE_SERIES_MAX = 2e-3
#: KUKA A, B, C: below this ``cos B`` the angles are at gimbal lock (B = ±90°).
GIMBAL_LOCK_COS = 1e-10


# --- product, process, job ------------------------------------------------------------------


# --- RMP space and planning -----------------------------------------------------------------


# --- motion, KRL and verification -----------------------------------------------------------
