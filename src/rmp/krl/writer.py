"""KUKA KRL writer for a KR C4 (KSS 8.x): ``<NAME>.src`` (motion) and ``<NAME>.dat`` (points).

Program structure (every block is a ``;FOLD`` so the KUKA editor shows it folded, and
:mod:`rmp.krl.reader` can tell the sections apart)::

    DEF NAME( )
    ;FOLD RMP HEADER     job, planner, objective, seed, rmp version; $ROBROOT, BASE_DATA,
                         TOOL_DATA and LOAD_DATA the controller must hold; spindle, feeds
    ;FOLD INI            BAS(#INITMOV,0), $TOOL, $LOAD, $BASE, $ORI_TYPE=#VAR, $APO.CDIS, ...
    ;FOLD HOME           PTP to the home E6AXIS
    ;FOLD APPROACH       PTP above the start (E6POS with Status and Turn)
    ;FOLD SPINDLE ON     the speed ($ANOUT[n]=rpm/max or NAME(rpm)), $OUT[n]=TRUE, WAIT SEC
    ;FOLD PLUNGE         $VEL.CP = entering feed, LIN down to the start (of the lead-in)
    ;FOLD LEADIN | RAMP  lead-in arc (LINs) or ramp at the entering feed (rmp.motion.entry)
    ;FOLD EDGE m (id)    $VEL.CP = feed, LIN ... C_DIS, last point of the edge without C_DIS
    ;FOLD CORNER m-m+1   $VEL.ORI1/2 set, LIN turning in place at the corner point (exact stop)
    ;FOLD OVERLAP        past the start of a closed contour, at the feed
    ;FOLD LEADOUT        lead-out arc (LINs) or ramp, at the feed
    ;FOLD RETRACT        LIN up at the entering (or retract) feed
                         (several depth passes: APPROACH ... RETRACT once per pass, each
                         inside ;FOLD PASS i OF n)
    ;FOLD SPINDLE OFF    $OUT[n]=FALSE ($ANOUT[n]=0.0)
    ;FOLD HOME           PTP home
    END

Every target is a ``DECL E6POS XP<i>`` (X, Y, Z in mm with 4 decimals, A, B, C in degrees with
5 decimals, the Status and Turn of the joint solution, E1..E6 0.0) in the ``.dat``, expressed in
``$BASE``, the workpiece frame. A program longer than ``max_lines`` lines is split: the edge and
corner motions go into separate modules ``NAME_P01.src/.dat``, ``NAME_P02`` ... (three or more
digits from 100 parts on, the name cut so every module name keeps within KRL's 24 characters),
each at most ``max_lines`` lines,
called in order from the main program (a KR C4 resolves a module name called from a program in
the same folder; every module keeps its own data list). Files use CRLF line ends and ASCII,
and the output is byte-identical for identical input (no timestamps).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rmp.krl import grammar as g
from rmp.krl.grammar import COMPENSATED_HEADER, ascii_line, corner_title, edge_title, fold_open
from rmp.krl.program import KRL_NAME_MAX, LoadData, RobotProgram, SpindleCommand, is_krl_name
from rmp.resource import abc_from_matrix
from rmp.settings import DEFAULT_MAX_LINES

#: Smallest accepted line limit (a part needs room for its header and a few motions).
MIN_MAX_LINES = 100
#: Line end of KRL files (the KR C4's Windows convention).
EOL = "\r\n"
#: Name of the home E6AXIS point in every main ``.dat``.
HOME_POINT = "XHOMERMP"


def fmt_num(value: float, decimals: int) -> str:
    """Fixed-point text of ``value`` with ``decimals`` decimals, ``-0.0…`` normalised to ``0.0…``.

    >>> fmt_num(-0.00001, 4)
    '0.0000'
    """
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"cannot write the non-finite number {value!r} to KRL")
    text = f"{value:.{decimals}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text


def fmt_mm(value: float) -> str:
    return fmt_num(value, 4)


def fmt_deg(value: float) -> str:
    return fmt_num(value, 5)


def frame_aggregate(xyz_mm, abc_deg) -> str:
    """``{X ..,Y ..,Z ..,A ..,B ..,C ..}`` (a KRL FRAME)."""
    x, y, z = (fmt_mm(v) for v in xyz_mm)
    a, b, c = (fmt_deg(v) for v in abc_deg)
    return f"{{X {x},Y {y},Z {z},A {a},B {b},C {c}}}"


def e6pos_aggregate(xyz_mm, abc_deg, status: int, turn: int) -> str:
    """``{X ..,Y ..,Z ..,A ..,B ..,C ..,S n,T n,E1 0.0,...,E6 0.0}`` (a KRL E6POS)."""
    ext = ",".join(f"E{i} 0.0" for i in range(1, 7))
    return f"{frame_aggregate(xyz_mm, abc_deg)[:-1]},S {int(status)},T {int(turn)},{ext}}}"


def e6axis_aggregate(axes_deg) -> str:
    """``{A1 ..,...,A6 ..,E1 0.0,...,E6 0.0}`` (a KRL E6AXIS), degrees."""
    axes = ",".join(f"A{i + 1} {fmt_deg(v)}" for i, v in enumerate(axes_deg))
    ext = ",".join(f"E{i} 0.0" for i in range(1, 7))
    return f"{{{axes},{ext}}}"


def point_name(index: int) -> str:
    """Name of the ``index``-th (0-based) motion point: ``XP1``, ``XP2``, ..."""
    return f"XP{index + 1}"


def part_digits(n_parts: int) -> int:
    """Digits of the part numbers of a program split into ``n_parts``: 2, or more from 100."""
    return max(2, len(str(int(n_parts))))


def part_name(name: str, part: int, n_parts: int = 1) -> str:
    """Module name of split part ``part`` (1-based) of ``n_parts``: ``NAME_P01``, ``NAME_P001``.

    The program name is cut so that the name keeps within :data:`KRL_NAME_MAX` characters.
    """
    digits = part_digits(n_parts)
    return f"{name[: KRL_NAME_MAX - 2 - digits]}_P{part:0{digits}d}"


def _folded(title: str, lines: list[str]) -> list[str]:
    """``lines`` inside the fold ``title``."""
    return [fold_open(title), *lines, g.ENDFOLD]


@dataclass(frozen=True)
class _Motion:
    cmd: str  # "PTP" or "LIN"
    index: int  # program point index
    blend: bool  # C_DIS
    section: str  # fold title
    vel_cp: float | None  # $VEL.CP of a LIN
    corner: bool  # restate $VEL.ORI1/2 before it
    outer: str | None = None  # the fold of its depth pass (programs of several passes)


def _retract_feed(program: RobotProgram) -> float:
    return program.retract_feed_m_s or program.entering_feed_m_s


def _edge_motions(program: RobotProgram, edge_ids) -> dict[int, _Motion]:
    """LIN along the edge of every path point, blended (C_DIS) into a next point on that edge:
    ``{point index: motion}`` (each edge's fold title made once)."""
    kind, edge = program.kind.tolist(), [int(e) for e in program.edge]
    n, cdis = program.n_points, program.cdis_mm > 0
    titles: dict[int, str] = {}
    out = {}
    for i in (i for i, kd in enumerate(kind) if kd == "path"):
        e = edge[i]
        nxt = i + 1
        blend = cdis and nxt < n and kind[nxt] == "path" and edge[nxt] == e
        if e not in titles:
            eid = edge_ids[e] if edge_ids is not None and 0 <= e < len(edge_ids) else None
            titles[e] = edge_title(e, eid)
        out[i] = _Motion("LIN", i, bool(blend), titles[e], program.feed_m_s, False)
    return out


def _corner_motion(program: RobotProgram, i: int, path_idx: np.ndarray) -> _Motion:
    """In-place LIN turn of corner point ``i``, titled by the path edges on either side."""
    edge = program.edge
    before, after = path_idx[path_idx < i], path_idx[path_idx > i]
    e_from = int(edge[before[-1]]) if before.size else int(edge[i])
    e_to = int(edge[after[0]]) if after.size else e_from + 1
    return _Motion("LIN", i, False, corner_title(e_from, e_to), program.feed_m_s, True)


def _motions(program: RobotProgram, edge_ids) -> list[_Motion]:
    """The motion statements in order: which command, blending, velocity and section per point
    (and the ``PASS n`` fold around its depth pass when the program has several)."""
    out = _section_motions(program, edge_ids)
    if program.passes is None:
        return out
    n = int(np.max(program.passes))
    return [replace(m, outer=g.pass_title(int(program.passes[m.index]), n)) for m in out]


def _section_motions(program: RobotProgram, edge_ids) -> list[_Motion]:
    path_idx = np.flatnonzero(program.kind == "path")
    along = _edge_motions(program, edge_ids)
    out: list[_Motion] = []
    for i, kd in enumerate(program.kind.tolist()):
        if kd == "approach":
            out.append(_Motion("PTP", i, False, g.APPROACH, None, False))
        elif kd in ("plunge", "leadin", "ramp"):
            out.append(_Motion("LIN", i, False, kd.upper(), program.entering_feed_m_s, False))
        elif kd in ("overlap", "leadout"):
            out.append(_Motion("LIN", i, False, kd.upper(), program.feed_m_s, False))
        elif kd == "path":
            out.append(along[i])
        elif kd == "corner":
            out.append(_corner_motion(program, i, path_idx))
        else:  # retract
            out.append(_Motion("LIN", i, False, g.RETRACT, _retract_feed(program), False))
    return out


class _Module:
    """Lines of one ``.src`` module and the points its ``.dat`` declares."""

    def __init__(self, name: str):
        self.name = name
        self.lines: list[str] = []
        self.points: list[int] = []
        self.home = False
        self.open_fold: str | None = None
        self.outer: str | None = None
        self.vel_cp: float | None = None

    def add(self, line: str) -> None:
        self.lines.append(line)

    def fold(self, title: str | None) -> None:
        """Close the open section fold and open ``title`` (None: only close)."""
        if self.open_fold == title:
            return
        if self.open_fold is not None:
            self.lines.append(g.ENDFOLD)
        if title is not None:
            self.lines.append(fold_open(title))
        self.open_fold = title

    def close(self) -> None:
        """Close the open section fold and the pass fold around it."""
        self.fold(None)
        if self.outer is not None:
            self.lines.append(g.ENDFOLD)
        self.outer = None

    def motion(self, m: _Motion, program: RobotProgram) -> None:
        """Append motion ``m``: its pass and section folds, the speeds that change, the
        statement."""
        if m.outer != self.outer:
            self.close()
            if m.outer is not None:
                self.lines.append(fold_open(m.outer))
            self.outer = m.outer
        entering = self.open_fold != m.section
        self.fold(m.section)
        if m.cmd == "LIN" and m.vel_cp is not None and m.vel_cp != self.vel_cp:
            self.add(f"$VEL.CP={fmt_num(m.vel_cp, 6)}")
            self.vel_cp = m.vel_cp
        if m.corner and entering:
            self.lines += _ori_lines(program)
        self.add(f"{m.cmd} {point_name(m.index)}" + (" C_DIS" if m.blend else ""))
        self.points.append(m.index)


def _ori_lines(program: RobotProgram) -> list[str]:
    ori = fmt_num(program.ori_speed_deg_s, 3)
    return [f"$VEL.ORI1={ori}", f"$VEL.ORI2={ori}"]


def _frame_text(T: np.ndarray) -> str:
    """A pose (4, 4) as a KRL FRAME aggregate."""
    return frame_aggregate(T[:3, 3], abc_from_matrix(T[:3, :3]))


def _load_field(load: LoadData) -> str:
    """``LOAD_DATA[n]={M ..,CM {..},J {..}}`` (J 0 when the tool file gives none)."""
    cm = frame_aggregate(load.cm_xyzabc[:3], load.cm_xyzabc[3:])
    j = (0.0, 0.0, 0.0) if load.j_kg_m2 is None else load.j_kg_m2
    j_text = f"{{X {fmt_num(j[0], 4)},Y {fmt_num(j[1], 4)},Z {fmt_num(j[2], 4)}}}"
    return g.load_field(load.number, fmt_num(load.mass_kg, 3), cm, j_text)


def _spindle_header(program: RobotProgram) -> str:
    """Header line of the spindle: output, dwell and how the speed is set."""
    text = (
        f"; spindle: $OUT[{program.spindle_output}], dwell {fmt_num(program.spindle_dwell_s, 3)} s"
    )
    sp = program.spindle_speed
    if sp is None:
        return text + ", speed not set by the program"
    speed = f", {fmt_num(sp.rpm, 1)} 1/min"
    if sp.call is not None:
        return text + f"{speed} by {_speed_statement(sp)}"
    return text + f"{speed} by {_speed_statement(sp)} ({fmt_num(sp.max_rpm, 1)} 1/min at 1.0)"


def _header_lines(program: RobotProgram, n_parts: int) -> list[str]:
    """The ``RMP HEADER`` fold: what wrote the program and what the controller must hold."""
    seed = "none" if program.seed is None else str(int(program.seed))
    T_world_krlbase = program.T_world_base @ program.T_base_krlbase
    tool = frame_aggregate(program.tool_xyzabc[:3], program.tool_xyzabc[3:])
    tool_field = g.data_field(g.TOOL_DATA, program.tool_number, tool)
    base_field = g.data_field(g.BASE_DATA, program.base_number, _frame_text(T_world_krlbase))
    load = program.load
    load_lines = [] if load is None else [
        f"; {_load_field(load)} (tool load in $FLANGE: kg, mm, deg, kg m^2"
        + ("; J not in the tool file)" if load.j_kg_m2 is None else ")")
    ]  # fmt: skip
    return _folded(
        g.HEADER,
        [
            f"; {program.name}: milling program written by rmp {ascii_line(program.rmp_version)}",
            f"; job: {ascii_line(program.job)}",
            f"; planner: {ascii_line(program.planner)}, "
            f"objective: {ascii_line(program.objective)}, seed: {seed}",
            *([f"; {ascii_line(program.planner_note)}"] if program.planner_note else []),
            f"; points: {program.n_points}, modules: {1 + n_parts}",
            "; the controller must hold these frames and data:",
            f"; {g.robroot_field(_frame_text(program.T_world_base))} (robot base in $WORLD)",
            f"; {base_field} (workpiece frame in $WORLD: the points are in it)",
            f"; {tool_field} (flange to TCP)",
            *load_lines,
            _spindle_header(program),
            f"; feed {fmt_num(program.feed_m_s, 6)} m/s, entering feed "
            f"{fmt_num(program.entering_feed_m_s, 6)} m/s, "
            f"retract feed {fmt_num(_retract_feed(program), 6)} m/s",
            f"; corner turns {fmt_num(program.ori_speed_deg_s, 3)} deg/s, "
            f"C_DIS {fmt_mm(program.cdis_mm)} mm",
            *([f"; {COMPENSATED_HEADER}"] if program.compensated else []),
        ],
    )


def _ini_lines(program: RobotProgram) -> list[str]:
    """The ``INI`` fold: BAS initialisation, tool, load, base, orientation control, speeds."""
    return _folded(
        g.INI,
        [
            "BAS(#INITMOV,0)",
            f"BAS(#VEL_PTP,{fmt_num(program.ptp_vel_pct, 1)})",
            f"$TOOL={g.data_ref(g.TOOL_DATA, program.tool_number)}",
            *(
                []
                if program.load is None
                else [f"$LOAD={g.data_ref(g.LOAD_DATA, program.load.number)}"]
            ),
            f"$BASE={g.data_ref(g.BASE_DATA, program.base_number)}",
            "$ORI_TYPE=#VAR",
            "$ADVANCE=3",
            f"$APO.CDIS={fmt_mm(program.cdis_mm)}",
            *_ori_lines(program),
        ],
    )


def _home_lines() -> list[str]:
    return _folded(g.HOME, [f"PTP {HOME_POINT}"])


def _speed_statement(sp: SpindleCommand) -> str:
    """``$ANOUT[n]=value`` or ``NAME(rpm)``: the statement that sets the spindle speed."""
    if sp.call is not None:
        return f"{sp.call}({fmt_num(sp.rpm, 1)})"
    return f"$ANOUT[{sp.output}]={fmt_num(sp.anout_value, 6)}"


def _spindle_on_lines(program: RobotProgram) -> list[str]:
    sp = program.spindle_speed
    return _folded(
        g.SPINDLE_ON,
        [
            *([] if sp is None else [_speed_statement(sp)]),
            f"$OUT[{program.spindle_output}]=TRUE",
            f"WAIT SEC {fmt_num(program.spindle_dwell_s, 3)}",
        ],
    )


def _spindle_off_lines(program: RobotProgram) -> list[str]:
    sp = program.spindle_speed
    stop = [] if sp is None or sp.output is None else [f"$ANOUT[{sp.output}]=0.0"]
    return _folded(g.SPINDLE_OFF, [f"$OUT[{program.spindle_output}]=FALSE", *stop])


def _src_lines(module: _Module, comment: str | None = None) -> list[str]:
    """Every line of the module's ``.src``."""
    lines = ["&ACCESS RVP", "&REL 1", f"DEF {module.name}( )"]
    if comment:
        lines.append(f"; {comment}")
    return [*lines, *module.lines, "END"]


def _dat_lines(module: _Module, program: RobotProgram, pose_text: list[str]) -> list[str]:
    """Every line of the module's ``.dat``: the home point (main only) and its motion points."""
    decls = [f"DECL E6AXIS {HOME_POINT}={e6axis_aggregate(program.home_deg)}"] * module.home
    decls += [f"DECL E6POS {point_name(i)}={pose_text[i]}" for i in module.points]
    return ["&ACCESS RVP", "&REL 1", f"DEFDAT {module.name} PUBLIC", *_folded(g.POINTS, decls),
            "ENDDAT"]  # fmt: skip


def _text(lines: list[str]) -> str:
    return EOL.join(lines) + EOL


#: :func:`e6pos_aggregate` as one format (X, Y, Z with 4 decimals, A, B, C with 5, S, T).
_E6POS = (
    "{X %.4f,Y %.4f,Z %.4f,A %.5f,B %.5f,C %.5f,S %d,T %d,"
    + ",".join(f"E{i} 0.0" for i in range(1, 7))
    + "}"
)


def _no_negative_zero(x: np.ndarray, decimals: int) -> np.ndarray:
    """``x`` with every value whose text at ``decimals`` is ``-0.0…`` made ``0.0`` (what
    :func:`fmt_num` writes for it)."""
    x = np.array(x, float)
    flat = x.reshape(-1)
    for i in np.flatnonzero(np.signbit(flat) & (np.abs(flat) < 10.0**-decimals)):
        if float(f"{flat[i]:.{decimals}f}") == 0.0:
            flat[i] = 0.0
    return x


def _pose_texts(program: RobotProgram) -> list[str]:
    """E6POS aggregates of every point, expressed in $BASE (the text of
    :func:`e6pos_aggregate`, formatted row by row)."""
    T = np.linalg.inv(program.T_base_krlbase) @ program.T_base_tcp
    if not np.all(np.isfinite(T)):
        raise ValueError("motion points contain non-finite values")
    abc = _no_negative_zero(np.asarray(abc_from_matrix(T[:, :3, :3]), float), 5)
    xyz = _no_negative_zero(T[:, :3, 3], 4)
    st = np.column_stack([program.status, program.turn]).astype(int)
    rows = np.column_stack([xyz, abc]).tolist()
    return [_E6POS % (*r, *q) for r, q in zip(rows, st.tolist(), strict=True)]


def _check_arguments(program: RobotProgram, max_lines: int) -> None:
    if max_lines < MIN_MAX_LINES:
        raise ValueError(f"max_lines must be at least {MIN_MAX_LINES}")
    if not is_krl_name(program.name):
        raise ValueError(f"program name {program.name!r} is not a valid KRL name")


def _is_cutting(m: _Motion) -> bool:
    return m.section.startswith((g.EDGE, g.CORNER))


def render_krl(
    program: RobotProgram, max_lines: int = DEFAULT_MAX_LINES, edge_ids=None
) -> dict[str, str]:
    """The text of every KRL file of ``program``: ``{file name: text}`` in writing order.

    Parameters
    ----------
    program : RobotProgram
    max_lines : int
        Longest ``.src`` module; a longer program is split into ``NAME_P01`` ... parts.
    edge_ids : sequence of str, optional
        Stable ids of the job's edges, shown in the edge fold titles.
    """
    max_lines = int(max_lines)
    _check_arguments(program, max_lines)
    poses = _pose_texts(program)
    modules = _modules(program, _motions(program, edge_ids), max_lines)
    files: dict[str, str] = {}
    for j, mod in enumerate(modules):
        files[f"{mod.name}.src"] = _text(_src_lines(mod, _part_comment(program, j, len(modules))))
        files[f"{mod.name}.dat"] = _text(_dat_lines(mod, program, poses))
    return files


def _part_comment(program: RobotProgram, j: int, n_modules: int) -> str | None:
    """Comment line of module ``j`` (0: the main program, which has none)."""
    return None if j == 0 else f"part {j} of {n_modules - 1} of {program.name}"


def _modules(program: RobotProgram, motions: list[_Motion], max_lines: int) -> list[_Module]:
    """The main module alone when it fits in ``max_lines``, else the main and its parts."""
    main = _build_main(program, motions, None)
    cut = [pos for pos, m in enumerate(motions) if _is_cutting(m)]
    if len(_src_lines(main)) <= max_lines or not cut:
        return [main]
    cut_range = (cut[0], cut[-1])
    parts = _balanced_parts(program, motions[cut[0] : cut[-1] + 1], max_lines)
    main = _build_main(program, motions, [p.name for p in parts], cut_range)
    if len(_src_lines(main)) > max_lines:
        raise ValueError("max_lines is too small for the main program's calls")
    return [main, *parts]


def _balanced_parts(program: RobotProgram, cut_motions: list[_Motion], max_lines: int):
    """Parts of the smallest line limit that needs no more parts than the greedy packing.

    Starting from the mean part length plus the part overhead and one motion, the limit grows
    by the most lines one motion adds until the part count is the greedy one.
    """
    parts = _build_parts(program, cut_motions, max_lines)
    step = _motion_lines_max(program)
    total = sum(len(p.lines) for p in parts)
    limit = min(max_lines, _part_overhead(program) + total // len(parts) + step)
    while limit < max_lines:
        balanced = _build_parts(program, cut_motions, limit)
        if len(balanced) == len(parts):
            return balanced
        limit += step
    return parts


def _build_main(program, motions, part_names, cut_range=None) -> _Module:
    """The main module: header, INI, home, the motions (or the part calls), spindle, home."""
    main = _Module(program.name)
    main.home = True
    main.lines += _header_lines(program, len(part_names or ()))
    main.lines += _ini_lines(program)
    main.lines += _home_lines()
    spindle_on = False
    for pos, m in enumerate(motions):
        # the spindle runs from the first cutting motion until the tool is retracted
        if m.section != g.APPROACH and not spindle_on:
            main.fold(None)
            main.lines += _spindle_on_lines(program)
            spindle_on = True
        if cut_range is not None and cut_range[0] <= pos <= cut_range[1]:
            if pos == cut_range[0]:
                _call_parts(main, part_names)
            continue
        main.motion(m, program)
    main.close()
    if spindle_on:
        main.lines += _spindle_off_lines(program)
    main.lines += _home_lines()
    return main


def _call_parts(main: _Module, part_names: list[str]) -> None:
    main.fold(g.PATH)
    main.lines += [f"{name}( )" for name in part_names]
    main.vel_cp = None  # the parts set their own


def _restate(program: RobotProgram, vel_cp: float | None) -> list[str]:
    """Settings at the start of a part, so each part runs the same whatever called it."""
    lines = [f"$APO.CDIS={fmt_mm(program.cdis_mm)}", *_ori_lines(program)]
    if vel_cp is not None:
        lines.append(f"$VEL.CP={fmt_num(vel_cp, 6)}")
    return lines


def _part_overhead(program: RobotProgram) -> int:
    """Lines of a part besides its body: the ``.src`` frame with its comment, the closing fold."""
    frame = _src_lines(_Module(part_name(program.name, 1)), _part_comment(program, 1, 2))
    return len(frame) + 1


def _motion_lines_max(program: RobotProgram) -> int:
    """Most lines one motion adds to a module: a fold change, ``$VEL.CP``, ``$VEL.ORI1/2``, LIN."""
    probe = _Module(program.name)
    probe.open_fold = g.PLUNGE
    outer = None if program.passes is None else g.pass_title(1, 1)
    probe.outer = None if outer is None else "?"  # a pass fold closes and one opens
    probe.motion(
        _Motion("LIN", 0, True, corner_title(0, 1), program.feed_m_s, True, outer), program
    )
    return len(probe.lines)


def _new_part(program: RobotProgram, parts: list[_Module]) -> _Module:
    """Next part module, restating the settings and the speed the previous part ended with."""
    vel = parts[-1].vel_cp if parts else None
    part = _Module(part_name(program.name, len(parts) + 1))
    part.lines += _restate(program, vel)
    part.vel_cp = vel
    parts.append(part)
    return part


def _build_parts(program, motions, max_lines: int) -> list[_Module]:
    """Pack the cutting motions greedily into modules of at most ``max_lines`` lines.

    A motion goes into the current part when the part, its overhead and the most lines a
    motion can add stay within the limit.
    """
    room = max_lines - _part_overhead(program) - _motion_lines_max(program)
    parts: list[_Module] = []
    cur: _Module | None = None
    for m in motions:
        if cur is not None and len(cur.lines) > room:
            cur.close()
            cur = None
        if cur is None:
            cur = _new_part(program, parts)
        cur.motion(m, program)
    if cur is not None:
        cur.close()
    for j, part in enumerate(parts):  # the number of parts fixes the digits of their names
        part.name = part_name(program.name, j + 1, len(parts))
    return parts


def write_krl(
    program: RobotProgram, out_dir, max_lines: int = DEFAULT_MAX_LINES, edge_ids=None
) -> list[Path]:
    """Write ``program`` as KRL files into ``out_dir``; returns the paths, main ``.src`` first.

    See :func:`render_krl` for the parameters.
    """
    out = Path(out_dir)
    paths = []
    for name, text in render_krl(program, max_lines=max_lines, edge_ids=edge_ids).items():
        path = out / name
        path.write_bytes(text.encode("ascii"))
        paths.append(path)
    return paths


def krl_file_patterns(name: str) -> list[str]:
    """Globs of every file :func:`write_krl` may write for program ``name`` (for clean-ups)."""
    out = [f"{name}.src", f"{name}.dat"]
    for digits in range(2, 8):  # up to 9 999 999 parts
        stem = f"{name[: KRL_NAME_MAX - 2 - digits]}_P{'[0-9]' * digits}"
        out += [f"{stem}.src", f"{stem}.dat"]
    return out
