"""Oracle of :func:`rmp.motion.build.rmp_states`: the path's RMP states built row by row (each
corner's points by :func:`rmp.motion.build.corner_points`, which the row-by-row build and the
one by stretches share)."""

from __future__ import annotations

import numpy as np

from rmp.motion.build import RmpStates, corner_points
from rmp.motion.kinds import KIND_DTYPE, MotionKind
from rmp.tolerances import KNOT_ON_ROW


def rmp_states_row_by_row(costmap, planned, radius_mm: float = 0.0, knot_k=None) -> RmpStates:
    """The path as RMP states with the corner turns inserted, row by row (the replaced
    :func:`rmp.motion.build.rmp_states`).

    Every map row is a ``path`` point; after each junction row come the ``corner`` points: the
    tool rotation in the frame of the ending edge goes from the arriving δα through the planned
    sweep, and, when the process has a lateral (tool-radius) offset, the tool centre moves on an
    arc around the vertex by ``arc_deg`` (0 … the frame change of the corner) at the same time.
    Knots of the tool-centre path (``knot_k``, :class:`~rmp.product.ProductModel`) between two
    rows are path points too (after the corner points), δα linear in k from the row (or the
    corner's exit) to the next row: every vertex of a smooth chain and every arc sample is
    programmed whatever the grid step.
    """
    knots = np.unique(np.asarray(knot_k, float)) if knot_k is not None else np.zeros(0)
    ks, als, arcs, kinds, edges = [], [], [], [], []
    corners = {int(c.row): (jj, c) for jj, c in enumerate(planned.corners)}
    for i in range(costmap.n_k):
        ks.append(costmap.k[i])
        als.append(planned.dalpha_deg[i])
        arcs.append(0.0)
        kinds.append(MotionKind.path.value)
        edges.append(int(costmap.edge[i]))
        a0 = float(planned.dalpha_deg[i])
        if i in corners:
            jj, c = corners[i]
            for kk, aa, phi, kind, edge in corner_points(costmap, i, jj, c, radius_mm):
                ks.append(kk)
                als.append(aa)
                arcs.append(phi)
                kinds.append(kind)
                edges.append(edge)
            a0 = c.exit_deg  # in the next segment's frame
        if i + 1 < costmap.n_k and knots.size:
            k0, k1 = float(costmap.k[i]), float(costmap.k[i + 1])
            lo, hi = np.searchsorted(knots, [k0, k1])
            near = KNOT_ON_ROW * (k1 - k0)  # a knot on a row is that row
            inner = knots[lo:hi][(knots[lo:hi] > k0 + near) & (knots[lo:hi] < k1 - near)]
            a1 = float(planned.dalpha_deg[i + 1])
            a0 = a1 + ((a0 - a1 + 180.0) % 360.0 - 180.0)
            for kk in inner:
                ks.append(kk)
                als.append(a0 + (a1 - a0) * (kk - k0) / (k1 - k0))
                arcs.append(0.0)
                kinds.append(MotionKind.path.value)
                edges.append(int(costmap.edge[i + 1]))
    return RmpStates(
        np.array(ks), np.array(als), np.array(arcs), np.array(kinds, KIND_DTYPE), np.array(edges)
    )
