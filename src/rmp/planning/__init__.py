"""Planning over the RMP space (section 5.3, Eq. 12, Algorithm 2).

``plan`` runs the T-RRT (the paper's planner, OMPL), the exact grid optimum (dynamic programming)
or the δα = 0 baseline on a ``CostMap``; ``executable_baseline`` is the constant-orientation
program a programmer would write by hand; every result is a ``PlannedPath`` scored by the same
evaluator (``evaluate_path``, ``path_metrics``). ``find_blocking`` names the first k band that no
feasible path crosses.
"""

from rmp.planning.baseline import baseline_path
from rmp.planning.feasibility import Blocking, find_blocking
from rmp.planning.objectives import PathMetrics, best_turn, evaluate_path, gap, path_metrics
from rmp.planning.path import CornerTurn, PlannedPath
from rmp.planning.planner import PlannerGaveUp, executable_baseline, plan
from rmp.planning.problem import (
    EPSILON_RELATIVE,
    default_epsilon,
    prepare,
    start_goal,
)
from rmp.settings import OBJECTIVES, PLANNERS

__all__ = [
    "EPSILON_RELATIVE",
    "OBJECTIVES",
    "PLANNERS",
    "Blocking",
    "CornerTurn",
    "PathMetrics",
    "PlannedPath",
    "PlannerGaveUp",
    "baseline_path",
    "best_turn",
    "default_epsilon",
    "evaluate_path",
    "executable_baseline",
    "find_blocking",
    "gap",
    "path_metrics",
    "plan",
    "prepare",
    "start_goal",
]
