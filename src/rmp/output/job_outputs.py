"""All outputs of one planned job, written all-or-nothing into its folder.

From the job, the cost map, the planned path (with the grid optimum and the baseline beside it)
and the motion that executes it: the KRL program, ``costmap.csv``, ``path.csv``,
``summary.json`` and the plots.
"""

from __future__ import annotations

import numpy as np

from rmp.options import job_setting
from rmp.output.krl import DEFAULT_MAX_LINES, krl_file_patterns, write_krl
from rmp.output.outdir import atomic_output_dir
from rmp.output.program import RobotProgram, make_program_name
from rmp.output.summary import build_summary, costmap_stats, write_summary
from rmp.output.tables import write_costmap_csv, write_path_csv

#: Orientation speed of the in-place corner turns when the job does not set one, deg/s.
DEFAULT_CORNER_SPEED_DEG_S = 30.0
#: Blending distance of the path points when the job does not set one, mm.
DEFAULT_CDIS_MM = 0.5
#: The files every run writes besides the KRL program (for removing outputs of earlier runs).
FIXED_FILES = ("costmap.csv", "path.csv", "summary.json", "costmap.png", "deviation.png")

_CUT = ("plunge", "path", "corner")


def robot_program(
    job, motion, planned, options, rmp_version: str, planner_note: str | None = None
) -> RobotProgram:
    """Fill a :class:`RobotProgram` from the job's cell and process and the planned motion."""
    from rmp.resource import status_turn, xyzabc_from_pose

    cell, process = job.cell, job.process
    robot, ee = cell.robot, cell.end_effector
    status, turn = status_turn(robot, motion.q)
    home = getattr(cell, "home_rad", None)
    return RobotProgram(
        name=make_program_name(job.name),
        job=job.name,
        planner=options.planner,
        objective=options.objective,
        seed=getattr(planned, "seed", None),
        rmp_version=rmp_version,
        tool_number=int(cell.tool_number),
        base_number=int(cell.base_number),
        tool_xyzabc=xyzabc_from_pose(np.asarray(ee.T_flange_tcp, float)),
        spindle_output=int(cell.spindle_output),
        spindle_dwell_s=float(cell.spindle_dwell_s),
        home_deg=np.degrees(np.asarray(robot.home if home is None else home, float)),
        feed_m_s=float(process.feed_mm_min) / 60000.0,
        entering_feed_m_s=float(process.entering_feed_mm_min) / 60000.0,
        ori_speed_deg_s=job_setting(job, "corner_speed_deg_s", DEFAULT_CORNER_SPEED_DEG_S),
        cdis_mm=job_setting(job, "cdis_mm", DEFAULT_CDIS_MM),
        T_base_tcp=motion.T_base_tcp,
        q=motion.q,
        status=status,
        turn=turn,
        kind=motion.kind,
        edge=motion.edge,
        k=motion.k,
        dalpha_deg=motion.dalpha_deg,
        T_base_BASE=np.asarray(getattr(cell, "T_base_krl_base", np.eye(4)), float),
        T_world_base=np.asarray(getattr(cell, "T_world_base", np.eye(4)), float),
        planner_note=planner_note,
    )


def _baseline_dx(costmap, baseline) -> np.ndarray:
    """TCP deviation of the baseline from the map (NaN where its rotation is off the grid)."""
    j = np.asarray(baseline.j, int)
    rows = np.arange(j.size)
    dx = np.asarray(costmap.dx_mm, float)[rows, np.clip(j, 0, None)]
    return np.where((j >= 0)[:, None], dx, np.nan)


def _baseline_valid(costmap, baseline) -> np.ndarray:
    """Validity of every baseline state on the map, shape (n_k,)."""
    j = np.asarray(baseline.j, int)
    rows = np.arange(j.size)
    return (j >= 0) & np.asarray(costmap.valid, bool)[rows, np.clip(j, 0, None)]


def _warnings(job, planned, baseline) -> list[str]:
    out = [str(w) for w in getattr(job, "warnings", ()) or ()]
    out += [str(w) for w in getattr(job.process, "warnings", ()) or ()]
    if not planned.valid:
        out += [f"planned path: {v}" for v in planned.violations]
    if baseline is not None and not baseline.valid:
        first = baseline.violations[0] if baseline.violations else "infeasible"
        out.append(f"the non-optimised baseline is not feasible ({first})")
    return out


