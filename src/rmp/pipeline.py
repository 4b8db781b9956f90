"""One job from file to program: Algorithm 2 end to end, then the outputs of ``rmp plan``.

1. Interpret the job (product, process, resource) and the RMP space (Eq. 13-14).
2. The deviation cost map on the (k, δα) grid (Eq. 7-11) with its validity layers.
3. Start and goal (Eq. 15) and the planner: T-RRT (the paper), the exact grid optimum, or the
   non-optimised baseline; the optimum and the baseline are reported beside every plan.
4. The motion that executes the plan (joint solutions, corner turns, approach and retract), the
   joint torques and deflections along it, and the files: KRL, CSVs, summary.json, plots — written
   to a temporary folder and moved into place only when everything succeeded.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from rmp import __version__
from rmp.errors import InfeasibleTaskError
from rmp.options import PlanOptions, job_setting

DEFAULT_RATE_DEG_PER_MM = 2.0


def plan_job(
    job_file: Path,
    out_dir: Path | None,
    options: PlanOptions,
    out_parent: Path | None = None,
) -> tuple[dict, Path]:
    """Plan ``job_file`` and write its outputs; returns (summary, the folder written).

    ``out_dir`` is the job's own folder; when it is None the folder is ``out_parent/<job name>``
    (``build/<job name>`` by default).
    """
    from rmp import output, planning
    from rmp.job import load_job
    from rmp.planner_choice import choose_planner
    from rmp.programming import build_motion
    from rmp.rmpspace import GridSpec, RmpSpace, build_costmap

    choice = choose_planner(options.planner)
    options = options.with_(planner=choice.planner)
    job = load_job(job_file, cells_dir=options.cells_dir)
    if out_dir is None:
        out_dir = (out_parent if out_parent is not None else Path("build")) / job.name
    space = RmpSpace.from_job(job)
    grid = GridSpec(
        dk=job_setting(job, "dk", 1.0, options.dk),
        dalpha_step_deg=job_setting(job, "dalpha_step_deg", 1.0, options.dalpha_step_deg),
        wrist_margin_deg=job_setting(job, "wrist_margin_deg", 5.0, options.wrist_margin_deg),
    )
    rate = job_setting(
        job, "max_rotation_rate_deg_per_mm", DEFAULT_RATE_DEG_PER_MM, options.rate_deg_per_mm
    )

    with _Progress(options.progress, job.name) as progress:
        t0 = time.perf_counter()
        given = [n for n, v in (("--dk", options.dk), ("--dalpha-step", options.dalpha_step_deg))
                 if v is not None]  # fmt: skip
        costmap = build_costmap(
            job, space, grid, on_progress=progress.costmap, grid_source="/".join(given) or None
        )
        costmap_seconds = time.perf_counter() - t0

        common = dict(objective=options.objective, rate_deg_per_mm=rate)
        if options.epsilon is not None:
            common["epsilon"] = options.epsilon
        progress.stage(f"planning ({options.planner}, {options.objective})")
        planned = planning.plan(
            costmap,
            planner=options.planner,
            seed=options.seed,
            time_limit_s=options.time_limit_s,
            **common,
        )
        if not planned.valid:
            what = "the baseline (δα = 0)" if options.planner == "none" else "the plan"
            reason = planned.violations[0] if planned.violations else "invalid"
            raise InfeasibleTaskError(f"{what} is not executable: {reason}", job.path)
        optimum = None
        if options.planner == "trrt" and options.compute_optimum:
            progress.stage("grid optimum")
            optimum = planning.plan(costmap, planner="grid", **common)
        elif options.planner == "grid":
            optimum = planned
        baseline = planning.plan(costmap, planner="none", **common)

        progress.stage("writing program and files")
        motion = build_motion(job, space, costmap, planned, job.cell.approach_mm)
        summary = output.write_job_outputs(
            job=job,
            out_dir=Path(out_dir),
            options=options,
            costmap=costmap,
            costmap_seconds=costmap_seconds,
            planned=planned,
            optimum=optimum,
            baseline=baseline,
            motion=motion,
            rmp_version=__version__,
            max_lines=options.max_lines,
            planner_choice=choice,
        )
    return summary, Path(out_dir)


class _Progress:
    """rich progress bars on stderr for one job (a no-op when disabled)."""

    def __init__(self, enabled: bool, name: str):
        self.enabled = enabled
        self.name = name
        self._bar = None
        self._stage = None

    def __enter__(self) -> _Progress:
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                Progress,
                SpinnerColumn,
                TaskProgressColumn,
                TimeElapsedColumn,
            )

            self._bar = Progress(
                SpinnerColumn(),
                "[progress.description]{task.description}",
                BarColumn(),
                TaskProgressColumn(),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self._bar.__enter__()
            self._map = self._bar.add_task(f"{self.name}: cost map", total=None)
        return self

    def costmap(self, done: int, total: int) -> None:
        if self._bar is not None:
            self._bar.update(self._map, completed=done, total=total)

    def stage(self, text: str) -> None:
        if self._bar is not None:
            if self._stage is not None:
                self._bar.update(self._stage, completed=1, total=1)
            self._stage = self._bar.add_task(f"{self.name}: {text}", total=None)

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)


def path_loads(job, motion) -> dict[str, np.ndarray]:
    """Joint torques, deflections and TCP deviation at every motion point (for path.csv)."""
    from rmp.resource import joint_deflection, joint_torques, tcp_deviation

    robot, ee = job.cell.robot, job.cell.end_effector
    force = motion.T_base_tcp[:, :3, :3] @ np.asarray(job.process.force_vector_N, float)
    in_cut = np.isin(motion.kind, ("plunge", "path", "corner"))
    force = np.where(in_cut[:, None], force, 0.0)  # no process force outside the material
    tau = joint_torques(robot, ee, motion.q, job.cell.gravity_base_mm_s2, force)
    dq = joint_deflection(robot.compliance, tau)
    dx = tcp_deviation(robot, ee, motion.q, dq)
    return {"tau_Nmm": tau, "dq_rad": dq, "dx_mm": dx}
