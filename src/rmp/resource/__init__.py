"""Resource model (section 4.3, Eq. 3-6, 8-10, Appendix A): the robot and its milling tool.

Robot and end-effector files, forward and inverse kinematics (8 branches, KUKA Status/Turn),
geometric Jacobian, KUKA A/B/C angles, joint torques from loads (Eq. 3-5), joint compliance
(Eq. 6, 8), the state-cost chain (Eq. 9-10), the deviation split by cause and offline
deflection compensation.
"""

from rmp.resource.chain import (
    forward_kinematics,
    jacobian,
    link_com_positions,
    link_frames,
    tcp_pose,
)
from rmp.resource.compensation import Compensation, compensate, pose_error
from rmp.resource.compliance import breakpoint_jumps_deg, deflection_deg, joint_deflection
from rmp.resource.deflection import (
    DeviationByCause,
    deviation_by_cause,
    loaded_joints,
    loaded_tcp_pose,
)
from rmp.resource.files import load_end_effector, load_robot
from rmp.resource.geometry import ArmGeometry
from rmp.resource.inverse import (
    ik_for_status,
    ik_tcp_for_status,
    inverse_kinematics,
    status_turn,
    unwrap_joints,
    within_limits,
)
from rmp.resource.robot import EndEffector, JointCompliance, Robot
from rmp.resource.rotations import (
    abc_from_matrix,
    invert_pose,
    matrix_from_abc,
    pose_from_xyzabc,
    wrap_angle,
    xyzabc_from_pose,
)
from rmp.resource.state_cost import TcpEvaluation, evaluate_tcp_poses, state_cost, tcp_deviation
from rmp.resource.statics import GRAVITY_FLOOR_MM_S2, joint_torques

__all__ = [
    "ArmGeometry",
    "Compensation",
    "DeviationByCause",
    "EndEffector",
    "GRAVITY_FLOOR_MM_S2",
    "JointCompliance",
    "Robot",
    "TcpEvaluation",
    "abc_from_matrix",
    "breakpoint_jumps_deg",
    "compensate",
    "deflection_deg",
    "deviation_by_cause",
    "evaluate_tcp_poses",
    "forward_kinematics",
    "ik_for_status",
    "ik_tcp_for_status",
    "inverse_kinematics",
    "invert_pose",
    "jacobian",
    "joint_deflection",
    "joint_torques",
    "link_com_positions",
    "link_frames",
    "load_end_effector",
    "load_robot",
    "loaded_joints",
    "loaded_tcp_pose",
    "matrix_from_abc",
    "pose_error",
    "pose_from_xyzabc",
    "state_cost",
    "status_turn",
    "tcp_deviation",
    "tcp_pose",
    "unwrap_joints",
    "within_limits",
    "wrap_angle",
    "xyzabc_from_pose",
]