def write_job_outputs(
    *,
    job,
    out_dir,
    options,
    costmap,
    costmap_seconds: float,
    planned,
    optimum,
    baseline,
    motion,
    rmp_version: str,
    max_lines: int = DEFAULT_MAX_LINES,
    planner_choice=None,
) -> dict:
    """Write every output of a planned job into ``out_dir`` (all or nothing); returns the summary.

    Parameters
    ----------
    job : Job
    out_dir : path-like
    options : PlanOptions
        ``planner``, ``objective`` and ``plots`` are used.
    costmap : CostMap
    costmap_seconds : float
    planned, optimum, baseline : PlannedPath (optimum may be None)
    motion : MotionPoints
        ``T_base_tcp (N, 4, 4)``, ``q (N, 6)``, ``kind``, ``edge``, ``k``, ``dalpha_deg``.
    rmp_version : str
    max_lines : int
        Line limit of one KRL module.
    planner_choice : PlannerChoice or None
        The request behind ``options.planner`` (the planner that ran); None: it was asked for.
    """
    from rmp.output.plots import plot_costmap, plot_deviation
    from rmp.pipeline import path_loads
    from rmp.planner_choice import PlannerChoice

    choice = planner_choice or PlannerChoice(options.planner, options.planner)
    program = robot_program(job, motion, planned, options, rmp_version, choice.header_note())
    loads = path_loads(job, motion)
    cut = np.isin(program.kind, _CUT)
    on_path = np.isin(program.kind, ("plunge", "path"))
    labels = tuple(getattr(job.product, "labels", ()) or ()) or tuple(job.product.edge_ids)
    patterns = [*krl_file_patterns(program.name), *FIXED_FILES]
    with atomic_output_dir(out_dir, replace_patterns=patterns) as tmp:
        written = [p.name for p in write_krl(program, tmp, max_lines, job.product.edge_ids)]
        write_costmap_csv(tmp / "costmap.csv", costmap)
        write_path_csv(
            tmp / "path.csv",
            k=program.k[cut],
            dalpha_deg=program.dalpha_deg[cut],
            T_base_tcp=program.T_base_tcp[cut],
            q=program.q[cut],
            status=program.status[cut],
            turn=program.turn[cut],
            tau_Nmm=loads["tau_Nmm"][cut],
            dq_rad=loads["dq_rad"][cut],
            dx_mm=loads["dx_mm"][cut],
        )
        written += ["costmap.csv", "path.csv"]
        if getattr(options, "plots", True):
            title = f"{job.name}: {options.planner} / {options.objective}"
            has_base = baseline is not None
            plot_costmap(
                tmp / "costmap.png", costmap, planned.k, planned.dalpha_deg,
                baseline.k if has_base else None, baseline.dalpha_deg if has_base else None,
                edge_labels=labels, title=title,
            )  # fmt: skip
            plot_deviation(
                tmp / "deviation.png", program.k[on_path], loads["dx_mm"][on_path],
                baseline.k if has_base else None,
                _baseline_dx(costmap, baseline) if has_base else None,
                costmap=costmap, edge_labels=labels, title=title,
                baseline_valid=_baseline_valid(costmap, baseline) if has_base else None,
            )  # fmt: skip
            written += ["costmap.png", "deviation.png"]
        written.append("summary.json")
        summary = build_summary(
            job=job.name,
            program=program.name,
            planner=options.planner,
            objective=options.objective,
            seed=getattr(planned, "seed", None),
            rmp_version=rmp_version,
            costmap=costmap_stats(costmap, costmap_seconds),
            plan={
                "seconds": float(planned.seconds),
                "points": program.n_points,
                "mean_dev_mm": float(planned.mean_mm),
                "max_dev_mm": float(planned.max_mm),
                "mechanical_work": float(planned.work),
                "objective_value": float(planned.value),
            },
            baseline={
                "valid": bool(baseline.valid) if baseline is not None else False,
                "mean_dev_mm": float(baseline.mean_mm) if baseline is not None else None,
                "max_dev_mm": float(baseline.max_mm) if baseline is not None else None,
                "mechanical_work": float(baseline.work) if baseline is not None else None,
            },
            files=written,
            optimum_objective_value=None if optimum is None else float(optimum.value),
            warnings=_warnings(job, planned, baseline),
            planner_requested=choice.requested,
            planner_fallback=choice.fallback,
        )
        write_summary(tmp / "summary.json", summary)
    return summary
