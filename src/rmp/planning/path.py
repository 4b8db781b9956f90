"""The planned path σ over the RMP space (k, δα) and the in-place corner turns between edges."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class CornerTurn:
    """The in-place turn about the tool axis at one edge junction.

    The tool arrives at junction row ``row`` with ``from_deg`` (frame of the ending edge), turns
    by ``swept_deg`` to ``to_deg = from_deg + swept_deg`` (same frame, not wrapped) and leaves the
    corner with ``exit_deg`` in the next edge's frame (``exit_deg ≡ to_deg - shift`` mod 360). The
    move from the corner to row ``row + 1`` is rate-limited from ``exit_deg``.
    """

    junction: int
    row: int
    from_deg: float
    to_deg: float
    exit_deg: float
    swept_deg: float

    @classmethod
    def turning(cls, junction, row, from_deg, swept_deg, exit_deg) -> CornerTurn:
        """The turn at ``junction`` (row ``row``) by ``swept_deg`` from ``from_deg``, leaving
        with ``exit_deg``: ``to_deg = from_deg + swept_deg``."""
        from_deg, swept_deg = float(from_deg), float(swept_deg)
        return cls(int(junction), int(row), from_deg, from_deg + swept_deg, float(exit_deg),
                   swept_deg)  # fmt: skip

    @property
    def direction(self) -> int:
        """+1 for a turn towards larger δα, -1 towards smaller, 0 for no turn."""
        return int(np.sign(self.swept_deg))


@dataclass(frozen=True)
class PlannedPath:
    """A path σ from RMP_ini to RMP_goal (Eq. 15) sampled at every row of the cost map.

    Attributes
    ----------
    planner, objective : str
        ``"grid"``, ``"trrt"`` or ``"none"``; ``"work"`` (Eq. 12), ``"mean"`` or ``"max"``.
    k : ndarray, shape (n_k,)
        Path parameter of each row (copied from the cost map).
    dalpha_deg : ndarray, shape (n_k,)
        Tool rotation at each row, frame of the row's edge.
    j : ndarray of int, shape (n_k,)
        Column of ``dalpha_deg`` in the cost map, ``-1`` where the rotation is off the grid.
    cost_mm : ndarray, shape (n_k,)
        State cost (Eq. 10) at each row, linear in δα between columns; NaN where unknown.
    corners : tuple of CornerTurn
        One turn per junction, in order.
    rotation_deg : ndarray, shape (n_k,)
        Accumulated physical rotation of the tool about its axis since row 0 (unwrapped, degrees).
    corner_rotation_deg : ndarray, shape (n_j,)
        Accumulated rotation right after each corner turn.
    value : float
        The objective's value (``evaluate_path``); ``work``, ``mean_mm`` and ``max_mm`` hold all
        three objectives of the same path.
    valid : bool
        Every state valid, every move within the rate limit, every corner turn valid and the
        rotation within ``rotation_limit_deg``; ``violations`` says where not.
    seconds : float
        Wall-clock planning time.
    seed : int or None
        Seed of a sampling planner.
    extra : dict
        Planner details (T-RRT vertices, raw value, snap deviation, tie-breaking, ...).
    """

    planner: str
    objective: str
    k: np.ndarray
    dalpha_deg: np.ndarray
    j: np.ndarray
    cost_mm: np.ndarray
    corners: tuple[CornerTurn, ...]
    rotation_deg: np.ndarray
    corner_rotation_deg: np.ndarray
    value: float
    work: float
    mean_mm: float
    max_mm: float
    valid: bool
    violations: tuple[str, ...]
    invalid_rows: np.ndarray
    epsilon: float
    rate_deg_per_mm: float
    rotation_limit_deg: float | None
    seconds: float
    seed: int | None = None
    extra: dict = field(default_factory=dict)

    @property
    def n_k(self) -> int:
        return int(self.k.shape[0])

    @property
    def max_abs_rotation_deg(self) -> float:
        """Largest accumulated tool rotation along the path, rows and corner exits."""
        values = np.concatenate([np.abs(self.rotation_deg), np.abs(self.corner_rotation_deg)])
        return float(values.max()) if values.size else 0.0
