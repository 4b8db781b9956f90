"""KUKA KRL reader: a ``.src``/``.dat`` program back into its motion sequence.

Reads what :mod:`rmp.krl.writer` writes and reasonable hand-edited KRL: keywords in any case,
any spacing, comments after ``;``, ``&`` header lines, folds, local sub-programs (further ``DEF``
blocks of a file), calls of other modules in the same folder, inline targets (``LIN {X 10, Y 20}``,
missing components taken from the previous target), binary/hex Status and Turn (``S 'B010'``),
``$LOAD``, ``$ANOUT[n]`` values and calls of subprograms that are not in the folder but take
arguments (the integrator's, e.g. a spindle-speed routine ``NAME(rpm)``: recorded, not run).
It does not evaluate control flow (``IF``, ``FOR``, ``LOOP`` ...) or expressions: such a program
has no static motion sequence and is reported as an :class:`~rmp.errors.InputError` with the
file and line, like any malformed statement.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from rmp.errors import InputError
from rmp.krl.grammar import (
    BASE_DATA,
    COMPENSATED_HEADER,
    LOAD_DATA,
    ROBROOT,
    TOOL_DATA,
    parse_data_fields,
    parse_data_ref,
    parse_fold,
    parse_load_fields,
    parse_robroot,
    parse_section,
)

#: Largest KRL file read (bytes).
MAX_FILE_BYTES = 64 * 1024 * 1024
#: Deepest sub-program nesting followed.
MAX_CALL_DEPTH = 32

_NUM = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_NUM_RE = re.compile(rf"^{_NUM}$")
_IDENT = r"[A-Za-z_$][A-Za-z0-9_$]*"
_POS_TYPES = {"E6POS": "E6POS", "POS": "E6POS", "FRAME": "E6POS"}
_AXIS_TYPES = {"E6AXIS": "E6AXIS", "AXIS": "E6AXIS"}
_POS_KEYS = ("X", "Y", "Z", "A", "B", "C")
_AXIS_KEYS = ("A1", "A2", "A3", "A4", "A5", "A6")
_EXT_KEYS = ("E1", "E2", "E3", "E4", "E5", "E6")
_CONTROL = {
    "IF", "ELSE", "ENDIF", "FOR", "ENDFOR", "WHILE", "ENDWHILE", "LOOP", "ENDLOOP", "REPEAT",
    "UNTIL", "SWITCH", "CASE", "DEFAULT", "ENDSWITCH", "GOTO", "EXIT", "RETURN", "RESUME",
}  # fmt: skip
_OTHER_MOTIONS = {
    "PTP", "LIN", "CIRC", "PTP_REL", "LIN_REL", "CIRC_REL", "SPTP", "SLIN", "SCIRC", "SPLINE",
    "ASYPTP",
}  # fmt: skip
_IGNORED = {"HALT", "INTERRUPT", "TRIGGER", "BRAKE", "GLOBAL", "PULSE", "SIGNAL", "ANIN", "ANOUT"}
_MOTION_RE = re.compile(
    r"^(PTP|LIN)\s*(\{.*\}|" + _IDENT + r")((?:\s+(?:C_DIS|C_PTP|C_VEL|C_ORI))*)\s*$", re.I
)
_CALL_RE = re.compile(r"^(" + _IDENT + r")\s*\((.*)\)\s*$")
_ASSIGN_RE = re.compile(r"^(" + _IDENT + r"(?:\.[A-Za-z0-9_]+|\[[^\]]*\])*)\s*=\s*(.+)$")
_DECL_RE = re.compile(
    r"^(?:DECL\s+)?(?:GLOBAL\s+)?(?:CONST\s+)?(" + _IDENT + r")\s+(" + _IDENT + r")"
    r"\s*(\[[^\]]*\])?\s*(?:=\s*(.*))?$",
    re.I,
)


@dataclass(frozen=True)
class KrlMotion:
    """One motion statement as the controller would execute it.

    Attributes
    ----------
    command : str
        ``"PTP"`` or ``"LIN"``.
    target : str
        ``"E6POS"`` (``values`` = X, Y, Z mm, A, B, C deg in ``$BASE``) or ``"E6AXIS"``
        (``values`` = A1..A6 deg).
    values : tuple of float, length 6
    status, turn : int or None
        Status and Turn of an E6POS target (None when not given).
    point : str or None
        Name of the data-list point, None for an inline target.
    vel_cp : float or None
        ``$VEL.CP`` in m/s active for this motion (None: never set).
    vel_ori1, vel_ori2 : float or None
        ``$VEL.ORI1``, ``$VEL.ORI2`` in deg/s active for this motion.
    cdis_mm : float or None
        ``$APO.CDIS`` active for this motion.
    approximation : str or None
        ``"C_DIS"``, ``"C_PTP"``, ``"C_VEL"`` or ``"C_ORI"`` when blended.
    section : str or None
        Title of the innermost fold naming an rmp section (``"EDGE 2 (e5)"``, ``"CORNER 1-2"``,
        ``"APPROACH"`` ...), None outside them.
    tool, base : int or None
        ``TOOL_DATA``/``BASE_DATA`` index selected when the motion runs.
    outputs_on : tuple of (int, float)
        Outputs that are TRUE, each with the seconds of ``WAIT SEC`` since it was switched on.
    module, file, line : str, str, int
        Where the statement is.
    load : int or None
        ``LOAD_DATA`` index selected when the motion runs.
    anouts : tuple of (int, float)
        The ``$ANOUT[n]`` values set before the motion.
    calls : tuple of (str, str)
        External subprograms called before the motion (upper-case name, the last argument text).
    """

    command: str
    target: str
    values: tuple[float, ...]
    status: int | None
    turn: int | None
    point: str | None
    vel_cp: float | None
    vel_ori1: float | None
    vel_ori2: float | None
    cdis_mm: float | None
    approximation: str | None
    section: str | None
    tool: int | None
    base: int | None
    outputs_on: tuple[tuple[int, float], ...]
    module: str
    file: str
    line: int
    load: int | None = None
    anouts: tuple[tuple[int, float], ...] = ()
    calls: tuple[tuple[str, str], ...] = ()

    @property
    def blended(self) -> bool:
        return self.approximation is not None

    @property
    def kind(self) -> str | None:
        """rmp section kind: approach, plunge, path, corner, retract, home (None: unknown)."""
        return parse_section(self.section)[0]

    @property
    def edges(self) -> tuple[int, ...]:
        """0-based job edges of the section: ``(m,)`` for an edge, ``(m, m+1)`` for a corner."""
        return parse_section(self.section)[1]

    def output_on(self, number: int) -> float | None:
        """Seconds waited since output ``number`` was switched on, None when it is off."""
        for n, waited in self.outputs_on:
            if n == number:
                return waited
        return None


@dataclass
class KrlProgram:
    """A program read back: its motions in execution order and the files they came from.

    ``header_frames`` maps ``TOOL_DATA``, ``BASE_DATA`` and ``$ROBROOT`` (number 0) of the
    header to ``(number, (X, Y, Z, A, B, C))``; ``header_load`` is the header's
    ``LOAD_DATA[n]`` as ``(n, M, CM X..C, J X..Z)`` (None: not stated); ``compensated``: the
    header says the targets are pre-deflected (``grammar.COMPENSATED_HEADER``).
    """

    name: str
    path: Path
    motions: list[KrlMotion]
    files: list[Path] = field(default_factory=list)
    modules: list[str] = field(default_factory=list)
    header_frames: dict[str, tuple[int, tuple[float, ...]]] = field(default_factory=dict)
    ori_type: str | None = None
    header_load: tuple[int, float, tuple[float, ...], tuple[float, ...]] | None = None
    compensated: bool = False


def _is_section(title: str) -> bool:
    return parse_section(title)[0] is not None


# ---------------------------------------------------------------------------------------------
# low-level text handling


def _short(text: str, n: int = 40) -> str:
    """``text`` cut to ``n`` characters for an error message."""
    return text if len(text) <= n else text[:n] + "..."


def _read_text(path: Path) -> str:
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError("file not found", path) from None
    except IsADirectoryError:
        raise InputError("is a folder, not a KRL file", path) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", path) from None
    if len(data) > MAX_FILE_BYTES:
        raise InputError(f"larger than {MAX_FILE_BYTES // (1024 * 1024)} MB", path)
    if b"\x00" in data:
        raise InputError("not a text file", path)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("cp1252", errors="replace")


def _split_comment(line: str) -> tuple[str, str | None]:
    """Code and comment (text after the first ``;`` outside a string) of one line."""
    in_str = False
    for i, ch in enumerate(line):
        if ch == '"':
            in_str = not in_str
        elif ch == ";" and not in_str:
            return line[:i].strip(), line[i + 1 :]
    return line.strip(), None


def _number(text: str, where) -> float:
    text = text.strip()
    if not _NUM_RE.match(text):
        raise InputError(f"line {where[1]}: expected a number, got {_short(text)!r}", where[0])
    return float(text)


def _int_literal(text: str, where) -> int:
    """Decimal, ``'B0101'`` binary or ``'H1F'`` hexadecimal integer."""
    t = text.strip()
    m = re.match(r"^'([BH])([0-9A-Fa-f]+)'$", t, re.I)
    if m:
        base = 2 if m.group(1).upper() == "B" else 16
        try:
            return int(m.group(2), base)
        except ValueError:
            pass
    elif re.match(r"^[+-]?\d+$", t):
        return int(t)
    raise InputError(f"line {where[1]}: expected an integer, got {_short(t)!r}", where[0])


def _parse_aggregate(text: str, where) -> dict[str, str]:
    """``{X 1.0, Y 2, S 'B010'}`` → ``{"X": "1.0", "Y": "2", "S": "'B010'"}`` (upper-case names)."""
    t = text.strip()
    if not (t.startswith("{") and t.endswith("}")):
        raise InputError(
            f"line {where[1]}: expected an aggregate {{...}}, got {_short(t)!r}", where[0]
        )
    body = t[1:-1].strip()
    out: dict[str, str] = {}
    if not body:
        return out
    # drop a leading type prefix: {E6POS: X 1, ...}
    body = re.sub(r"^[A-Za-z_][A-Za-z0-9_]*\s*:", "", body).strip()
    for item in body.split(","):
        parts = item.split()
        if len(parts) != 2:
            raise InputError(
                f"line {where[1]}: malformed aggregate component {_short(item)!r}", where[0]
            )
        key = parts[0].upper()
        if key in out:
            raise InputError(f"line {where[1]}: component {key} given twice", where[0])
        out[key] = parts[1]
    return out


@dataclass
class _Point:
    target: str  # E6POS / E6AXIS
    values: dict[str, float]
    status: int | None
    turn: int | None


def _point_from_aggregate(agg: dict[str, str], target: str, where) -> _Point:
    keys = _POS_KEYS if target == "E6POS" else _AXIS_KEYS
    allowed = set(keys) | set(_EXT_KEYS) | ({"S", "T"} if target == "E6POS" else set())
    unknown = sorted(set(agg) - allowed)
    if unknown:
        raise InputError(
            f"line {where[1]}: unknown {target} component(s) {', '.join(unknown)}", where[0]
        )
    values = {k: _number(agg[k], where) for k in keys if k in agg}
    for k in _EXT_KEYS:
        if k in agg:
            _number(agg[k], where)
    status = _int_literal(agg["S"], where) if "S" in agg else None
    turn = _int_literal(agg["T"], where) if "T" in agg else None
    return _Point(target, values, status, turn)


# ---------------------------------------------------------------------------------------------
# data lists


def _dat_declaration(code: str, where, points: dict[str, _Point | None]) -> None:
    """Add the point a data-list ``DECL`` declares (other data is not motion data)."""
    path, number = where
    m = _DECL_RE.match(code)
    if not m:
        raise InputError(f"line {number}: not a declaration: {code[:60]!r}", path)
    type_name, var, index, value = m.group(1).upper(), m.group(2).upper(), m.group(3), m.group(4)
    target = _POS_TYPES.get(type_name) or _AXIS_TYPES.get(type_name)
    if target is None or index:
        return  # other data (INT, FDAT, arrays ...) is not motion data
    if var in points:
        raise InputError(f"line {number}: point {m.group(2)} declared twice", path)
    if value is None:
        points[var] = None
        return
    point = _point_from_aggregate(_parse_aggregate(value, where), target, where)
    keys = _POS_KEYS if target == "E6POS" else _AXIS_KEYS
    missing = [k for k in keys if k not in point.values]
    if missing:
        raise InputError(f"line {number}: point {m.group(2)} lacks {', '.join(missing)}", path)
    points[var] = point


def _read_dat(path: Path, module: str) -> dict[str, _Point | None]:
    """Points declared in a ``.dat`` (upper-case name → point; None when declared without value)."""
    if not path.is_file():
        return {}
    points: dict[str, _Point | None] = {}
    seen_defdat = False
    ended = False
    for number, raw in enumerate(_read_text(path).splitlines(), start=1):
        where = (path, number)
        code, _ = _split_comment(raw)
        if not code or code.startswith("&"):
            continue
        if ended:
            raise InputError(f"line {number}: text after ENDDAT", path)
        upper = code.upper()
        m = re.match(r"^DEFDAT\s+(" + _IDENT + r")(\s+PUBLIC)?\s*$", code, re.I)
        if m:
            if seen_defdat:
                raise InputError(f"line {number}: second DEFDAT", path)
            if m.group(1).upper() != module.upper():
                raise InputError(
                    f"line {number}: DEFDAT {m.group(1)} does not match the file name {module}",
                    path,
                )
            seen_defdat = True
            continue
        if upper == "ENDDAT":
            ended = True
            continue
        if not seen_defdat:
            raise InputError(f"line {number}: expected DEFDAT {module}", path)
        if not re.match(r"^(EXT|EXTFCT|IMPORT)\b", upper):
            _dat_declaration(code, where, points)
    if not seen_defdat:
        raise InputError(f"no DEFDAT {module}", path)
    if not ended:
        raise InputError("missing ENDDAT", path)
    return points


# ---------------------------------------------------------------------------------------------
# source files


@dataclass
class _Routine:
    name: str  # upper case (KRL names are case-insensitive)
    lines: list[tuple[int, str, str | None]]  # (line number, code, comment)
    def_line: int
    spelling: str = ""  # as written after DEF


def _split_routines(path: Path, module: str) -> list[_Routine]:
    """The ``DEF ... END`` blocks of a ``.src``; the first must be named like the file."""
    routines: list[_Routine] = []
    cur: _Routine | None = None
    for number, raw in enumerate(_read_text(path).splitlines(), start=1):
        code, comment = _split_comment(raw)
        if code.startswith("&") and cur is None and not routines:
            continue
        m = re.match(r"^(GLOBAL\s+)?DEF\s+(" + _IDENT + r")\s*\((.*)\)\s*$", code, re.I)
        if m:
            if cur is not None:
                raise InputError(f"line {number}: DEF inside {cur.name} (missing END)", path)
            if m.group(3).strip():
                raise InputError(f"line {number}: sub-programs with parameters unsupported", path)
            name = m.group(2)
            if not routines and name.upper() != module.upper():
                raise InputError(
                    f"line {number}: DEF {name} does not match the file name {module}", path
                )
            cur = _Routine(name.upper(), [], number, name)
            continue
        if re.match(r"^(GLOBAL\s+)?DEFFCT\b", code, re.I):
            raise InputError(f"line {number}: functions (DEFFCT) are not supported", path)
        if code.upper() == "END":
            if cur is None:
                raise InputError(f"line {number}: END without DEF", path)
            routines.append(cur)
            cur = None
            continue
        if cur is None:
            if code:
                raise InputError(f"line {number}: statement outside DEF ... END", path)
            continue
        cur.lines.append((number, code, comment))
    if cur is not None:
        raise InputError(f"DEF {cur.name} has no END", path)
    if not routines:
        raise InputError(f"no DEF {module}( ) found", path)
    return routines


@dataclass
class _State:
    vel_cp: float | None = None
    vel_ori1: float | None = None
    vel_ori2: float | None = None
    cdis: float | None = None
    tool: int | None = None
    base: int | None = None
    load: int | None = None
    ori_type: str | None = None
    outputs: dict[int, float] = field(default_factory=dict)
    anouts: dict[int, float] = field(default_factory=dict)
    calls: dict[str, str] = field(default_factory=dict)
    last_pos: _Point | None = None
    last_axis: _Point | None = None


def _reject_unsupported(first: str, code: str, where) -> None:
    """Raise for motions other than PTP/LIN to a point and for control flow."""
    path, number = where
    if first in _OTHER_MOTIONS:
        raise InputError(f"line {number}: unsupported motion statement {code[:60]!r}", path)
    if first in _CONTROL:
        raise InputError(
            f"line {number}: control flow ({first}) is not supported: the motion sequence "
            "must be a straight list of statements",
            path,
        )


def _declare(code: str, where, local: dict[str, _Point | None]) -> None:
    """A local ``DECL`` of a point (other data types are not motion data and are skipped)."""
    md = _DECL_RE.match(code)
    if not md:
        raise InputError(f"line {where[1]}: malformed declaration {code[:60]!r}", where[0])
    target = _POS_TYPES.get(md.group(1).upper()) or _AXIS_TYPES.get(md.group(1).upper())
    if target and not md.group(3):
        value = md.group(4)
        local[md.group(2).upper()] = (
            None
            if value is None
            else _point_from_aggregate(_parse_aggregate(value, where), target, where)
        )


_SELECTS = {"$TOOL": TOOL_DATA, "$BASE": BASE_DATA, "$LOAD": LOAD_DATA}


def _frame_number(name: str, rhs: str, where) -> int:
    """Index selected by ``$TOOL=TOOL_DATA[n]`` / ``$BASE=BASE_DATA[n]`` / ``$LOAD=LOAD_DATA[n]``
    (``$NULLFRAME``: 0)."""
    rhs_u = rhs.upper().replace(" ", "")
    ref = parse_data_ref(rhs_u)
    if ref and ref[0] == _SELECTS[name]:
        return ref[1]
    if rhs_u == "$NULLFRAME" and name != "$LOAD":
        return 0
    raise InputError(f"line {where[1]}: unsupported {name} value {rhs!r}", where[0])


def _inline_point(target_text: str, where, state: _State) -> _Point:
    """Point of an inline aggregate target; missing E6POS components from the previous target."""
    path, number = where
    agg = _parse_aggregate(target_text, where)
    kind = "E6AXIS" if any(k in agg for k in _AXIS_KEYS) else "E6POS"
    point = _point_from_aggregate(agg, kind, where)
    prev = state.last_pos if kind == "E6POS" else state.last_axis
    keys = _POS_KEYS if kind == "E6POS" else _AXIS_KEYS
    missing = [k for k in keys if k not in point.values]
    if not missing:
        return point
    if prev is None or kind == "E6AXIS":
        raise InputError(f"line {number}: inline target lacks {', '.join(missing)}", path)
    return _Point(
        kind,
        {**prev.values, **point.values},
        point.status if point.status is not None else prev.status,
        point.turn if point.turn is not None else prev.turn,
    )


def _named_point(target_text: str, where, points, local) -> _Point:
    """The declared point ``target_text`` (local declarations before the data list)."""
    path, number = where
    name = target_text.upper()
    if name in local:
        point = local[name]
    elif name in points:
        point = points[name]
    else:
        raise InputError(f"line {number}: point {target_text} is not declared", path)
    if point is None:
        raise InputError(f"line {number}: point {target_text} has no value", path)
    return point


def _header_values(aggregate: str, keys) -> tuple[float, ...] | None:
    """The ``keys`` of a header aggregate as numbers (None: malformed, the field is skipped)."""
    try:
        agg = _parse_aggregate(aggregate, ("", 0))
        return tuple(float(agg[k]) for k in keys)
    except (InputError, KeyError, ValueError):
        return None


class _Reader:
    def __init__(self, src: Path):
        self.src = src
        self.folder = src.parent
        self.state = _State()
        self.motions: list[KrlMotion] = []
        self.files: list[Path] = []
        self.modules: list[str] = []
        self.header_frames: dict[str, tuple[int, tuple[float, ...]]] = {}
        self.header_load: tuple[int, float, tuple[float, ...], tuple[float, ...]] | None = None
        self.compensated = False
        self._cache: dict[str, tuple[Path, dict[str, _Routine], dict[str, _Point | None]]] = {}

    def _find_module(self, name: str) -> Path | None:
        wanted = f"{name}.src".lower()
        direct = self.folder / f"{name}.src"
        if direct.is_file():
            return direct
        for p in sorted(self.folder.iterdir()):
            if p.name.lower() == wanted and p.is_file():
                return p
        return None

    def _load(self, path: Path) -> tuple[Path, dict[str, _Routine], dict[str, _Point | None]]:
        key = str(path.resolve()).lower()
        if key not in self._cache:
            module = path.stem
            routines = _split_routines(path, module)
            dat = path.with_suffix(".dat")
            if not dat.is_file():
                alt = [p for p in path.parent.iterdir() if p.name.lower() == dat.name.lower()]
                dat = alt[0] if alt else dat
            points = _read_dat(dat, module)
            self.files.append(path)
            if dat.is_file():
                self.files.append(dat)
            self.modules.append(routines[0].spelling)
            self._cache[key] = (path, {r.name: r for r in routines}, points)
        return self._cache[key]

    def run(self) -> KrlProgram:
        path, routines, points = self._load(self.src)
        first = next(iter(routines.values()))
        self._run_routine(path, first, routines, points, depth=0, stack=(first.name,))
        return KrlProgram(
            name=first.spelling,
            path=self.src,
            motions=self.motions,
            files=self.files,
            modules=self.modules,
            header_frames=self.header_frames,
            ori_type=self.state.ori_type,
            header_load=self.header_load,
            compensated=self.compensated,
        )

    def _run_routine(self, path, routine, routines, points, depth, stack) -> None:
        folds: list[str] = []
        local: dict[str, _Point | None] = {}
        for number, code, comment in routine.lines:
            where = (path, number)
            if comment is not None:
                self._comment(comment, folds)
            if not code:
                continue
            self._statement(code, where, folds, routines, points, local, depth, stack)

    def _comment(self, comment: str, folds: list[str]) -> None:
        """Open or close a fold, or take the frames a header comment names."""
        fold = parse_fold(comment)
        if fold is not None:
            opens, title = fold
            if opens:
                folds.append(title)
            elif folds:
                folds.pop()
            return
        text = comment.strip()
        if COMPENSATED_HEADER.lower() in text.lower():
            self.compensated = True
        fields = parse_data_fields(text)
        robroot = parse_robroot(text)
        if robroot is not None:
            fields.append((ROBROOT, 0, robroot))
        for table, number, aggregate in fields:
            values = _header_values(aggregate, _POS_KEYS)
            if values is not None:
                self.header_frames[table] = (number, values)
        for number, mass, cm, j in parse_load_fields(text):
            cm_values, j_values = _header_values(cm, _POS_KEYS), _header_values(j, ("X", "Y", "Z"))
            try:
                m = float(mass)
            except ValueError:
                continue
            if cm_values is not None and j_values is not None:
                self.header_load = (number, m, cm_values, j_values)

    def _statement(self, code, where, folds, routines, points, local, depth, stack) -> None:
        """Execute one statement: a motion, a wait, a declaration, an assignment or a call."""
        code = re.sub(r"^CONTINUE\s+", "", code, flags=re.I).strip()
        upper = code.upper()
        first = re.split(r"[\s(=]", upper, maxsplit=1)[0]
        m = _MOTION_RE.match(code)
        if m:
            self._motion(m, where, folds, points, local)
            return
        _reject_unsupported(first, code, where)
        if upper.startswith("WAIT"):
            self._wait(code, where)
        elif first in _IGNORED or first == "DECL" and "INTERRUPT" in upper:
            return
        elif first == "DECL" or _DECL_RE.match(code) and first in {**_POS_TYPES, **_AXIS_TYPES}:
            _declare(code, where, local)
        elif m := _ASSIGN_RE.match(code):
            self._assign(m.group(1), m.group(2).strip(), where, points, local)
        elif m := _CALL_RE.match(code):
            self._call(m.group(1), m.group(2), where, routines, depth, stack)
        else:
            raise InputError(f"line {where[1]}: unsupported statement {code[:60]!r}", where[0])

    def _wait(self, code: str, where) -> None:
        """``WAIT SEC t`` adds ``t`` to the time every output has been on; ``WAIT FOR`` waits."""
        path, number = where
        ms = re.match(r"^WAIT\s+SEC\s+(\S+)\s*$", code, re.I)
        if ms:
            seconds = _number(ms.group(1), where)
            if seconds < 0:
                raise InputError(f"line {number}: negative WAIT SEC", path)
            for out in self.state.outputs:
                self.state.outputs[out] += seconds
            return
        if re.match(r"^WAIT\s+FOR\b", code, re.I):
            return
        raise InputError(f"line {number}: malformed WAIT {code[:60]!r}", path)

    def _assign(self, lhs: str, rhs: str, where, points, local) -> None:
        path, number = where
        st = self.state
        name = lhs.upper().replace(" ", "")
        base_var = re.split(r"[.\[]", name, maxsplit=1)[0]
        if base_var in points or base_var in local:
            raise InputError(
                f"line {number}: assignments to point {lhs} are not supported (edit the .dat)",
                path,
            )
        rhs_u = rhs.upper().replace(" ", "")
        if name == "$VEL.CP":
            st.vel_cp = self._positive(rhs, where, "$VEL.CP")
        elif name == "$VEL.ORI1":
            st.vel_ori1 = self._positive(rhs, where, "$VEL.ORI1")
        elif name == "$VEL.ORI2":
            st.vel_ori2 = self._positive(rhs, where, "$VEL.ORI2")
        elif name == "$APO.CDIS":
            st.cdis = _number(rhs, where)
        elif name == "$ORI_TYPE":
            st.ori_type = rhs_u
        elif name in _SELECTS:
            value = _frame_number(name, rhs, where)
            if name == "$TOOL":
                st.tool = value
            elif name == "$BASE":
                st.base = value
            else:
                st.load = value
        elif mo := re.match(r"^\$OUT\[(\d+)\]$", name):
            self._switch_output(int(mo.group(1)), rhs_u, where)
        elif mo := re.match(r"^\$ANOUT\[(\d+)\]$", name):
            value = _number(rhs, where)
            if not -1.0 <= value <= 1.0:
                raise InputError(f"line {number}: $ANOUT value {value:g} outside [-1, 1]", path)
            st.anouts[int(mo.group(1))] = value
        # any other assignment does not change the motion

    def _switch_output(self, out: int, value: str, where) -> None:
        """``$OUT[n]=TRUE`` starts the output's clock, ``FALSE`` stops it."""
        if value == "TRUE":
            self.state.outputs.setdefault(out, 0.0)
        elif value == "FALSE":
            self.state.outputs.pop(out, None)
        else:
            raise InputError(f"line {where[1]}: $OUT must be TRUE or FALSE", where[0])

    def _positive(self, text: str, where, name: str) -> float:
        value = _number(text, where)
        if not value > 0:
            raise InputError(f"line {where[1]}: {name} must be positive", where[0])
        return value

    def _call(self, name: str, args: str, where, routines, depth, stack) -> None:
        path, number = where
        upper = name.upper()
        if upper == "BAS":
            mb = re.match(r"^\s*#(\w+)\s*,\s*(\S+)\s*$", args)
            if mb and mb.group(1).upper() in ("VEL_CP", "CP_PARAMS"):
                self.state.vel_cp = self._positive(mb.group(2), where, "BAS velocity")
            elif mb and mb.group(1).upper() == "TOOL":  # sets $TOOL and $LOAD together
                self.state.tool = self.state.load = _int_literal(mb.group(2), where)
            elif mb and mb.group(1).upper() == "BASE":
                self.state.base = _int_literal(mb.group(2), where)
            return
        if args.strip():
            if upper in routines or self._find_module(name) is not None:
                raise InputError(f"line {number}: calls with arguments are not supported", path)
            self.state.calls[upper] = args.strip()  # the integrator's routine: recorded
            return
        if depth + 1 > MAX_CALL_DEPTH or upper in stack:
            raise InputError(f"line {number}: recursive or too deep call of {name}", path)
        if upper in routines:
            target_path, target_routines, target_points = self._load(path)
            self._run_routine(
                target_path, routines[upper], routines, target_points, depth + 1, (*stack, upper)
            )
            return
        module = self._find_module(name)
        if module is None:
            raise InputError(f"line {number}: sub-program {name} not found next to it", path)
        mpath, mroutines, mpoints = self._load(module)
        first = next(iter(mroutines.values()))
        self._run_routine(mpath, first, mroutines, mpoints, depth + 1, (*stack, upper))

    def _motion(self, m, where, folds, points, local) -> None:
        """Record a PTP/LIN with the settings active now and its innermost section fold."""
        path, number = where
        st = self.state
        command, target_text = m.group(1).upper(), m.group(2)
        approx = m.group(3).split()
        if target_text.startswith("{"):
            point, name = _inline_point(target_text, where, st), None
        else:
            point, name = _named_point(target_text, where, points, local), target_text
        if command == "LIN" and point.target != "E6POS":
            raise InputError(f"line {number}: LIN needs a Cartesian target", path)
        if point.target == "E6POS":
            st.last_pos = point
        else:
            st.last_axis = point
        keys = _POS_KEYS if point.target == "E6POS" else _AXIS_KEYS
        self.motions.append(
            KrlMotion(
                command=command,
                target=point.target,
                values=tuple(point.values[k] for k in keys),
                status=point.status,
                turn=point.turn,
                point=name,
                vel_cp=st.vel_cp,
                vel_ori1=st.vel_ori1,
                vel_ori2=st.vel_ori2,
                cdis_mm=st.cdis,
                approximation=approx[-1].upper() if approx else None,
                section=next((f for f in reversed(folds) if _is_section(f)), None),
                tool=st.tool,
                base=st.base,
                outputs_on=tuple(sorted(st.outputs.items())),
                module=path.stem,
                file=str(path),
                line=number,
                load=st.load,
                anouts=tuple(sorted(st.anouts.items())),
                calls=tuple(sorted(st.calls.items())),
            )
        )


def read_krl(src_path) -> KrlProgram:
    """Read a KRL program (``.src`` plus ``.dat``, following sub-program calls).

    Parameters
    ----------
    src_path : path-like
        The main ``.src`` file.

    Returns
    -------
    KrlProgram
        Motions in execution order.

    Raises
    ------
    InputError
        Missing, unreadable or malformed files (with the file and line), unsupported statements.
    """
    path = Path(src_path)
    if path.suffix.lower() != ".src":
        raise InputError("expected a KRL .src file", path)
    if not path.is_file():
        raise InputError("file not found", path)
    return _Reader(path).run()
