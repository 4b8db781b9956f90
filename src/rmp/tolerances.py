"""Named numerical tolerances of rmp, one place for each (lengths in mm, angles in rad unless
the name says ``_DEG``).

Every comparison against a small number in rmp uses a name from here, so a reader sees what the
number means and a change is made once. Sections follow the layers.
"""

from __future__ import annotations

# --- geometry and frames --------------------------------------------------------------------


# --- resource: kinematics, statics, compliance ----------------------------------------------
#: Offline deflection compensation: the loaded TCP within this distance (mm) and rotation (deg)
#: of the nominal pose (a tenth of the 1 µm and 0.001° asked for), in at most this many Newton
#: steps.
COMPENSATION_TOL_MM = 1e-4
COMPENSATION_TOL_DEG = 1e-4
COMPENSATION_MAX_ITER = 30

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
#: A cell's Home joint position within this of a joint limit (rad) is inside the range.
HOME_LIMIT_TOL_RAD = 1e-9
#: A selected edge no longer than this (mm) has zero length: its start and end are one point (a
#: typing error in Start/End rather than a CAD sliver, and reported as such).
ZERO_LENGTH_MM = 1e-9


# --- RMP space and planning -----------------------------------------------------------------
# Positions on the δα grid and the corner circle are measured in samples (columns).

GRID_SNAP = 1e-6
"""A real position within this many samples of a grid sample is on it (evaluator, snapped
T-RRT rows, corner exits, alignment of the corner circle with the δα columns)."""

GRID_UNIFORM_REL = 1e-6
"""Relative spread of the δα steps (and of the corner circle's steps) still called uniform."""

PATH_CHECK_DEG = 1e-6
"""Slack of the evaluator's checks in degrees: rate limit, rotation limit, corner-turn
consistency and the zero-angle turn."""

WINDOW_FLOOR = 1e-9
"""Slack when the rate limit is floored to whole columns (a limit of exactly w columns)."""

DP_ROTATION_DEG = 1e-9
"""Slack of the grid DP's rotation-limit test, degrees."""

DP_CAP_REL = 1e-12
DP_CAP_ABS = 1e-300
"""The ``max`` objective's second pass admits costs up to ``M* (1 + DP_CAP_REL) + DP_CAP_ABS``."""

TRRT_GRID = 1e-9
"""T-RRT map model: a position within this many samples (or degrees, at the δα bounds and the
rate limit) of a grid line or bound is on it."""

TRRT_ON_ROW = 1e-12
"""T-RRT map model: a fraction of a row interval this small (or this close to 1) is on the row."""

TRRT_UNIFORM_K_REL = 1e-9
TRRT_UNIFORM_K_ABS = 1e-12
"""Relative and absolute tolerance under which the k steps are uniform (direct row lookup)."""

TRRT_BOUNDS_DEG = 1e-9
"""Least width of the sampling box's δα coordinate (a one-column map), degrees."""

FULL_CIRCLE_REL = 1e-9
"""The δα columns cover the whole circle when their span reaches 360° less one step, less this
fraction of a step."""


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
#: Resolution of the ``$ANOUT`` spindle-speed value the program writes (6 decimals): the speed
#: read back matches the process within half a step times the spindle's maximum.
ANOUT_STEP = 1e-6
#: Resolution (1/min) of the speed argument of a spindle subprogram call (1 decimal).
SPINDLE_CALL_STEP_RPM = 0.1
#: Header load data equal the tool file's within this (kg, mm, deg, kg·m²): 4-5 decimals.
HEADER_LOAD_TOL = 1e-3

# ---------------------------------------------------------------- entry, exit and depth passes
#: Largest chord error (mm) of the LINs of a lead-in/out arc and of the overlap's closing arc.
ENTRY_CHORD_MM = 0.004
#: A contour whose last edge ends within this (mm) of its first edge's start is closed.
CLOSED_CONTOUR_MM = 1e-6
#: A closing corner turning less than this (rad) needs no arc round the vertex.
CORNER_ARC_MIN_RAD = 1e-9
#: Resolution of the ``$VEL.CP`` the program writes (6 decimals, m/s): a speed read back matches
#: the process within half of it.
VEL_CP_STEP_M_S = 1e-6

