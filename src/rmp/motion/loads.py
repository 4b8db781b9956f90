"""Loads along the motion: joint torques (Eq. 3-5), joint deflections (Eq. 6, 8) and the TCP
deviation (Eq. 9) at every commanded point, the process force acting only while cutting."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.job.model import Job
from rmp.motion.build import Motion
from rmp.motion.kinds import CUTTING, is_kind
from rmp.resource import joint_deflection, joint_torques, tcp_deviation


@dataclass(frozen=True)
class PathLoads:
    """Loads at the N points of a motion.

    Attributes
    ----------
    tau_Nmm : ndarray, shape (N, 6)
    dq_rad : ndarray, shape (N, 6)
    dx_mm : ndarray, shape (N, 3)
    """

    tau_Nmm: np.ndarray
    dq_rad: np.ndarray
    dx_mm: np.ndarray


def path_loads(job: Job, motion: Motion) -> PathLoads:
    """Joint torques, deflections and TCP deviation at every motion point (for path.csv)."""
    robot, ee = job.cell.robot, job.cell.end_effector
    force = motion.T_base_tcp[:, :3, :3] @ np.asarray(job.process.force_vector_N, float)
    in_cut = is_kind(motion.kind, CUTTING)
    force = np.where(in_cut[:, None], force, 0.0)  # no process force outside the material
    tau = joint_torques(robot, ee, motion.q, job.cell.gravity_base_mm_s2, force)
    dq = joint_deflection(robot.compliance, tau)
    dx = tcp_deviation(robot, ee, motion.q, dq)
    return PathLoads(tau_Nmm=tau, dq_rad=dq, dx_mm=dx)
