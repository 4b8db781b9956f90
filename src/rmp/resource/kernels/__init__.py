"""Vectorised kernels of the resource model on structure-of-arrays data (one array per vector
component over a chunk of states; see :mod:`rmp.resource.kernels.soa`).

The definitional forward kinematics of :mod:`rmp.resource.chain` is their oracle.
"""

from rmp.resource.kernels.chunks import (
    CHUNK,
    evaluate_in_chunks,
    flatten_poses,
    pose_chunk,
    status_chunk,
)
from rmp.resource.kernels.ik import BranchSigns, Pose, branch_signs, ik_branch, status_bits
from rmp.resource.kernels.joint_trig import (
    JointTrig,
    add_angles,
    joint_trig,
    joint_trig_of_q,
    kernel_angles,
    kernel_deltas,
)
from rmp.resource.kernels.position import point_displacement, point_position
from rmp.resource.kernels.soa import CosSin, Vec3, const_vec3, is_structural_zero
from rmp.resource.kernels.statics import joint_torque_kernel
from rmp.resource.kernels.tool import ToolConstants, tool_constants

__all__ = [
    "CHUNK",
    "BranchSigns",
    "CosSin",
    "JointTrig",
    "Pose",
    "ToolConstants",
    "Vec3",
    "add_angles",
    "branch_signs",
    "const_vec3",
    "evaluate_in_chunks",
    "flatten_poses",
    "ik_branch",
    "is_structural_zero",
    "joint_torque_kernel",
    "joint_trig",
    "joint_trig_of_q",
    "kernel_angles",
    "kernel_deltas",
    "point_displacement",
    "point_position",
    "pose_chunk",
    "status_bits",
    "status_chunk",
    "tool_constants",
]
