"""``rmp verify``: check a KRL program against its job, independently of how it was planned.

The program is read back from the ``.src``/``.dat`` files (sub-programs followed), its targets
are solved (:func:`~rmp.verify.targets.solve_targets`), measured against the job's milling path
(:func:`~rmp.verify.path.fit_path`), and every check of :data:`~rmp.verify.checks.CHECKS` runs
on the result in order.
A compensated program (header) is checked on the predicted loaded TCP of its targets
(:mod:`rmp.verify.compensation`).
"""

from __future__ import annotations

import numpy as np

from rmp.job.model import Job
from rmp.krl.reader import KrlProgram, read_krl
from rmp.verify.checks import CHECKS, VerifyContext
from rmp.verify.compensation import path_poses
from rmp.verify.passes import fit_passes
from rmp.verify.path import path_geometry
from rmp.verify.report import Check, VerifyReport
from rmp.verify.targets import select_turn, solve_targets

__all__ = ["TOL_DEG", "TOL_MM", "Check", "VerifyReport", "select_turn", "verify_program"]

#: Default tolerances of the path position (mm) and tool-axis (deg) checks.
TOL_MM = 0.01
TOL_DEG = 0.01


def verify_context(
    program: KrlProgram,
    job: Job,
    T_base_krlbase=None,
    tol_mm: float = TOL_MM,
    tol_deg: float = TOL_DEG,
) -> VerifyContext:
    """Solve the targets of ``program`` and measure them against the milling path of ``job``.

    ``T_base_krlbase`` (4, 4) is ``$BASE`` in the robot base frame (default: the job's workpiece
    frame ``job.T_base_part``, which ``BASE_DATA`` holds).
    """
    cell = job.cell
    T = job.T_base_part if T_base_krlbase is None else T_base_krlbase
    targets = solve_targets(program.motions, cell.robot, cell.end_effector, np.asarray(T, float))
    geometry = path_geometry(job)
    T_path = path_poses(
        program.compensated, job, program.motions, targets.q, targets.solved, targets.T_tcp
    )
    fit = fit_passes(job, program.motions, T_path)  # loaded TCP if compensated
    return VerifyContext(job, program, targets, geometry, fit, tol_mm, tol_deg, T_path)


def verify_program(
    src_path,
    job: Job,
    *,
    T_base_krlbase=None,
    tol_mm: float = TOL_MM,
    tol_deg: float = TOL_DEG,
    krl: KrlProgram | None = None,
) -> VerifyReport:
    """Read a KRL program and check it against ``job`` (see :mod:`rmp.verify.checks`).

    Parameters
    ----------
    src_path : path-like
        Main ``.src`` file.
    job : Job
        The job it was planned for.
    T_base_krlbase : array-like, shape (4, 4), optional
        ``$BASE`` in the robot base frame; default: the job's workpiece frame.
    tol_mm, tol_deg : float
        Tolerances of the path position and tool-axis checks.
    krl : KrlProgram, optional
        ``src_path`` already read with :func:`~rmp.krl.reader.read_krl`.

    Raises
    ------
    InputError
        The program cannot be read.
    """
    program = read_krl(src_path) if krl is None else krl
    ctx = verify_context(program, job, T_base_krlbase, tol_mm, tol_deg)
    distance = np.full(len(program.motions), np.nan)
    distance[ctx.path.idx] = ctx.path.target_mm
    return VerifyReport(
        program.name,
        [str(p) for p in program.files],
        program.motions,
        ctx.targets.q,
        distance,
        [check(ctx) for check in CHECKS],
    )