# --- gouge check (cutter and shank against the workpiece mesh) -----------------------------
#: Spacing (mm) of the points the gouge check samples on the workpiece surface near the tool,
#: and the largest distance any point of the tool moves between two checked poses.
GOUGE_SAMPLE_MM = 0.5
#: Material within this (mm) of the cutter's surface or of the planned a_p × a_e strip is no
#: gouge: the cutter touches the finished faces it runs along.
GOUGE_TOL_MM = 0.05

# --- Collisions (rmp.resource.collision, rmp.motion.collisions) -------------------------------
#: A tool solid is a solid of revolution about the tool axis (δα does not move it) when its axis
#: is parallel to the tool axis within this (1 − |cos|) and its centre on it within
#: COAXIAL_OFFSET_TOL_MM.
COAXIAL_COS_TOL = 1e-9
COAXIAL_OFFSET_TOL_MM = 1e-6
#: A body-obstacle pair whose bounding spheres are further apart than a state's least distance
#: so far plus this (mm) is not measured (FCL's distance is far more accurate than this).
CLEARANCE_BOUND_SLACK_MM = 1.0
#: A rotation smaller than this (rad) between two LIN targets is none (no axis to slerp about).
ZERO_ROTATION_RAD = 1e-12

# --- tool-centre path (tool-radius compensation, smooth chains) ------------------------------
#: A path whose last point is within this (mm) of its first is closed: its closing vertex is
#: compensated like every other vertex.
CLOSED_PATH_MM = 1e-6
#: Slack of the path-unit count of a piece (units): a length that is a whole number of unit
#: spacings within this needs no extra unit.
UNIT_COUNT_TOL = 1e-9
#: An offset piece shorter than this along its edge (mm) has vanished or reversed: the cutter does
#: not fit there.
OFFSET_PIECE_MIN_MM = 1e-6
#: How far beyond the cutter radius (mm) the side check probes for material.
SIDE_PROBE_MARGIN_MM = 0.05
#: A knot of the tool-centre path within this fraction of a row step of a grid row is that row
#: (not programmed a second time).
KNOT_ON_ROW = 1e-6


# --- workpiece mesh (rmp.product.mesh) --------------------------------------------------------
#: STL vertices equal after rounding to this many decimals (mm) are one vertex (10 nm).
MERGE_DIGITS = 8
#: A face whose cross product of edges is shorter than this (mm²) has no normal (zero vector).
NORMAL_ZERO = 1e-13
#: Ray directions of the point containment test, tried in turn where a ray grazes an edge.
CONTAINS_DIRECTIONS = (
    (0.4395064455, 0.617598629942, 0.652231566745),
    (-0.5883645, 0.2791749, 0.7589263),
    (0.7151292, -0.6244998, 0.3139863),
    (0.1307189, 0.3921569, -0.9105722),
)
#: A ray within this (barycentric coordinate, or relative to the edge lengths) of a face's edge
#: or plane grazes it: the next direction decides.
CONTAINS_EDGE_TOL = 1e-9
#: Largest number of point-face pairs the containment test evaluates at once (memory bound).
CONTAINS_MAX_PAIRS = 1 << 20

# --- Fast gouge check (rmp.motion.gouge pruning) ---------------------------------------------
#: Added to every bound of how far a group of poses moves a point's coordinates (mm) when the
#: gouge check leaves out the poses that cannot gouge: covers the rounding of computing a
#: coordinate from another pose of the group (~1e-12 mm at a few metres), with room to spare.
GOUGE_PRUNE_SLACK_MM = 1e-6

# --- Plot ticks (rmp.output.ticks) ------------------------------------------------------------
#: A tick within this fraction of the view's span beyond its end is drawn (matplotlib's
#: ``_interval_contains_close``), so the fixed ticks are the ones the axis would draw.
TICK_IN_VIEW_RTOL = 1e-10
