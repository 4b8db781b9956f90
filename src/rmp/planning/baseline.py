"""The baseline without optimisation: δα = 0 on every edge (the paper's product convention).

At each corner the tool turns with the product frame, by the corner's shift, in the valid and
cheaper sense. The baseline never raises for an invalid path: ``valid`` and ``violations`` say
where it fails, so it can be reported beside every plan.
"""

from __future__ import annotations

import numpy as np

from rmp.planning.objectives import best_turn
from rmp.rmpspace.costmap import CostMap


def baseline_path(
    costmap: CostMap, objective: str = "work", epsilon: float | None = None, dalpha_deg: float = 0.0
):
    """Rows (n_k,) at ``dalpha_deg`` and one corner turn per junction, shape-compatible with
    ``path_metrics``; returns ``(dalpha (n_k,), corners)``."""
    a = np.full(costmap.n_k, float(dalpha_deg))
    corners = tuple(
        best_turn(costmap, n, float(dalpha_deg), float(dalpha_deg), objective, epsilon)
        for n in range(np.asarray(costmap.junction_rows).shape[0])
    )
    return a, corners
