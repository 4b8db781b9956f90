"""RMP space (k, δα): Eq. 7 transform, cost map (Eq. 8-11), bounds and start/goal (Eq. 13-15)."""

from rmp.rmpspace.costmap import CostMap

__all__ = ["CostMap"]
