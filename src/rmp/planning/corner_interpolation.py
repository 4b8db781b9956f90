"""Cost and validity at real positions on a corner circle, linear between its samples.

A position ``u`` (in samples from ``corner_alpha_deg[0]``, any real, periodic with ``n_c``) lies
between samples ``q0 = ⌊u⌋`` and ``q0 + 1`` (mod ``n_c``): its cost is
``(1 - f) c[q0] + f c[q0 + 1]`` with ``f = u - q0``, and it is valid when both samples are
(``q0`` alone when within ``tol`` samples of it). The evaluator's swept samples, the corner
exits of the grid DP and the corner rows of the T-RRT map model all read the circle this way.
"""

from __future__ import annotations

import numpy as np


def on_corner_circle(cost: np.ndarray, valid: np.ndarray, pos, tol: float, circle=None):
    """Cost and validity at positions ``pos`` (m,) on a circle of samples ``cost``, ``valid``
    (n_c,); returns ``(cost (m,), ok (m,))``. ``tol`` 0: only an exact sample is on it.
    ``circle`` (m,): the row of ``cost``, ``valid`` (n_circles, n_c) each position lies on."""
    n_c = cost.shape[-1]
    pos = np.asarray(pos, dtype=float)
    q0f = np.floor(pos + tol)
    fr = pos - q0f
    on = np.abs(fr) <= tol
    q0 = q0f.astype(np.int64) % n_c
    q1 = (q0 + 1) % n_c
    if circle is not None:  # flat indices into the (n_circles, n_c) tables
        cost, valid = cost.ravel(), valid.ravel()
        q0, q1 = q0 + circle * n_c, q1 + circle * n_c
    c = np.where(on, cost[q0], (1 - fr) * cost[q0] + fr * cost[q1])
    return c, valid[q0] & (on | valid[q1])
