"""The TCP deviation split by its cause, and the loaded TCP pose (Eq. 3-6, 8-9).

The deviation of Eq. 9 has two causes: the weights of the links and the end-effector (the
gravity sag, mostly the elastic deflection of A2/A3) and the process force at the TCP. Because
Eq. 6 is not linear, "both" is not the sum of the two; each is computed with its own torques.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.resource.chain import tcp_pose
from rmp.resource.compliance import joint_deflection
from rmp.resource.robot import EndEffector, Robot
from rmp.resource.state_cost import tcp_deviation
from rmp.resource.statics import joint_torques

_ZERO3 = np.zeros(3)


@dataclass(frozen=True)
class DeviationByCause:
    """TCP deviations ``FK(q + δq(τ)) − FK(q)`` (Eq. 9) at N states, mm, shape (N, 3) each.

    Attributes
    ----------
    gravity_mm : weights of links and end-effector alone (no process force).
    process_mm : the process force alone (no gravity).
    both_mm : weights and process force together (what the robot does).
    """

    gravity_mm: np.ndarray
    process_mm: np.ndarray
    both_mm: np.ndarray

    def uncompensated_mm(self, controller_gravity: bool) -> np.ndarray:
        """The part a controller leaves: all of it, or ``both − gravity`` when the controller
        compensates the deflection under the weights (``FK(q + δq_all) − FK(q + δq_g)``)."""
        return self.both_mm - self.gravity_mm if controller_gravity else self.both_mm


def deviation_by_cause(
    robot: Robot, ee: EndEffector | None, q, gravity_mm_s2, force_N
) -> DeviationByCause:
    """Eq. 3-9 three times: weights alone, process force alone, both.

    Parameters
    ----------
    q : array-like, shape (N, 6), rad
    gravity_mm_s2 : array-like, shape (3,), robot base frame
    force_N : array-like, shape (3,) or (N, 3), force on the tool at the TCP, robot base frame
    """
    q = np.asarray(q, float)
    force = np.broadcast_to(np.asarray(force_N, float), q.shape[:-1] + (3,))

    def dev(g, f):
        dq = joint_deflection(robot.compliance, joint_torques(robot, ee, q, g, f))
        return tcp_deviation(robot, ee, q, dq)

    zero_f = np.zeros_like(force)
    return DeviationByCause(
        gravity_mm=dev(gravity_mm_s2, zero_f),
        process_mm=dev(_ZERO3, force),
        both_mm=dev(gravity_mm_s2, force),
    )


def loaded_joints(robot: Robot, ee: EndEffector | None, q, gravity_mm_s2, force_N) -> np.ndarray:
    """Joint values of the loaded robot, ``q + δq(τ(q))`` (Eq. 5, 8): shape (N, 6), rad."""
    q = np.asarray(q, float)
    tau = joint_torques(robot, ee, q, gravity_mm_s2, force_N)
    return q + joint_deflection(robot.compliance, tau)


def loaded_tcp_pose(robot: Robot, ee: EndEffector, q, gravity_mm_s2, force_N) -> np.ndarray:
    """The TCP pose of the loaded robot, ``FK(q + δq(τ(q)))``: shape (N, 4, 4), mm."""
    return tcp_pose(robot, ee, loaded_joints(robot, ee, q, gravity_mm_s2, force_N))
