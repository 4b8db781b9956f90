"""KUKA KRL writer for a KR C4 (KSS 8.x): ``<NAME>.src`` (motion) and ``<NAME>.dat`` (points).

Program structure (every block is a ``;FOLD`` so the KUKA editor shows it folded, and
:mod:`rmp.krl.reader` can tell the sections apart)::

    DEF NAME( )
    ;FOLD RMP HEADER     job, planner, objective, seed, rmp version, TOOL/BASE data to hold
    ;FOLD INI            BAS(#INITMOV,0), $TOOL, $BASE, $ORI_TYPE=#VAR, $APO.CDIS, $VEL.ORI1/2
    ;FOLD HOME           PTP to the home E6AXIS
    ;FOLD APPROACH       PTP above the start (E6POS with Status and Turn)
    ;FOLD SPINDLE ON     $OUT[n]=TRUE, WAIT SEC dwell
    ;FOLD PLUNGE         $VEL.CP = entering feed, LIN down to the start
    ;FOLD EDGE m (id)    $VEL.CP = feed, LIN ... C_DIS, last point of the edge without C_DIS
    ;FOLD CORNER m-m+1   $VEL.ORI1/2 set, LIN turning in place at the corner point (exact stop)
    ;FOLD RETRACT        LIN up at the entering (or retract) feed
    ;FOLD SPINDLE OFF    $OUT[n]=FALSE
    ;FOLD HOME           PTP home
    END

Every target is a ``DECL E6POS XP<i>`` (X, Y, Z in mm with 4 decimals, A, B, C in degrees with
5 decimals, the Status and Turn of the joint solution, E1..E6 0.0) in the ``.dat``, expressed in
``$BASE``. A program longer than ``max_lines`` lines is split: the edge and corner motions go
into separate modules ``NAME_P01.src/.dat``, ``NAME_P02`` ..., each at most ``max_lines`` lines,
called in order from the main program (a KR C4 resolves a module name called from a program in
the same folder; every module keeps its own data list). Files use CRLF line ends and ASCII,
and the output is byte-identical for identical input (no timestamps).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rmp.krl.program import KRL_NAME_MAX, RobotProgram, is_krl_name
from rmp.resource import abc_from_matrix
from rmp.settings import DEFAULT_MAX_LINES

#: Header line of a program whose targets are pre-deflected (read by ``rmp verify``).
COMPENSATED_HEADER = "deflection compensation: offline, targets pre-deflected"
#: Smallest accepted line limit (a part needs room for its header and a few motions).
MIN_MAX_LINES = 100
#: Line end of KRL files (the KR C4's Windows convention).
EOL = "\r\n"
#: Name of the home E6AXIS point in every main ``.dat``.
HOME_POINT = "XHOMERMP"

# Section labels (fold titles) shared with the reader.
SECTION_HEADER = "RMP HEADER"
SECTION_APPROACH = "APPROACH"
SECTION_PLUNGE = "PLUNGE"
SECTION_EDGE = "EDGE"
SECTION_CORNER = "CORNER"
SECTION_RETRACT = "RETRACT"
SECTION_HOME = "HOME"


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


def _ascii(text: str) -> str:
    """Printable ASCII on one line (for comments)."""
    text = " ".join(str(text).split())
    return "".join(c if 32 <= ord(c) < 127 else "?" for c in text)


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


def part_name(name: str, part: int) -> str:
    """Module name of split part ``part`` (1-based): ``NAME_P01``."""
    return f"{name[: KRL_NAME_MAX - 4]}_P{part:02d}"


def edge_label(edge: int, edge_id: str | None = None) -> str:
    """Fold title of the motions along 0-based edge ``edge``: ``EDGE 1 (e7)``."""
    label = f"{SECTION_EDGE} {edge + 1}"
    if edge_id:
        safe = re.sub(r"[^A-Za-z0-9_.:-]+", "_", _ascii(edge_id))
        label += f" ({safe})"
    return label


def corner_label(from_edge: int, to_edge: int) -> str:
    """Fold title of the in-place turn between 0-based edges: ``CORNER 1-2``."""
    return f"{SECTION_CORNER} {from_edge + 1}-{to_edge + 1}"


@dataclass(frozen=True)
class _Motion:
    cmd: str  # "PTP" or "LIN"
    index: int  # program point index
    blend: bool  # C_DIS
    section: str  # fold title
    vel_cp: float | None  # $VEL.CP of a LIN
    corner: bool  # restate $VEL.ORI1/2 before it


def _motions(program: RobotProgram, edge_ids) -> list[_Motion]:
    """The motion statements in order: which command, blending, velocity and section per point."""
    kind, edge = program.kind, program.edge
    n = program.n_points
    retract_v = program.retract_feed_m_s or program.entering_feed_m_s
    # the path edge of every path point; for corners, the edges on either side
    path_idx = np.flatnonzero(kind == "path")
    out: list[_Motion] = []
    for i in range(n):
        kd = str(kind[i])
        if kd == "approach":
            out.append(_Motion("PTP", i, False, SECTION_APPROACH, None, False))
        elif kd == "plunge":
            out.append(_Motion("LIN", i, False, SECTION_PLUNGE, program.entering_feed_m_s, False))
        elif kd == "path":
            nxt = i + 1
            blend = (
                nxt < n
                and program.cdis_mm > 0
                and kind[nxt] == "path"
                and int(edge[nxt]) == int(edge[i])
            )
            e = int(edge[i])
            eid = edge_ids[e] if edge_ids is not None and 0 <= e < len(edge_ids) else None
            out.append(_Motion("LIN", i, bool(blend), edge_label(e, eid), program.feed_m_s, False))
        elif kd == "corner":
            before = path_idx[path_idx < i]
            after = path_idx[path_idx > i]
            e_from = int(edge[before[-1]]) if before.size else int(edge[i])
            e_to = int(edge[after[0]]) if after.size else e_from + 1
            out.append(_Motion("LIN", i, False, corner_label(e_from, e_to), program.feed_m_s, True))
        else:  # retract
            out.append(_Motion("LIN", i, False, SECTION_RETRACT, retract_v, False))
    return out


class _Module:
    """Lines of one ``.src`` module and the points its ``.dat`` declares."""

    def __init__(self, name: str):
        self.name = name
        self.lines: list[str] = []
        self.points: list[int] = []
        self.home = False
        self.open_fold: str | None = None
        self.vel_cp: float | None = None

    def add(self, line: str) -> None:
        self.lines.append(line)

    def fold(self, label: str | None) -> None:
        """Close the open section fold and open ``label`` (None: only close)."""
        if self.open_fold == label:
            return
        if self.open_fold is not None:
            self.lines.append(";ENDFOLD")
        if label is not None:
            self.lines.append(f";FOLD {label}")
        self.open_fold = label

    def motion(self, m: _Motion, program: RobotProgram) -> None:
        entering = self.open_fold != m.section
        self.fold(m.section)
        if m.cmd == "LIN" and m.vel_cp is not None and m.vel_cp != self.vel_cp:
            self.add(f"$VEL.CP={fmt_num(m.vel_cp, 6)}")
            self.vel_cp = m.vel_cp
        if m.corner and entering:
            ori = fmt_num(program.ori_speed_deg_s, 3)
            self.add(f"$VEL.ORI1={ori}")
            self.add(f"$VEL.ORI2={ori}")
        self.add(f"{m.cmd} {point_name(m.index)}" + (" C_DIS" if m.blend else ""))
        self.points.append(m.index)


def _header_lines(program: RobotProgram, n_parts: int) -> list[str]:
    T_world_krlbase = program.T_world_base @ program.T_base_krlbase
    base = frame_aggregate(T_world_krlbase[:3, 3], abc_from_matrix(T_world_krlbase[:3, :3]))
    root = frame_aggregate(
        program.T_world_base[:3, 3], abc_from_matrix(program.T_world_base[:3, :3])
    )
    tool = frame_aggregate(program.tool_xyzabc[:3], program.tool_xyzabc[3:])
    seed = "none" if program.seed is None else str(int(program.seed))
    retract_v = program.retract_feed_m_s or program.entering_feed_m_s
    lines = [
        f";FOLD {SECTION_HEADER}",
        f"; {program.name}: milling program written by rmp {_ascii(program.rmp_version)}",
        f"; job: {_ascii(program.job)}",
        f"; planner: {_ascii(program.planner)}, objective: {_ascii(program.objective)}, "
        f"seed: {seed}",
        f"; points: {program.n_points}, modules: {1 + n_parts}",
        "; the controller must hold these frames:",
        f"; TOOL_DATA[{program.tool_number}]={tool} (flange to TCP)",
        f"; BASE_DATA[{program.base_number}]={base} (in $WORLD; robot base {root})",
        f"; spindle: $OUT[{program.spindle_output}], dwell {fmt_num(program.spindle_dwell_s, 3)} s",
        f"; feed {fmt_num(program.feed_m_s, 6)} m/s, entering feed "
        f"{fmt_num(program.entering_feed_m_s, 6)} m/s, retract feed {fmt_num(retract_v, 6)} m/s",
        f"; corner turns {fmt_num(program.ori_speed_deg_s, 3)} deg/s, "
        f"C_DIS {fmt_mm(program.cdis_mm)} mm",
        ";ENDFOLD",
    ]
    if program.compensated:
        lines.insert(-1, f"; {COMPENSATED_HEADER}")
    return lines


def _ini_lines(program: RobotProgram) -> list[str]:
    ori = fmt_num(program.ori_speed_deg_s, 3)
    return [
        ";FOLD INI",
        "BAS(#INITMOV,0)",
        f"BAS(#VEL_PTP,{fmt_num(program.ptp_vel_pct, 1)})",
        f"$TOOL=TOOL_DATA[{program.tool_number}]",
        f"$BASE=BASE_DATA[{program.base_number}]",
        "$ORI_TYPE=#VAR",
        "$ADVANCE=3",
        f"$APO.CDIS={fmt_mm(program.cdis_mm)}",
        f"$VEL.ORI1={ori}",
        f"$VEL.ORI2={ori}",
        ";ENDFOLD",
    ]


def _src_text(module: _Module, comment: str | None = None) -> str:
    lines = ["&ACCESS RVP", "&REL 1", f"DEF {module.name}( )"]
    if comment:
        lines.append(f"; {comment}")
    lines += module.lines
    lines.append("END")
    return EOL.join(lines) + EOL


def _dat_text(module: _Module, program: RobotProgram, pose_text: list[str]) -> str:
    lines = ["&ACCESS RVP", "&REL 1", f"DEFDAT {module.name} PUBLIC", ";FOLD RMP POINTS"]
    if module.home:
        lines.append(f"DECL E6AXIS {HOME_POINT}={e6axis_aggregate(program.home_deg)}")
    for i in module.points:
        lines.append(f"DECL E6POS {point_name(i)}={pose_text[i]}")
    lines += [";ENDFOLD", "ENDDAT"]
    return EOL.join(lines) + EOL


def _pose_texts(program: RobotProgram) -> list[str]:
    """E6POS aggregates of every point, expressed in $BASE."""
    T = np.linalg.inv(program.T_base_krlbase) @ program.T_base_tcp
    if not np.all(np.isfinite(T)):
        raise ValueError("motion points contain non-finite values")
    abc = np.asarray(abc_from_matrix(T[:, :3, :3]), float)
    xyz = T[:, :3, 3]
    return [
        e6pos_aggregate(xyz[i], abc[i], program.status[i], program.turn[i])
        for i in range(program.n_points)
    ]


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
    if max_lines < MIN_MAX_LINES:
        raise ValueError(f"max_lines must be at least {MIN_MAX_LINES}")
    if not is_krl_name(program.name):
        raise ValueError(f"program name {program.name!r} is not a valid KRL name")
    poses = _pose_texts(program)
    motions = _motions(program, edge_ids)
    cutting = [m for m in motions if m.section.startswith((SECTION_EDGE, SECTION_CORNER))]
    first_cut = motions.index(cutting[0]) if cutting else len(motions)
    last_cut = motions.index(cutting[-1]) if cutting else len(motions) - 1

    # single module first; split only when it is too long
    main = _build_main(program, motions, None)
    if len(_src_text(main).split(EOL)) - 1 <= max_lines or not cutting:
        modules = [main]
    else:
        cut_motions = motions[first_cut : last_cut + 1]
        parts = _build_parts(program, cut_motions, max_lines)
        # balance: the smallest limit that needs no more parts than the greedy packing
        total = sum(len(p.lines) for p in parts)
        limit = min(max_lines, 6 + total // len(parts) + 6)
        while limit < max_lines:
            balanced = _build_parts(program, cut_motions, limit)
            if len(balanced) == len(parts):
                parts = balanced
                break
            limit += 6
        main = _build_main(program, motions, [p.name for p in parts], (first_cut, last_cut))
        if len(_src_text(main).split(EOL)) - 1 > max_lines:
            raise ValueError("max_lines is too small for the main program's calls")
        modules = [main, *parts]
    files: dict[str, str] = {}
    for j, mod in enumerate(modules):
        comment = None if j == 0 else f"part {j} of {len(modules) - 1} of {program.name}"
        files[f"{mod.name}.src"] = _src_text(mod, comment)
        files[f"{mod.name}.dat"] = _dat_text(mod, program, poses)
    return files


def _build_main(program, motions, part_names, cut_range=None) -> _Module:
    main = _Module(program.name)
    main.home = True
    main.lines += _header_lines(program, len(part_names or ()))
    main.lines += _ini_lines(program)
    main.lines += [f";FOLD {SECTION_HOME}", f"PTP {HOME_POINT}", ";ENDFOLD"]
    spindle_on = False
    for pos, m in enumerate(motions):
        # the spindle runs from the first cutting motion until the tool is retracted
        cuts = m.section != SECTION_APPROACH
        if cuts and not spindle_on:
            main.fold(None)
            main.lines += [
                ";FOLD SPINDLE ON",
                f"$OUT[{program.spindle_output}]=TRUE",
                f"WAIT SEC {fmt_num(program.spindle_dwell_s, 3)}",
                ";ENDFOLD",
            ]
            spindle_on = True
        if cut_range is not None and cut_range[0] <= pos <= cut_range[1]:
            if pos == cut_range[0]:
                main.fold("PATH")
                main.lines += [f"{name}( )" for name in part_names]
                main.vel_cp = None  # the parts set their own
            continue
        main.motion(m, program)
    main.fold(None)
    if spindle_on:
        main.lines += [
            ";FOLD SPINDLE OFF",
            f"$OUT[{program.spindle_output}]=FALSE",
            ";ENDFOLD",
        ]
    main.lines += [f";FOLD {SECTION_HOME}", f"PTP {HOME_POINT}", ";ENDFOLD"]
    return main


def _restate(program: RobotProgram, vel_cp: float | None) -> list[str]:
    """Settings at the start of a part, so each part runs the same whatever called it."""
    ori = fmt_num(program.ori_speed_deg_s, 3)
    lines = [f"$APO.CDIS={fmt_mm(program.cdis_mm)}", f"$VEL.ORI1={ori}", f"$VEL.ORI2={ori}"]
    if vel_cp is not None:
        lines.append(f"$VEL.CP={fmt_num(vel_cp, 6)}")
    return lines


def _build_parts(program, motions, max_lines: int) -> list[_Module]:
    """Pack the cutting motions greedily into modules of at most ``max_lines`` lines."""
    fixed = 5  # &ACCESS, &REL, DEF, part comment, END
    parts: list[_Module] = []
    cur: _Module | None = None
    for m in motions:
        # lines this motion adds: fold change (≤ 2), $VEL.CP (1), $VEL.ORI1/2 (2), the motion (1)
        need = 6
        if cur is not None and fixed + len(cur.lines) + need + 1 > max_lines:
            cur.fold(None)
            cur = None
        if cur is None:
            vel = parts[-1].vel_cp if parts else None
            cur = _Module(part_name(program.name, len(parts) + 1))
            cur.lines += _restate(program, vel)
            cur.vel_cp = vel
            parts.append(cur)
        cur.motion(m, program)
    if cur is not None:
        cur.fold(None)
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
    stem = name[: KRL_NAME_MAX - 4]
    return [f"{name}.src", f"{name}.dat", f"{stem}_P[0-9][0-9].src", f"{stem}_P[0-9][0-9].dat"]
