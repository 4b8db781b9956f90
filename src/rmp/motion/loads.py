"""Loads along the motion: joint torques (Eq. 3-5), joint deflections (Eq. 6, 8) and the TCP
deviation (Eq. 9) at every commanded point, split by cause.

The process force acts only while cutting (:data:`~rmp.motion.kinds.CUTTING`), in the feed frame
of each point (``Motion.R_base_feed``: x along the feed, z the tool axis), not in the commanded
TCP frame: turning the spindle about its axis does not turn the mean cutting force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.job.model import Job
from rmp.motion.build import Motion
from rmp.motion.kinds import CUTTING, is_kind
from rmp.process import force_in_base
from rmp.resource import deviation_by_cause, joint_deflection, joint_torques


@dataclass(frozen=True)
class PathLoads:
    """Loads at the N points of a motion.

    Attributes
    ----------
    force_N : ndarray, shape (N, 3)
        Process force on the tool in the robot base frame (0 outside the material).
    tau_Nmm : ndarray, shape (N, 6)
        Joint torques under weights and process force.
    dq_rad : ndarray, shape (N, 6)
    dx_mm : ndarray, shape (N, 3)
        The deviation the controller leaves (all of it, or without the gravity part when the
        cell's controller compensates it): what the cost map and the plan count.
    dx_gravity_mm, dx_process_mm, dx_both_mm : ndarray, shape (N, 3)
        Deviation under the weights alone, the process force alone, and both.
    """

    force_N: np.ndarray
    tau_Nmm: np.ndarray
    dq_rad: np.ndarray
    dx_mm: np.ndarray
    dx_gravity_mm: np.ndarray
    dx_process_mm: np.ndarray
    dx_both_mm: np.ndarray


def process_forces(job: Job, motion: Motion, scale: float = 1.0) -> np.ndarray:
    """Process force at every motion point, robot base frame (N, 3): ``scale · R_feed · F``
    while cutting, 0 for approach and retract."""
    force = force_in_base(motion.R_base_feed, np.asarray(job.process.force_vector_N, float))
    in_cut = is_kind(motion.kind, CUTTING)
    return np.where(in_cut[:, None], scale * force, 0.0)


def path_loads(job: Job, motion: Motion) -> PathLoads:
    """Joint torques, deflections and TCP deviations at every motion point (for path.csv)."""
    cell = job.cell
    robot, ee, g = cell.robot, cell.end_effector, cell.gravity_base_mm_s2
    force = process_forces(job, motion)
    tau = joint_torques(robot, ee, motion.q, g, force)
    dq = joint_deflection(robot.compliance, tau)
    split = deviation_by_cause(robot, ee, motion.q, g, force)
    return PathLoads(
        force_N=force,
        tau_Nmm=tau,
        dq_rad=dq,
        dx_mm=split.uncompensated_mm(cell.controller_gravity),
        dx_gravity_mm=split.gravity_mm,
        dx_process_mm=split.process_mm,
        dx_both_mm=split.both_mm,
    )
