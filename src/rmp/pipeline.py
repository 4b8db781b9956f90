"""One job from file to program: Algorithm 2 end to end, then the outputs of ``rmp plan``.

1. Interpret the job (product, process, resource), resolve the run's settings once, and build
   the RMP space (Eq. 13-14).
2. The deviation cost map on the (k, δα) grid (Eq. 7-11) with its validity layers.
3. Start and goal (Eq. 15) and the planner: T-RRT (the paper), the exact grid optimum, or the
   non-optimised baseline; the optimum and the baseline are reported beside every plan.
4. The motion that executes the plan (joint solutions, corner turns, approach and retract),
   checked against the workpiece mesh for gouges (:mod:`rmp.motion.gouge`, exit 2), the
   joint torques and deflections along it, and the files: KRL, CSVs, summary.json, plots —
   written to a temporary folder and moved into place only when everything succeeded.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from contextlib import AbstractContextManager, ExitStack
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rmp import __version__, planning
from rmp.errors import InfeasibleTaskError, InputError, naming
from rmp.job import Job, load_job
from rmp.krl import RobotProgram, krl_file_patterns, program_from_motion, write_krl
from rmp.motion import CUTTING, Motion, PathLoads, build_motion, is_kind, path_loads
from rmp.motion.collisions import check_motion_collisions
from rmp.motion.compensation import (
    CompensatedMotion,
    compensate_motion,
    cutting_stats,
    force_error_residual,
)
from rmp.motion.entry import entry_refusals
from rmp.motion.gouge import check_gouges
from rmp.output import (
    atomic_output_dir,
    build_summary,
    costmap_stats,
    write_costmap_csv,
    write_path_csv,
    write_summary,
)
from rmp.output.beside import FileBeside
from rmp.output.plot_worker import plot_worker
from rmp.output.tables import costmap_csv_to, path_csv_text
from rmp.pipeline_drawing import Drawing
from rmp.pipeline_passes import (
    PASS_COSTMAP,
    PASS_FILE_PATTERNS,
    PassRun,
    ends_entries,
    ends_notes,
    entry_block,
    join_motions,
    pass_index,
    pass_job,
    passes_block,
    with_pass_columns,
)
from rmp.planning import PlannedPath
from rmp.rmpspace import CostMap, GridSpec, RmpSpace, build_costmap
from rmp.rmpspace.parallel import IDLE_MIN_STATES
from rmp.settings import Planner, PlanOptions, Settings, resolve_settings
from rmp.threads import can_fork, worker_threads

#: The files every run writes besides the KRL program (for removing outputs of earlier runs).
FIXED_FILES = (
    "costmap.csv", "path.csv", "summary.json", "costmap.png", "deviation.png", "scene.glb",
)  # fmt: skip


class NoProgress:
    """The progress reporter of a run that shows none (the interface :func:`plan_job` calls:
    ``costmap(rows_done, n_k)`` and ``stage(text)``, as a context manager)."""

    def __enter__(self) -> NoProgress:
        return self

    def __exit__(self, *exc) -> None:
        return None

    def costmap(self, done: int, total: int) -> None:
        """Cost-map rows done of total."""

    def stage(self, text: str) -> None:
        """The next stage of the run begins."""


#: Makes the progress reporter of a job from its name.
ProgressFactory = Callable[[str], AbstractContextManager]


@dataclass(frozen=True)
class Plans:
    """The planned path and, beside it, the grid optimum (None when not computed) and the
    δα = 0 baseline. ``fallback`` is why the grid optimum replaced the chosen planner's path
    (None when it did not); ``executable`` the constant-orientation baseline
    (``planning.executable_baseline``; None when no constant orientation is executable)."""

    planned: PlannedPath
    optimum: PlannedPath | None
    baseline: PlannedPath
    fallback: str | None = None
    executable: PlannedPath | None = None


def plan_job(
    job_file: Path,
    out_dir: Path | None,
    options: PlanOptions,
    out_parent: Path | None = None,
    progress: ProgressFactory | None = None,
) -> tuple[dict, Path]:
    """Plan ``job_file`` and write its outputs; returns (summary, the folder written).

    ``out_dir`` is the job's own folder; when it is None the folder is ``out_parent/<job name>``
    (``build/<job name>`` by default). ``progress(job_name)`` makes the run's progress reporter
    (see :class:`NoProgress`); none by default.
    """
    job = load_job(job_file, cells_dir=options.cells_dir)
    settings = resolve_settings(job, options)
    if out_dir is None:
        out_dir = (out_parent if out_parent is not None else Path("build")) / job.name
    reporting = (progress or (lambda name: NoProgress()))(job.name)
    with (
        naming(job.path),
        plot_worker(settings.plots) as plotter,
        reporting as reporter,
        ExitStack() as beside,
    ):
        drawing = Drawing(job, settings, plotter)
        spare = worker_threads() > 1  # a second core: costmap.csv is formatted beside the run
        idle = spare and plotter is None  # and no plotting process: the map's workers, too
        runs = run_passes(
            job, settings, reporter, drawing.plans_made,
            parallel_from=IDLE_MIN_STATES if idle else None,
            beside=beside if spare and can_fork() else None,
            folder=_existing_parent(Path(out_dir)),
        )  # fmt: skip
        reporter.stage("writing program and files")
        motion = join_motions([r.motion for r in runs])
        first, before = runs[0], path_loads(job, motion)
        if not settings.compensate:  # the pictures' data are known: drawn while it checks
            drawing.motion_known(first.costmap, first.plans, motion, before, None)
        check_motion_collisions(job, motion, settings.collision_clearance_mm)  # all passes
        compensated = compensate_motion(job, motion, settings) if settings.compensate else None
        summary = write_outputs(
            job, Path(out_dir), settings, first.costmap, first.costmap_seconds, first.plans,
            motion, compensated=compensated, space=first.space,
            passes=runs if job.process.entry.new_style else None, drawing=drawing,
            costmap_csv=[r.costmap_csv for r in runs], before=before,
        )  # fmt: skip
    return summary, Path(out_dir)


def run_passes(
    job: Job,
    settings: Settings,
    reporter,
    on_planned=None,
    parallel_from: int | None = None,
    beside: ExitStack | None = None,
    folder: Path | None = None,
) -> list[PassRun]:
    """Cost map, plans and motion of every depth pass in order (one pass for most jobs).

    An entry or exit the job cannot have (``entry_refusals``) is refused before any map.
    ``on_planned(costmap, plans)`` is called once pass 1 is planned. ``parallel_from``: the
    fewest states of a map computed in worker processes (``build_costmap``); while pass 1's
    map is, this process chooses the planner (for T-RRT, OMPL's import). With ``beside``, each
    pass's ``costmap.csv`` is formatted in a child process while the pass plans
    (:class:`~rmp.output.beside.FileBeside`, ended with ``beside``), on the file system of
    ``folder`` (where the outputs go)."""
    refusals = entry_refusals(job)
    if refusals:
        raise InputError(refusals[0], job.process.path or job.path)
    runs = []
    for i in range(job.process.n_passes):
        job_i = pass_job(job, i)
        if job.process.n_passes > 1:
            reporter.stage(f"pass {i + 1} of {job.process.n_passes}")
        space = RmpSpace.from_job(job_i)
        t0 = time.perf_counter()
        costmap = build_costmap(
            job_i,
            space,
            GridSpec(
                settings.dk,
                settings.dalpha_step_deg,
                settings.wrist_margin_deg,
                settings.corner_speed_deg_s,
                clearance_mm=settings.collision_clearance_mm,
            ),
            on_progress=reporter.costmap,
            grid_source=settings.grid_source,
            status=settings.status,
            parallel_from=parallel_from,
            meanwhile=lambda: settings.planner_choice,
        )
        costmap_seconds = time.perf_counter() - t0
        csv = None if beside is None else beside.enter_context(costmap_csv_beside(costmap, folder))
        plans = run_planners(job_i, costmap, settings, reporter)
        if i == 0 and on_planned is not None:
            on_planned(costmap, plans)
        motion = build_motion(job_i, space, costmap, plans.planned, settings)
        check_gouges(job_i, motion)
        runs.append(PassRun(i, job_i, space, costmap, costmap_seconds, plans, motion, csv))
    return runs


def run_planners(job: Job, costmap: CostMap, settings: Settings, progress=None) -> Plans:
    """The plan of the chosen planner, the grid optimum beside it, and the baseline.

    When the T-RRT finds no path on a task the grid solves (``planning.PlannerGaveUp``), the
    grid optimum is the plan and ``Plans.fallback`` says why. Raises InfeasibleTaskError when no
    feasible path exists (naming the blocked k band) or the chosen plan is not executable.
    """
    progress = progress or NoProgress()
    eps = planning.default_epsilon(costmap) if settings.epsilon is None else settings.epsilon
    common = dict(  # ε once for the plan, the grid optimum and the baselines (the same value)
        objective=settings.objective.value, rate_deg_per_mm=settings.rate_deg_per_mm, epsilon=eps
    )
    progress.stage(f"planning ({settings.planner}, {settings.objective})")
    problem = None  # one prepared map for the plan and the grid optimum
    if settings.planner is not Planner.none:
        problem = planning.prepare(costmap, settings.rate_deg_per_mm)
    try:
        planned = planning.plan(
            costmap,
            planner=settings.planner.value,
            seed=settings.seed,
            time_limit_s=settings.time_limit_s,
            problem=problem,
            **common,
        )
    except planning.PlannerGaveUp as exc:
        progress.stage("grid optimum (fallback)")
        planned = planning.plan(costmap, planner=Planner.grid.value, problem=problem, **common)
        return _with_baselines(costmap, common, planned, planned, exc.message)
    if not planned.valid:
        what = "the baseline (δα = 0)" if settings.planner is Planner.none else "the plan"
        reason = planned.violations[0] if planned.violations else "invalid"
        raise InfeasibleTaskError(f"{what} is not executable: {reason}", job.path)
    optimum = None
    if settings.planner is Planner.trrt and settings.compute_optimum:
        progress.stage("grid optimum")
        optimum = planning.plan(costmap, planner=Planner.grid.value, problem=problem, **common)
    elif settings.planner is Planner.grid:
        optimum = planned
    return _with_baselines(costmap, common, planned, optimum, None)


def _with_baselines(costmap, common: dict, planned, optimum, fallback) -> Plans:
    """``Plans`` with the δα = 0 baseline and the constant-orientation baseline beside."""
    baseline = planning.plan(costmap, planner=Planner.none.value, **common)
    executable = planning.executable_baseline(costmap, **common)
    return Plans(planned, optimum, baseline, fallback=fallback, executable=executable)


def _warnings(job: Job, plans: Plans, passes: list[PassRun] | None = None) -> list[str]:
    out = [str(w) for w in job.warnings]
    out += [str(w) for w in job.process.warnings]
    if plans.fallback is not None:
        out.append(f"{plans.fallback}; wrote the grid optimum instead")
    out += ends_notes([plans.planned] if passes is None else [r.plans.planned for r in passes])
    if not plans.planned.valid:
        out += [f"planned path: {v}" for v in plans.planned.violations]
    if not plans.baseline.valid:
        first = plans.baseline.violations[0] if plans.baseline.violations else "infeasible"
        out.append(f"the non-optimised baseline is not feasible ({first})")
    return out


def costmap_csv_beside(costmap: CostMap, folder: Path | None = None) -> FileBeside:
    """``costmap.csv`` of ``costmap`` formatted in a child process from now on (one process:
    the run plans on the other core), in an unnamed file on ``folder``'s file system."""
    return FileBeside(lambda fh: costmap_csv_to(fh, costmap, workers=1), folder)


def _existing_parent(out_dir: Path) -> Path | None:
    """The nearest existing folder above ``out_dir``: the file system its temporary output
    folder is made on (beside ``out_dir``)."""
    return next((p for p in out_dir.absolute().parents if p.is_dir()), None)


def _write_costmap(path: Path, costmap: CostMap, made: FileBeside | None) -> None:
    if made is None:
        write_costmap_csv(path, costmap)
    else:
        made.copy_to(path)


def _write_tables(
    tmp, costmap, program, loads, compensated, passes=None, costmap_csv=None
) -> list[str]:
    """``costmap.csv`` (of pass 1), ``path.csv`` and, for a job of several passes, the other
    passes' cost maps; ``passes`` (new-style jobs) adds the ``pass`` and ``kind`` columns.
    ``costmap_csv``: the passes' costmap.csv files made beside the run (None: made here)."""
    cut = is_kind(program.kind, CUTTING)
    made = list(costmap_csv or [])

    def made_of(i: int) -> FileBeside | None:  # pass i's file made beside the run, if any
        return made[i] if i < len(made) else None

    _write_costmap(tmp / "costmap.csv", costmap, made_of(0))
    files = ["costmap.csv"]
    for run in (passes or [])[1:]:
        files.append(PASS_COSTMAP.format(run.index + 1))
        _write_costmap(tmp / files[-1], run.costmap, made_of(run.index))
    nominal = program.T_base_tcp if compensated is None else compensated.T_nominal
    columns = dict(
        k=program.k[cut],
        dalpha_deg=program.dalpha_deg[cut],
        T_base_tcp=nominal[cut],
        q=program.q[cut],
        status=program.status[cut],
        turn=program.turn[cut],
        tau_Nmm=loads.tau_Nmm[cut],
        dq_rad=loads.dq_rad[cut],
        dx_mm=loads.dx_mm[cut],
        dx_by_cause_mm=(loads.dx_gravity_mm[cut], loads.dx_process_mm[cut], loads.dx_both_mm[cut]),
        T_cmd=program.T_base_tcp[cut],
        residual_mm=None if compensated is None else compensated.residual_mm[cut],
    )
    if passes is None:
        write_path_csv(tmp / "path.csv", **columns)
    else:
        which = pass_index([r.motion for r in passes])
        text = with_pass_columns(path_csv_text(**columns), which[cut], program.kind[cut])
        (tmp / "path.csv").write_bytes(text.encode("ascii"))
    return [*files, "path.csv"]


def _deviation_block(job: Job, program: RobotProgram, loads: PathLoads) -> dict:
    """The deviation along the program's cutting points split by cause (summary ``deviation``)."""

    def norm(dx):
        return cutting_stats(np.linalg.norm(dx, axis=1), program.kind)

    return {
        "controller_compensation": job.cell.deflection_compensation,
        "gravity": norm(loads.dx_gravity_mm),
        "process": norm(loads.dx_process_mm),
        "both": norm(loads.dx_both_mm),
        "remaining": norm(loads.dx_mm),
    }


def _compensation_block(job, space, costmap, plans, program, before, compensated) -> dict:
    """The summary ``compensation`` entry: deviation before and after, iterations, and the
    residual under a force 20 % above the model for the plan and the baseline."""
    kinds = program.kind
    return {
        "before": cutting_stats(np.linalg.norm(before.dx_mm, axis=1), kinds),
        "after": cutting_stats(compensated.residual_mm, kinds),
        "after_max_deg": float(np.max(compensated.residual_deg[is_kind(kinds, CUTTING)])),
        "iterations": int(compensated.iterations),
        "residual_force_plus20_mm": {
            "plan": force_error_residual(job, space, costmap, plans.planned),
            "baseline": force_error_residual(job, space, costmap, plans.baseline),
        },
    }


def _summary(
    job, settings, costmap, costmap_seconds, plans, program, files, extra, passes=None
) -> dict:
    planned, baseline = plans.planned, plans.baseline
    return build_summary(
        job=job.name,
        program=program.name,
        planner=(Planner.grid if plans.fallback else settings.planner).value,
        objective=settings.objective.value,
        seed=planned.seed,
        rmp_version=__version__,
        costmap=costmap_stats(costmap, costmap_seconds),
        plan={
            "seconds": float(planned.seconds),
            "points": program.n_points,
            "mean_dev_mm": float(planned.mean_mm),
            "max_dev_mm": float(planned.max_mm),
            "mechanical_work": float(planned.work),
            "objective_value": float(planned.value),
            "fallback": plans.fallback,
            **ends_entries(planned),
        },
        baseline={
            "valid": bool(baseline.valid),
            "mean_dev_mm": float(baseline.mean_mm),
            "max_dev_mm": float(baseline.max_mm),
            "mechanical_work": float(baseline.work),
        },
        files=files,
        optimum_objective_value=None if plans.optimum is None else float(plans.optimum.value),
        executable_baseline=_executable_entry(plans.executable),
        warnings=_warnings(job, plans, passes),
        planner_requested=settings.planner_choice.requested,
        planner_fallback=settings.planner_choice.fallback,
        extra=extra,
    )


def _executable_entry(path: PlannedPath | None) -> dict | None:
    """The ``executable_baseline`` entry of the summary (None: no constant orientation)."""
    if path is None:
        return None
    return {
        "dalpha_start_deg": float(path.extra["dalpha_start_deg"]),
        "mean_dev_mm": float(path.mean_mm),
        "max_dev_mm": float(path.max_mm),
        "mechanical_work": float(path.work),
    }


def write_outputs(
    job: Job,
    out_dir: Path,
    settings: Settings,
    costmap: CostMap,
    costmap_seconds: float,
    plans: Plans,
    motion: Motion,
    compensated: CompensatedMotion | None = None,
    space: RmpSpace | None = None,
    passes: list[PassRun] | None = None,
    drawing: Drawing | None = None,
    costmap_csv: list[FileBeside | None] | None = None,
    before: PathLoads | None = None,
) -> dict:
    """Write every output of a planned job into ``out_dir`` (all or nothing); returns the
    summary. With ``compensated`` the program holds its pre-deflected targets. The program's
    header names the planner that made the path (the grid after a fallback). ``passes`` (a
    job using the entry and pass parameters) adds the per-pass cost maps, the ``pass``/``kind``
    columns of ``path.csv`` and the summary's ``entry`` and ``passes``; ``costmap``/``plans``
    are then pass 1's. ``drawing`` draws the plots and scene.glb (by default here, when the
    settings ask for plots). ``costmap_csv``: the passes' costmap.csv made beside the run
    (:func:`costmap_csv_beside`; None or a None entry: made here). ``before``: the loads
    along ``motion`` (``path_loads``), if known."""
    run = motion if compensated is None else compensated.motion
    made_by = settings
    if plans.fallback is not None:
        made_by = replace(settings, planner_request=Planner.grid.value)
    program = program_from_motion(
        job, run, made_by, plans.planned.seed, __version__, compensated=compensated is not None
    )
    if passes is not None and len(passes) > 1:
        program.passes = pass_index([r.motion for r in passes])
    before = path_loads(job, motion) if before is None else before
    loads = before if compensated is None else path_loads(job, run)
    extra = {"deviation": _deviation_block(job, program, loads)}
    if passes is not None:
        extra["entry"] = entry_block(job)
        extra["passes"] = passes_block(passes)
    if compensated is not None:
        space = space or RmpSpace.from_job(job)
        extra["compensation"] = _compensation_block(
            job, space, costmap, plans, program, before, compensated
        )
    drawing = drawing or Drawing(job, settings)
    drawing.motion_known(costmap, plans, program, before, compensated)
    drawing.prepare()
    patterns = [*krl_file_patterns(program.name), *FIXED_FILES, *PASS_FILE_PATTERNS]
    with atomic_output_dir(out_dir, replace_patterns=patterns) as tmp:
        # the tables first: costmap.csv made beside the run is then in place (or, when its
        # child failed, made here with the child's file gone) before anything else is written
        tables = _write_tables(tmp, costmap, program, loads, compensated, passes, costmap_csv)
        files = [p.name for p in write_krl(program, tmp, settings.max_lines, job.product.edge_ids)]
        files += tables + drawing.write(tmp)
        files.append("summary.json")
        summary = _summary(
            job, settings, costmap, costmap_seconds, plans, program, files, extra, passes
        )
        write_summary(tmp / "summary.json", summary)
    return summary
