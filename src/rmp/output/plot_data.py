"""What the plots are given: the small part of a cost map they draw (:class:`MapView`), made
without importing matplotlib, so a run sends a plotting process only that."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class MapView:
    """What the plots read of a :class:`~rmp.rmpspace.CostMap`: its grid ``k (n_k,)``,
    ``dalpha_deg (n_a,)``, ``cost_mm`` and ``valid (n_k, n_a)``, ``edge (n_k,)``,
    ``junction_rows`` and the ``reachable``/``collision`` layers (the small part of a map a
    plotting process is sent; the deviations are most of a map's bytes)."""

    k: np.ndarray
    dalpha_deg: np.ndarray
    cost_mm: np.ndarray
    valid: np.ndarray
    edge: np.ndarray
    junction_rows: np.ndarray
    layers: dict[str, np.ndarray] = field(default_factory=dict)


def map_view(costmap) -> MapView:
    """The :class:`MapView` of ``costmap``."""
    layers = getattr(costmap, "layers", {}) or {}
    return MapView(
        np.asarray(costmap.k), np.asarray(costmap.dalpha_deg), np.asarray(costmap.cost_mm),
        np.asarray(costmap.valid), np.asarray(costmap.edge), np.asarray(costmap.junction_rows),
        {name: layers[name] for name in ("reachable", "collision") if name in layers},
    )  # fmt: skip


@dataclass(frozen=True)
class PathAxis:
    """What the deviation plot reads of a cost map: its rows ``k (n_k,)``, their ``edge (n_k,)``
    and the ``junction_rows`` (the edges' spans and junctions), without any state."""

    k: np.ndarray
    edge: np.ndarray
    junction_rows: np.ndarray


def path_axis(costmap) -> PathAxis:
    """The :class:`PathAxis` of ``costmap``."""
    return PathAxis(
        np.asarray(costmap.k), np.asarray(costmap.edge), np.asarray(costmap.junction_rows)
    )
