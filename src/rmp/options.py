"""Options of a planning run, shared by the CLI, the batch runner and the worker processes."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

PLANNERS = ("trrt", "grid", "none")
OBJECTIVES = ("work", "mean", "max")
#: The fixed default seed: a run without --seed is reproducible too.
DEFAULT_SEED = 1
DEFAULT_TIME_LIMIT_S = 10.0


@dataclass(frozen=True)
class PlanOptions:
    """Everything ``rmp plan`` needs besides the job file (picklable for worker processes).

    ``None`` means: take the job's own setting, else rmp's default. ``planner`` is the request
    (``auto``: T-RRT where OMPL is available, else the grid optimum; see ``rmp.planner_choice``).
    """

    planner: str = "auto"
    objective: str = "work"
    seed: int = DEFAULT_SEED
    time_limit_s: float = DEFAULT_TIME_LIMIT_S
    epsilon: float | None = None
    rate_deg_per_mm: float | None = None
    dk: float | None = None
    dalpha_step_deg: float | None = None
    wrist_margin_deg: float | None = None
    compute_optimum: bool = True
    cells_dir: Path | None = None
    plots: bool = True
    max_lines: int = 2000
    progress: bool = False

    def with_(self, **changes) -> PlanOptions:
        return replace(self, **changes)


def job_setting(job, key: str, default: float, override: float | None = None) -> float:
    """``override`` (a command-line option) if given, else the job's setting ``key``, else
    ``default``."""
    if override is not None:
        return float(override)
    value = (getattr(job, "settings", None) or {}).get(key)
    return float(default if value is None else value)
