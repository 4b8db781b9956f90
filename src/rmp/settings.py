"""Settings of a planning run, resolved once: command-line options, the job's
``PlanningSettings`` and rmp's defaults merged into one frozen, typed :class:`Settings`.

Precedence for every setting: the command-line option if given, else the job's setting, else
the default below. The pipeline resolves them once (:func:`resolve_settings`) and passes the
result down; no other module looks a setting up. Planner and objective names are defined here
and nowhere else.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING

from rmp.planner_choice import PlannerChoice, choose_planner

if TYPE_CHECKING:  # pragma: no cover - types only
    from rmp.job.model import Job


class Planner(StrEnum):
    """Planner of ``rmp plan``: OMPL T-RRT (the paper), the exact grid optimum, or the baseline."""

    trrt = "trrt"
    grid = "grid"
    none = "none"


class Objective(StrEnum):
    """Objective of the plan: mechanical work (Eq. 12), mean or max deviation."""

    work = "work"
    mean = "mean"
    max = "max"


class PlannerRequest(StrEnum):
    """What ``--planner`` asks for: ``auto`` is T-RRT where OMPL is available, else the grid
    optimum (:mod:`rmp.planner_choice`); the others are a :class:`Planner`."""

    auto = "auto"
    trrt = "trrt"
    grid = "grid"
    none = "none"


PLANNERS = tuple(p.value for p in Planner)
OBJECTIVES = tuple(o.value for o in Objective)

#: The fixed default seed: a run without --seed is reproducible too.
DEFAULT_SEED = 1
DEFAULT_TIME_LIMIT_S = 10.0
#: Cost-map grid steps and the wrist-singularity margin when neither option nor job sets them.
DEFAULT_DK = 1.0
DEFAULT_DALPHA_STEP_DEG = 1.0
DEFAULT_WRIST_MARGIN_DEG = 5.0
#: Largest tool rotation rate about its axis, degrees per mm of path.
DEFAULT_RATE_DEG_PER_MM = 2.0
#: Orientation speed of the in-place corner turns (``$VEL.ORI1/2``), deg/s.
DEFAULT_CORNER_SPEED_DEG_S = 30.0
#: Blending distance of the path points (``$APO.CDIS``), mm.
DEFAULT_BLEND_MM = 0.5
DEFAULT_MAX_LINES = 2000


@dataclass(frozen=True)
class PlanOptions:
    """What the command line says about a run (picklable for worker processes).

    ``None`` means: take the job's own setting, else rmp's default. ``planner`` is the request
    (a :class:`PlannerRequest`).
    """

    planner: str = PlannerRequest.auto.value
    objective: str = Objective.work.value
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
    max_lines: int = DEFAULT_MAX_LINES
    progress: bool = False
    compensate: bool | None = None

    def with_(self, **changes) -> PlanOptions:
        return replace(self, **changes)


@dataclass(frozen=True)
class Settings:
    """Everything a planning run of one job uses, resolved (see the module docstring).

    ``grid_source`` names the command-line options that set the grid steps (for error
    messages; None when they came from the job or the defaults). ``planner_request`` is what
    was asked for (``auto``, ``trrt``, ``grid`` or ``none``); :attr:`planner` is the planner
    that runs and :attr:`planner_choice` says why it differs (no OMPL).
    ``compensate``: write pre-deflected targets (``--compensate`` or the job's ``Compensate``).
    ``collision_clearance_mm``: the job's ``CollisionClearance``, else the cell's.
    ``smooth_angle_deg``, ``chord_tol_mm``: the job's ``SmoothAngle`` and ``ChordTolerance``
    (the product model was built with them when the job loaded).
    """

    planner_request: str
    objective: Objective
    seed: int
    time_limit_s: float
    epsilon: float | None
    rate_deg_per_mm: float
    dk: float
    dalpha_step_deg: float
    wrist_margin_deg: float
    status: int | None
    corner_speed_deg_s: float
    blend_mm: float
    compute_optimum: bool
    plots: bool
    max_lines: int
    grid_source: str | None = None
    compensate: bool = False
    collision_clearance_mm: float = 5.0
    smooth_angle_deg: float | None = None
    chord_tol_mm: float | None = None

    @property
    def planner_choice(self) -> PlannerChoice:
        """What runs for :attr:`planner_request` (:func:`~rmp.planner_choice.choose_planner`).
        For ``auto`` and ``trrt`` its first use in a process imports OMPL (~0.1 s), which the
        pipeline does while the cost map's workers compute."""
        return choose_planner(self.planner_request)

    @property
    def planner(self) -> Planner:
        """The planner that runs."""
        return Planner(self.planner_choice.planner)


def _pick(option: float | None, job_value, default: float) -> float:
    if option is not None:
        return float(option)
    return float(default if job_value is None else job_value)


def resolve_settings(job: Job, options: PlanOptions) -> Settings:
    """Merge ``options`` (command line), ``job.settings`` (PlanningSettings) and the defaults."""
    js = job.settings
    PlannerRequest(options.planner)  # ValueError for a name that is no planner
    given = [n for n, v in (("--dk", options.dk), ("--dalpha-step", options.dalpha_step_deg))
             if v is not None]  # fmt: skip
    return Settings(
        planner_request=options.planner,
        objective=Objective(options.objective),
        seed=int(options.seed),
        time_limit_s=float(options.time_limit_s),
        epsilon=options.epsilon,
        rate_deg_per_mm=_pick(
            options.rate_deg_per_mm,
            js.get("max_rotation_rate_deg_per_mm"),
            DEFAULT_RATE_DEG_PER_MM,
        ),  # fmt: skip
        dk=_pick(options.dk, js.get("dk"), DEFAULT_DK),
        dalpha_step_deg=_pick(
            options.dalpha_step_deg, js.get("dalpha_step_deg"), DEFAULT_DALPHA_STEP_DEG
        ),
        wrist_margin_deg=_pick(
            options.wrist_margin_deg, js.get("wrist_margin_deg"), DEFAULT_WRIST_MARGIN_DEG
        ),
        status=None if js.get("status") is None else int(js["status"]),
        corner_speed_deg_s=_pick(None, js.get("corner_speed_deg_s"), DEFAULT_CORNER_SPEED_DEG_S),
        blend_mm=_pick(None, js.get("blend_mm"), DEFAULT_BLEND_MM),
        compute_optimum=bool(options.compute_optimum),
        plots=bool(options.plots),
        max_lines=int(options.max_lines),
        grid_source="/".join(given) or None,
        compensate=bool(
            options.compensate if options.compensate is not None else js.get("compensate")
        ),
        collision_clearance_mm=_pick(None, js.get("collision_clearance_mm"), job.cell.clearance_mm),
        smooth_angle_deg=js.get("smooth_angle_deg"),
        chord_tol_mm=js.get("chord_tol_mm"),
    )
