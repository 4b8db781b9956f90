"""The post-planning guard of the LIN timing model: every LIN of the planned motion within the
axis speed limits.

The timing model itself (``angle_between``, ``orientation_change``, ``lin_joint_speeds``) lives
in :mod:`rmp.resource.timing` (the cost map's ``joint_speed`` layer uses it) and is re-exported
here.
"""

from __future__ import annotations

import numpy as np

from rmp.errors import InfeasibleTaskError
from rmp.motion.kinds import ENTERING, is_kind
from rmp.resource.timing import angle_between, lin_joint_speeds, orientation_change

__all__ = ["angle_between", "check_joint_speeds", "lin_joint_speeds", "orientation_change"]


def check_joint_speeds(job, motion, corner_speed_deg_s: float) -> None:
    """Every LIN of the program within the axis speed limits at its programmed speeds.

    The time of a LIN to point i is the largest of its length / ``$VEL.CP`` (the feed; the
    entering feed for plunge and retract) and its tool swivel and turn about the tool axis /
    ``$VEL.ORI1/2`` (the corner speed). Near the wrist singularity a small tool rotation can turn
    A4 and A6 a lot: such a plan is infeasible at the feed (exit 3), never written.

    Parameters
    ----------
    job : Job
    motion : Motion
        ``T_base_tcp (N, 4, 4)``, ``q (N, 6)``, ``kind``, ``edge``, ``k``.
    corner_speed_deg_s : float
    """
    T, q, kinds, edges, ks = motion.T_base_tcp, motion.q, motion.kind, motion.edge, motion.k
    robot = job.cell.robot
    feed = float(job.process.feed_mm_min) / 60.0
    entering = float(job.process.entering_feed_mm_min) / 60.0
    i = np.arange(1, len(q))
    v = np.where(is_kind(kinds[i], ENTERING), entering, feed)  # mm/s
    ori = corner_speed_deg_s
    speed = lin_joint_speeds(T[i - 1], T[i], q[i] - q[i - 1], v, ori, ori)
    ratio = speed / np.asarray(robot.qdot_max, float)
    if np.all(ratio <= 1.0):
        return
    m, axis = divmod(int(np.argmax(ratio)), 6)
    n = int(i[m])
    where = f"k = {ks[n]:g} on edge {edges[n] + 1}" if edges[n] >= 0 else f"the {kinds[n]} move"
    raise InfeasibleTaskError(
        f"the planned motion turns A{axis + 1} at {np.degrees(speed[m, axis]):.3g} deg/s at "
        f"{where}, above its {np.degrees(robot.qdot_max[axis]):.3g} deg/s at the programmed "
        "feed (near the wrist singularity: raise the wrist margin or lower the feed)",
        job.path,
    )
