"""The state-cost chain without its loads (what the cost map runs): the same bits of q, δx and
|δx| as the full chain, reachable and unreachable poses mixed in one chunk and across chunks."""

import numpy as np
from conftest import random_joint_values

from rmp.resource import GRAVITY_FLOOR_MM_S2, evaluate_tcp_poses, tcp_pose
from rmp.resource.kernels import CHUNK


def test_the_chain_without_loads_has_the_same_bits(robot, ee):
    q = random_joint_values(robot, CHUNK + 500, 7)
    T = tcp_pose(robot, ee, q)
    T[::97, :3, 3] *= 10.0  # out of reach: those chunks take the other trigonometric route
    force = np.random.default_rng(8).normal(scale=200.0, size=(len(T), 3))
    g = np.array(GRAVITY_FLOOR_MM_S2)
    full = evaluate_tcp_poses(robot, ee, T, force, g, 2)
    lean = evaluate_tcp_poses(robot, ee, T, force, g, 2, loads=False)
    assert 0 < full.ok.sum() < len(T)
    for name in ("q", "ok", "within_limits", "dx_mm", "cost_mm"):
        assert getattr(lean, name).tobytes() == getattr(full, name).tobytes(), name
    assert lean.tau_Nmm is None and lean.dq is None
    assert full.tau_Nmm.shape == full.dq.shape == (len(T), 6)
