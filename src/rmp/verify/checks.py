"""The checks of ``rmp verify``, each ``check_x(context) -> Check``, run in :data:`CHECKS` order.

* setup — every motion runs with the cell's ``TOOL_DATA``/``BASE_DATA``; a tool frame given in
  the header equals the end-effector's flange → TCP frame;
* base frame — the header's ``BASE_DATA[n]`` is the job's workpiece frame in ``$WORLD`` and its
  ``$ROBROOT`` the cell's robot base (the E6POS are solved in the job's workpiece frame);
* load data — every motion runs with ``$LOAD=LOAD_DATA[n]`` of the tool, and the header's
  ``LOAD_DATA[n]`` holds the tool file's mass, centre of mass and inertia;
* reachable — every E6POS has a joint solution with its Status (and the solution's Status is it);
* turn — the Turn matches the signs of the solved joints;
* joint limits — every target (E6POS and E6AXIS) within the axis ranges;
* path position — the TCP of every path and corner point within ``tol_mm`` of the job's milling
  path: the segment of its edge (ProductModel start → end) shifted by the process offset (Eq. 2);
* tool axis — the tool axis within ``tol_deg`` of the edge's tool axis (Eq. 1-2);
* path coverage — the path points of every edge reach its start and end;
* status — no Status change along a LIN motion (so none inside an edge);
* joint speed — mean joint speed of every LIN motion at the programmed speeds within the
  robot's maxima: time = max(distance / $VEL.CP, swivel / $VEL.ORI1, rotation / $VEL.ORI2);
* spindle — the spindle output on for every cutting motion, with the dwell waited before;
* spindle speed — the speed the program sets before cutting (``$ANOUT[n]`` × the spindle's
  maximum, or the argument of the cell's subprogram) is the process XML's;
* gouge — from the approach point to the retract point, the cutter and its shank meet the
  workpiece mesh only within the planned a_p × a_e strip (:mod:`rmp.motion.gouge`).
* collisions — no robot envelope, tool solid or the cutter comes closer than the clearance to
  the table, a fixture or (except the cutter) the workpiece along any motion, PTPs sampled in
  joint space and LINs in Cartesian space (:mod:`rmp.motion.collisions`).

Approach, retract and home motions are exempt from the path checks, not from the others.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.job.model import Job
from rmp.job.scene import collision_scene
from rmp.krl import grammar
from rmp.krl.reader import KrlMotion, KrlProgram
from rmp.motion.collisions import first_move_hit
from rmp.motion.gouge import (
    GougeCheckTooLarge,
    feed_frames_along,
    gouge_message,
    motion_gouge,
)
from rmp.motion.kinds import CUTTING, KINDS
from rmp.motion.timing import lin_joint_speeds
from rmp.resource import abc_from_matrix, pose_from_xyzabc
from rmp.tolerances import (
    ANOUT_STEP,
    DWELL_TOL_S,
    HEADER_FRAME_TOL,
    HEADER_LOAD_TOL,
    LIMIT_MARGIN_TOL_DEG,
    SPEED_RATIO_TOL,
    SPINDLE_CALL_STEP_RPM,
)
from rmp.verify.passes import entry_problems, pass_gaps, pass_of
from rmp.verify.path import PathFit, PathGeometry, edge_gaps
from rmp.verify.report import Check
from rmp.verify.targets import Targets


@dataclass(frozen=True)
class VerifyContext:
    """What every check reads: the job, the program, its solved targets and its path fit.

    ``T_path (N, 4, 4)`` are the TCP poses the path checks measure: the targets, or for a
    compensated program the predicted loaded TCP (:mod:`rmp.verify.compensation`).
    """

    job: Job
    program: KrlProgram
    targets: Targets
    geometry: PathGeometry
    path: PathFit
    tol_mm: float
    tol_deg: float
    T_path: np.ndarray

    @property
    def motions(self) -> list[KrlMotion]:
        return self.program.motions


def _fmt(value: float, spec: str) -> str:
    return "n/a" if value is None or not np.isfinite(value) else format(value, spec)


def _where(m: KrlMotion) -> str:
    name = m.point or "inline target"
    return f"{name} ({m.module} line {m.line})"


def _tool_header_problem(ctx: VerifyContext) -> str | None:
    """How a header ``TOOL_DATA`` differs from the cell's tool (None: same or not given)."""
    cell = ctx.job.cell
    tool_hdr = ctx.program.header_frames.get(grammar.TOOL_DATA)
    if tool_hdr is None:
        return None
    T_ft = np.asarray(cell.end_effector.T_flange_tcp, float)
    hdr = pose_from_xyzabc(np.array(tool_hdr[1]))
    d_pos = float(np.linalg.norm(hdr[:3, 3] - T_ft[:3, 3]))
    cos = (np.trace(hdr[:3, :3].T @ T_ft[:3, :3]) - 1) / 2
    d_rot = float(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    if tool_hdr[0] == int(cell.tool_number) and not (
        d_pos > HEADER_FRAME_TOL or d_rot > HEADER_FRAME_TOL
    ):
        return None
    abc = abc_from_matrix(T_ft[:3, :3])
    return (
        f"header TOOL_DATA[{tool_hdr[0]}] differs from the cell's tool "
        f"(X {T_ft[0, 3]:.4f}, Y {T_ft[1, 3]:.4f}, Z {T_ft[2, 3]:.4f}, "
        f"A {abc[0]:.5f}, B {abc[1]:.5f}, C {abc[2]:.5f})"
    )


def check_setup(ctx: VerifyContext) -> Check:
    """Every motion with the cell's tool and base; the header's tool frame is the cell's."""
    motions = ctx.motions
    tool_no, base_no = int(ctx.job.cell.tool_number), int(ctx.job.cell.base_number)
    wrong = [m for m in motions if m.tool != tool_no or m.base != base_no]
    problems = []
    if wrong:
        m = wrong[0]
        problems.append(
            f"{len(wrong)} motions not with TOOL_DATA[{tool_no}]/BASE_DATA[{base_no}] "
            f"(first {_where(m)}: tool {m.tool}, base {m.base})"
        )
    tool = _tool_header_problem(ctx)
    if tool is not None:
        problems.append(tool)
    if problems:
        text = "; ".join(problems)
    elif motions:
        text = f"TOOL_DATA[{tool_no}], BASE_DATA[{base_no}] as in the cell"
    else:
        text = "no motions in the program"
    return Check("setup", not problems and len(motions) > 0, text)


def _frame_error(values, T) -> tuple[float, float]:
    """Position (mm) and rotation (deg) distance of a header frame X..C from the pose ``T``."""
    hdr = pose_from_xyzabc(np.array(values, float))
    d_pos = float(np.linalg.norm(hdr[:3, 3] - T[:3, 3]))
    cos = (np.trace(hdr[:3, :3].T @ T[:3, :3]) - 1) / 2
    return d_pos, float(np.degrees(np.arccos(np.clip(cos, -1, 1))))


def _frame_values(T) -> str:
    x, y, z = T[:3, 3]
    a, b, c = abc_from_matrix(T[:3, :3])
    return f"X {x:.4f}, Y {y:.4f}, Z {z:.4f}, A {a:.5f}, B {b:.5f}, C {c:.5f}"


def check_base_frame(ctx: VerifyContext) -> Check:
    """The header's ``BASE_DATA[n]`` is the job's workpiece frame, its ``$ROBROOT`` the cell's."""
    job, frames = ctx.job, ctx.program.header_frames
    wanted = {
        grammar.BASE_DATA: (int(job.cell.base_number), job.T_world_part, "the workpiece frame"),
        grammar.ROBROOT: (0, job.cell.T_world_base, "the cell's robot base"),
    }
    problems, worst = [], 0.0
    for table, (number, T, what) in wanted.items():
        name = table if table == grammar.ROBROOT else grammar.data_ref(table, number)
        hdr = frames.get(table)
        if hdr is None:
            problems.append(f"the header states no {name}")
            continue
        d_pos, d_rot = _frame_error(hdr[1], np.asarray(T, float))
        worst = max(worst, d_pos, d_rot)
        if hdr[0] != number or max(d_pos, d_rot) > HEADER_FRAME_TOL:
            problems.append(
                f"header {table}{'' if table == grammar.ROBROOT else f'[{hdr[0]}]'} is not "
                f"{what} ({_frame_values(np.asarray(T, float))}; off by {d_pos:.4f} mm, "
                f"{d_rot:.5f} deg)"
            )
    n = int(job.cell.base_number)
    text = "; ".join(problems) or (
        f"BASE_DATA[{n}] = the job's workpiece frame in $WORLD, $ROBROOT = the cell's robot base"
    )
    return Check("base frame", not problems, text, worst, "mm/deg")


def _load_problem(ctx: VerifyContext) -> str | None:
    """How the header's load data differ from the tool file's (None: they agree)."""
    cell, hdr = ctx.job.cell, ctx.program.header_load
    ee, number = cell.end_effector, int(cell.load_number)
    if hdr is None:
        return f"the header states no LOAD_DATA[{number}]"
    j = np.zeros(3) if ee.inertia_kg_m2 is None else np.asarray(ee.inertia_kg_m2, float)
    want = np.concatenate([[ee.mass_kg], ee.com_mm, ee.inertia_abc_deg, j])
    got = np.concatenate([[hdr[1]], hdr[2], hdr[3]])
    if hdr[0] != number or np.max(np.abs(got - want)) > HEADER_LOAD_TOL:
        return (
            f"header LOAD_DATA[{hdr[0]}] differs from the tool's (M {ee.mass_kg:g} kg, CM "
            f"{', '.join(f'{v:g}' for v in (*ee.com_mm, *ee.inertia_abc_deg))}, J "
            f"{', '.join(f'{v:g}' for v in j)})"
        )
    return None


def check_load(ctx: VerifyContext) -> Check:
    """Every motion with ``$LOAD=LOAD_DATA[n]`` of the tool; the header's load is the tool's."""
    number = int(ctx.job.cell.load_number)
    wrong = [m for m in ctx.motions if m.load != number]
    problems = []
    if wrong:
        problems.append(
            f"{len(wrong)} motions not with LOAD_DATA[{number}] (first {_where(wrong[0])}: "
            f"load {wrong[0].load})"
        )
    header = _load_problem(ctx)
    if header is not None:
        problems.append(header)
    ee = ctx.job.cell.end_effector
    text = "; ".join(problems) or (
        f"LOAD_DATA[{number}] selected for every motion, M {ee.mass_kg:g} kg as in the tool file"
    )
    return Check("load data", not problems and len(ctx.motions) > 0, text)


def check_reachable(ctx: VerifyContext) -> Check:
    """Every E6POS solved for its Status, and the solution has that Status."""
    t = ctx.targets
    n_pos = int(np.count_nonzero(t.is_pos))
    unreach = np.flatnonzero(t.is_pos & (~t.solved | (t.status_solved != t.status)))
    first = f"; first failure {_where(ctx.motions[unreach[0]])}" if unreach.size else ""
    return Check(
        "reachable",
        unreach.size == 0,
        f"{n_pos - unreach.size} of {n_pos} E6POS solved with their Status{first}",
        float(unreach.size),
        "targets",
    )


def check_turn(ctx: VerifyContext) -> Check:
    """Every Turn fits the signs of its solved joints."""
    tb = np.flatnonzero(ctx.targets.turn_bad)
    text = (
        "Turn matches the signs of the solved joints at every E6POS"
        if tb.size == 0
        else f"{tb.size} targets whose Turn fits no joint solution within the limits; "
        f"first {_where(ctx.motions[tb[0]])}"
    )
    return Check("turn", tb.size == 0, text, float(tb.size), "targets")


def check_joint_limits(ctx: VerifyContext) -> Check:
    """Smallest margin of every solved target to the axis ranges (deg)."""
    t, robot = ctx.targets, ctx.job.cell.robot
    if not np.any(t.solved):
        return Check("joint limits", False, "no solved targets", None, "deg")
    q_min, q_max = np.asarray(robot.q_min, float), np.asarray(robot.q_max, float)
    margin = np.minimum(t.q - q_min, q_max - t.q)  # (N, 6) rad
    margin_deg = np.degrees(np.where(t.solved[:, None], margin, np.nan))
    i_w, j_w = divmod(int(np.nanargmin(margin_deg)), 6)
    worst = float(margin_deg[i_w, j_w])
    return Check(
        "joint limits",
        worst >= -LIMIT_MARGIN_TOL_DEG,
        f"worst margin {worst:.3f} deg (A{j_w + 1} at {_where(ctx.motions[i_w])})",
        worst,
        "deg",
    )


_NO_PATH = "no path motions found"


def check_path_position(ctx: VerifyContext) -> Check:
    """Path and corner targets, and the middle of every cutting LIN, within ``tol_mm``."""
    fit, tol_mm = ctx.path, ctx.tol_mm
    if fit.idx.size == 0:
        text = f"{_NO_PATH} (no {grammar.fold_open(grammar.EDGE)} sections): nothing to check"
        return Check("path position", False, text, None, "mm")
    worst_t = float(fit.target_mm.max())
    worst_m = float(fit.middle_mm.max()) if fit.middle_mm.size else 0.0
    i_t = fit.idx[int(np.argmax(fit.target_mm))]
    text = (
        f"max {_fmt(worst_t, '.4f')} mm at the targets ({_where(ctx.motions[i_t])}), "
        f"{_fmt(worst_m, '.4f')} mm between them; limit {tol_mm:g} mm, {fit.idx.size} points"
    )
    if fit.middle_mm.size and worst_m > tol_mm:
        text += f"; LIN to {_where(ctx.motions[fit.seg[int(np.argmax(fit.middle_mm))]])} "
        text += "leaves the path"
    if fit.bad_edge:
        text += f"; {len(fit.bad_edge)} motions name edges the job does not have"
    ok = worst_t <= tol_mm and worst_m <= tol_mm and not fit.bad_edge
    return Check("path position", ok, text, max(worst_t, worst_m), "mm")


def check_tool_axis(ctx: VerifyContext) -> Check:
    """Tool axis of path and corner targets within ``tol_deg`` of their edges' (Eq. 1-2)."""
    fit, tol_deg = ctx.path, ctx.tol_deg
    if fit.idx.size == 0:
        return Check("tool axis", False, _NO_PATH, None, "deg")
    worst = fit.axis_deg.max()
    i_a = fit.idx[int(np.argmax(fit.axis_deg))]
    return Check(
        "tool axis",
        bool(worst <= tol_deg) and not fit.bad_edge,
        f"max {_fmt(worst, '.5f')} deg from the edge's tool axis (limit {tol_deg:g} deg) "
        f"at {_where(ctx.motions[i_a])}",
        float(worst),
        "deg",
    )


def check_path_coverage(ctx: VerifyContext) -> Check:
    """Every edge milled from start to end.

    Every cutting target counts for each edge it lies on (a junction point ends one edge and
    starts the next; the plunge target starts the first).
    """
    if ctx.path.idx.size == 0:
        return Check("path coverage", False, _NO_PATH, None, "mm")
    cut = np.array([i for i, m in enumerate(ctx.motions) if m.kind in CUTTING], int)
    gaps = edge_gaps(ctx.geometry, ctx.T_path[cut, :3, 3], ctx.tol_mm)
    worst = int(np.argmax(gaps))
    ids = ctx.job.product.edge_ids
    label = f"edge {worst + 1}" + (f" ({ids[worst]})" if worst < len(ids) else "")
    ok = bool(gaps.max() <= ctx.tol_mm)
    text = (
        f"every edge milled from start to end (worst gap {gaps.max():.4f} mm, {label})"
        if ok
        else f"{label} not milled end to end: {gaps.max():.4f} mm missing"
    )
    return Check("path coverage", ok, text, float(gaps.max()), "mm")


def check_status(ctx: VerifyContext) -> Check:
    """No Status change along a LIN motion (so none inside an edge)."""
    motions, s = ctx.motions, ctx.targets.status_run
    changes = [
        i
        for i in range(1, len(motions))
        if motions[i].command == "LIN" and s[i] >= 0 and s[i - 1] >= 0 and s[i] != s[i - 1]
    ]
    if not changes:
        used = sorted({int(v) for v, m in zip(s, motions, strict=True)
                       if v >= 0 and m.command == "LIN"})  # fmt: skip
        text = f"S {', '.join(map(str, used)) or '-'} constant along every LIN motion"
    else:
        inside = sum(motions[i].kind == grammar.KIND_EDGE for i in changes)
        first = changes[0]
        text = (
            f"{len(changes)} Status changes on LIN motions ({inside} inside edges); first "
            f"{_where(motions[first])}: S {s[first - 1]} -> {s[first]}"
        )
    return Check("status", not changes, text, float(len(changes)), "changes")


def _worst_joint_speed(ctx: VerifyContext, lin: np.ndarray) -> tuple[float, str]:
    """Largest ratio of joint speed to the axis maximum over LIN motions ``lin``, and where."""
    motions, t = ctx.motions, ctx.targets
    qdot_max = np.asarray(ctx.job.cell.robot.qdot_max, float)
    v = np.array([motions[i].vel_cp for i in lin]) * 1000.0  # mm/s
    o1 = np.array([motions[i].vel_ori1 or np.inf for i in lin])
    o2 = np.array([motions[i].vel_ori2 or np.inf for i in lin])
    T_tcp, q = t.T_tcp, t.q
    speed = lin_joint_speeds(T_tcp[lin - 1], T_tcp[lin], q[lin] - q[lin - 1], v, o1, o2)
    ratio = speed / qdot_max
    i_w, j_w = divmod(int(np.argmax(ratio)), 6)
    where = (
        f"A{j_w + 1} {np.degrees(speed[i_w, j_w]):.2f} of {np.degrees(qdot_max[j_w]):.0f} "
        f"deg/s at {_where(motions[lin[i_w]])}"
    )
    return float(ratio[i_w, j_w]), where


def check_joint_speed(ctx: VerifyContext) -> Check:
    """Mean joint speeds of every LIN at its programmed speeds within the robot's maxima."""
    motions, solved = ctx.motions, ctx.targets.solved
    lin = [i for i in range(1, len(motions)) if motions[i].command == "LIN"]
    if not lin:
        return Check("joint speed", True, "no LIN motions", 0.0, "%")
    no_vel = [i for i in lin if motions[i].vel_cp is None]
    unsolved = [i for i in lin if not (solved[i] and solved[i - 1])]
    timed = np.array([i for i in lin if i not in set(no_vel) | set(unsolved)], int)
    worst, where = _worst_joint_speed(ctx, timed) if timed.size else (0.0, "")
    problems = []
    if no_vel:
        problems.append(f"{len(no_vel)} LIN motions without $VEL.CP")
    if unsolved:
        problems.append(f"{len(unsolved)} LIN motions between unsolved targets")
    text = f"worst {100 * worst:.1f} % of the axis maximum" + (f" ({where})" if where else "")
    if problems:
        text += "; " + "; ".join(problems)
    ok = worst <= 1.0 + SPEED_RATIO_TOL and not problems
    return Check("joint speed", ok, text, 100 * worst, "%")


def check_spindle(ctx: VerifyContext) -> Check:
    """The spindle output on for every cutting motion, with the cell's dwell waited before."""
    output, dwell_s = int(ctx.job.cell.spindle_output), float(ctx.job.cell.spindle_dwell_s)
    cutting = [m for m in ctx.motions if m.kind in CUTTING]
    if not cutting:
        return Check("spindle", False, "no cutting motions found", None, "s")
    off = [m for m in cutting if m.output_on(output) is None]
    on = [m.output_on(output) for m in cutting if m.output_on(output) is not None]
    waited = min(on) if on else 0.0
    if off:
        text = f"$OUT[{output}] off for {len(off)} cutting motions; first {_where(off[0])}"
    else:
        text = (
            f"$OUT[{output}] on for every cutting motion, {waited:.3f} s dwell before cutting "
            f"(cell: {dwell_s:.3f} s)"
        )
    return Check("spindle", not off and waited >= dwell_s - DWELL_TOL_S, text, waited, "s")


def _speed_set(m: KrlMotion, spindle) -> float | None:
    """The spindle speed (1/min) in force at motion ``m`` by the cell's interface (None: unset)."""
    if spindle.kind == "call":
        args = dict(m.calls).get(spindle.subprogram.upper())
        try:
            return None if args is None else float(args)
        except ValueError:
            return None
    value = dict(m.anouts).get(int(spindle.output))
    return None if value is None else value * float(spindle.max_rpm)


def check_spindle_speed(ctx: VerifyContext) -> Check:
    """Every cutting motion runs at the process XML's spindle speed, set by the cell's interface."""
    spindle, rpm = ctx.job.cell.spindle_speed, float(ctx.job.process.spindle_speed_rpm)
    if spindle is None:
        return Check("spindle speed", True, "the cell sets no spindle speed in the program")
    cutting = [m for m in ctx.motions if m.kind in CUTTING]
    if not cutting:
        return Check("spindle speed", False, "no cutting motions found", None, "1/min")
    if spindle.kind == "call":
        how, tol = f"{spindle.subprogram}(n)", 0.5 * SPINDLE_CALL_STEP_RPM
    else:
        how = f"$ANOUT[{spindle.output}] x {spindle.max_rpm:g} 1/min"
        tol = 0.5 * ANOUT_STEP * float(spindle.max_rpm)
    speeds = [_speed_set(m, spindle) for m in cutting]
    bad = [(m, v) for m, v in zip(cutting, speeds, strict=True) if v is None or abs(v - rpm) > tol]
    worst = max((abs(v - rpm) for v in speeds if v is not None), default=float("nan"))
    if bad:
        m, v = bad[0]
        got = "no speed set" if v is None else f"{v:.1f} 1/min"
        text = f"{len(bad)} cutting motions not at {rpm:g} 1/min ({how}); first {_where(m)}: {got}"
    else:
        text = f"{rpm:g} 1/min by {how} for every cutting motion, as in the process XML"
    return Check("spindle speed", not bad, text, worst, "1/min")


def check_gouge(ctx: VerifyContext) -> Check:
    """Cutter and shank against the job's workpiece mesh from the approach to the retract."""
    if ctx.job.mesh is None:
        return Check("gouge", True, "the job has no workpiece mesh: nothing to check", None, "mm")
    idx = np.array(
        [i for i, m in enumerate(ctx.motions) if m.kind in KINDS and ctx.targets.solved[i]], int
    )
    if idx.size < 2:
        return Check("gouge", False, f"{_NO_PATH}: nothing to check", None, "mm")
    T = ctx.T_path[idx]
    kinds = np.array([ctx.motions[i].kind for i in idx])
    try:
        g = motion_gouge(ctx.job, T, kinds, feed_frames_along(T))
    except GougeCheckTooLarge as exc:
        text = f"skipped: the motion would need samples {exc.spacing_mm:.3g} mm apart"
        return Check("gouge", True, text, None, "mm")
    if g is None:
        text = f"cutter and shank within the planned strip along {idx.size} motions"
        return Check("gouge", True, text, 0.0, "mm")
    where = f"on the motion to {_where(ctx.motions[idx[g.seg + 1]])}"
    return Check("gouge", False, gouge_message(ctx.job, g, where), g.depth_mm, "mm")


def check_collisions(ctx: VerifyContext) -> Check:
    """No collision along the motions, in execution order from the first target."""
    job, t = ctx.job, ctx.targets
    solved = np.flatnonzero(t.solved)
    clearance = job.settings.get("collision_clearance_mm")
    clearance = job.cell.clearance_mm if clearance is None else float(clearance)
    scene = collision_scene(job, clearance)
    if solved.size == 0:
        return Check("collisions", False, "no solved targets", None, "")
    commands = np.array([ctx.motions[i].command for i in solved])
    q, T = t.q[solved], t.T_tcp[solved]
    T_flange_tcp = job.cell.end_effector.T_flange_tcp
    hit = first_move_hit(scene, T_flange_tcp, q[0], q[1:], T[1:], commands[1:])
    if hit is None:
        names = ", ".join(o.label for o in scene.obstacles) or "no obstacles"
        return Check(
            "collisions", True, f"every motion clear by {clearance:g} mm of {names}", 0.0, ""
        )
    i = solved[hit.move + 1] if hit.move >= 0 else solved[0]
    where = _where(ctx.motions[i]) if hit.move >= 0 else "the return to the first target"
    return Check("collisions", False, f"{hit.pair} in the motion to {where}", 1.0, "")


#: The checks in report order.
def check_passes(ctx: VerifyContext) -> Check:
    """As many passes as the process asks for, each milling its contour at its depth end to end
    (the targets on it: ``path position``)."""
    entry = ctx.job.process.entry
    step = entry.step_mm or ctx.job.process.depth_mm
    n_prog = int(pass_of(ctx.motions).max()) if ctx.motions else 0
    gaps = pass_gaps(ctx.job, ctx.motions, ctx.T_path, ctx.tol_mm)
    worst = max(gaps) if gaps else 0.0
    depths = ", ".join(f"{(i + 1) * step:.4g}" for i in range(entry.n_passes))
    ok = n_prog == entry.n_passes and worst <= ctx.tol_mm
    text = (
        f"{n_prog} pass(es) in the program, {entry.n_passes} in the process (depths {depths} mm, "
        f"a_p {step:.4g} mm); worst unmilled length of a pass {worst:.4f} mm"
    )
    return Check("passes", bool(ok), text, float(worst), "mm")


def check_entries(ctx: VerifyContext) -> Check:
    """Lead-in/out arcs tangent to the path on the side without material, the ramp at its
    angle, the overlap at its length, every entry move at the entering feed."""
    e = ctx.job.process.entry
    problems = entry_problems(ctx.job, ctx.motions, ctx.T_path, ctx.tol_mm, ctx.tol_deg)
    what = f"lead-in {e.lead_in}, lead-out {e.lead_out}, overlap {e.overlap_mm:g} mm"
    if problems:
        return Check("entries", False, f"{what}: {problems[0]}", None, "")
    return Check("entries", True, f"{what}: as the process asks", None, "")


CHECKS = (
    check_setup,
    check_base_frame,
    check_load,
    check_reachable,
    check_turn,
    check_joint_limits,
    check_path_position,
    check_tool_axis,
    check_path_coverage,
    check_passes,
    check_entries,
    check_status,
    check_joint_speed,
    check_spindle,
    check_spindle_speed,
    check_gouge,
    check_collisions,
)
