"""Which planner a run uses: ``auto`` is T-RRT where OMPL is available, else the grid optimum.

The choice is made once per run from :data:`rmp._ompl.AVAILABLE`. ``auto`` without OMPL falls
back to the exact grid optimum and says why (:meth:`PlannerChoice.notice`); asking for ``trrt``
without OMPL is bad input (exit 2). ``summary.json`` and the KRL header record the choice.
"""

from __future__ import annotations

from dataclasses import dataclass

from rmp.errors import InputError

#: The default planner request: T-RRT where it is available, else the grid optimum.
AUTO = "auto"


@dataclass(frozen=True)
class PlannerChoice:
    """A planner request and what runs for it.

    ``requested`` is ``auto``, ``trrt``, ``grid`` or ``none``; ``planner`` the planner that runs
    (``trrt``, ``grid`` or ``none``); ``fallback`` why ``auto`` did not give T-RRT, else None.
    """

    requested: str
    planner: str
    fallback: str | None = None

    def notice(self) -> str | None:
        """The one-line notice of a fallback (None when the requested planner runs)."""
        if self.fallback is None:
            return None
        from rmp._ompl import TRRT_PLATFORMS

        return (
            f"T-RRT is not available: {self.fallback}; planning with the exact grid optimum "
            f"instead (--planner grid). T-RRT runs on {TRRT_PLATFORMS}"
        )

    def header_note(self) -> str | None:
        """The KRL header's note on a fallback (None when the requested planner runs)."""
        if self.fallback is None:
            return None
        return f"planner {self.requested} -> {self.planner}: T-RRT not available, {self.fallback}"


def choose_planner(
    requested: str, available: bool | None = None, reason: str | None = None
) -> PlannerChoice:
    """The planner that runs for ``requested``, given OMPL's availability.

    ``available`` and ``reason`` default to :data:`rmp._ompl.AVAILABLE` and
    :data:`rmp._ompl.UNAVAILABLE_REASON`. Names other than ``auto`` and ``trrt`` pass through
    unchanged (``rmp.planning.plan`` checks them).

    Raises
    ------
    InputError
        ``trrt`` requested where OMPL is not available (names why and where T-RRT runs).
    """
    if requested not in (AUTO, "trrt"):
        return PlannerChoice(requested, requested)
    if available is None:
        from rmp import _ompl

        available = _ompl.AVAILABLE
        reason = _ompl.UNAVAILABLE_REASON if reason is None else reason
    if available:
        return PlannerChoice(requested, "trrt")
    reason = reason or "OMPL is not available"
    if requested == "trrt":
        from rmp._ompl import TRRT_PLATFORMS

        raise InputError(
            f"T-RRT needs OMPL, which is not available here: {reason}. T-RRT runs on "
            f"{TRRT_PLATFORMS}; use --planner grid (the exact grid optimum) or --planner auto",
            "--planner",
        )
    return PlannerChoice(requested, "grid", reason)
