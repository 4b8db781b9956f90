"""RMP space (k, δα): Eq. 7 transform, cost map (Eq. 8-11), bounds and start/goal (Eq. 13-15)."""

from rmp.rmpspace.build import GridSpec, build_costmap, choose_status, feed_frames, grid_axes
from rmp.rmpspace.costmap import CostMap
from rmp.rmpspace.space import RmpSpace, determine_bounds, determine_dim

__all__ = [
    "CostMap",
    "GridSpec",
    "RmpSpace",
    "build_costmap",
    "choose_status",
    "determine_bounds",
    "determine_dim",
    "feed_frames",
    "grid_axes",
]
