"""The fold and section grammar of rmp's KRL programs, shared by the writer and the reader.

Every block of a program rmp writes is a fold, ``;FOLD <title>`` … ``;ENDFOLD``. The titles of
the motion sections name what the motions in them do (``APPROACH``, ``PLUNGE``, ``EDGE 2 (e5)``,
``CORNER 1-2``, ``RETRACT``, ``HOME``); ``rmp verify`` reads them back with
:func:`parse_section`. The header names the frames and data the controller must hold as
``$ROBROOT={X ..,...}``, ``TOOL_DATA[n]={X ..,...}`` / ``BASE_DATA[n]={...}`` (:func:`data_field`,
:func:`parse_data_fields`, :func:`parse_robroot`) and
``LOAD_DATA[n]={M ..,CM {X ..,...},J {X ..,Y ..,Z ..}}`` (:func:`load_field`,
:func:`parse_load_fields`).
"""

from __future__ import annotations

import re

#: Fold markers (comments, so a controller ignores them and the KUKA editor folds on them).
FOLD = ";FOLD"
ENDFOLD = ";ENDFOLD"

# Fold titles of the blocks that hold no motion of a section kind.
HEADER = "RMP HEADER"
INI = "INI"
SPINDLE_ON = "SPINDLE ON"
SPINDLE_OFF = "SPINDLE OFF"
PATH = "PATH"
POINTS = "RMP POINTS"
#: Header line of a program whose targets are pre-deflected (offline compensation).
COMPENSATED_HEADER = "deflection compensation: offline, targets pre-deflected"

# Fold titles of the motion sections; the plain ones are their own kind (lower case).
APPROACH = "APPROACH"
PLUNGE = "PLUNGE"
RETRACT = "RETRACT"
HOME = "HOME"
LEADIN = "LEADIN"
RAMP = "RAMP"
OVERLAP = "OVERLAP"
LEADOUT = "LEADOUT"
EDGE = "EDGE"
CORNER = "CORNER"
#: Section kind of the motions along an edge (``EDGE n``) and of a corner turn (``CORNER m-n``).
KIND_EDGE = "path"
KIND_CORNER = "corner"
_PLAIN = (APPROACH, PLUNGE, RETRACT, HOME, LEADIN, RAMP, OVERLAP, LEADOUT)

#: Header frame fields: the controller's tool, base and load tables, and the robot base.
TOOL_DATA = "TOOL_DATA"
BASE_DATA = "BASE_DATA"
LOAD_DATA = "LOAD_DATA"
ROBROOT = "$ROBROOT"

_SECTION_RE = re.compile(
    rf"^({'|'.join(_PLAIN)})\b|^{EDGE}\s+(\d+)\b|^{CORNER}\s+(\d+)\s*-\s*(\d+)\b", re.I
)
_DATA_REF = rf"({TOOL_DATA}|{BASE_DATA})\[(\d+)\]"
_DATA_REF_RE = re.compile(rf"^({TOOL_DATA}|{BASE_DATA}|{LOAD_DATA})\[(\d+)\]$", re.I)
_DATA_FIELD_RE = re.compile(rf"\b{_DATA_REF}\s*=\s*(\{{[^}}]*\}})", re.I)
_AGG = r"(\{[^}]*\})"
_ROBROOT_FIELD_RE = re.compile(rf"\$ROBROOT\s*=\s*{_AGG}", re.I)
_LOAD_FIELD_RE = re.compile(
    rf"\b{LOAD_DATA}\[(\d+)\]\s*=\s*\{{\s*M\s+([^,\s}}]+)\s*,\s*CM\s*{_AGG}\s*,\s*J\s*{_AGG}\s*\}}",
    re.I,
)
_EDGE_ID_UNSAFE_RE = re.compile(r"[^A-Za-z0-9_.:-]+")


def fold_open(title: str) -> str:
    """``;FOLD <title>``."""
    return f"{FOLD} {title}"


def parse_fold(comment: str) -> tuple[bool, str | None] | None:
    """What a comment (the text after ``;``) does to the folds.

    Returns ``(True, title)`` for a fold opening, ``(False, None)`` for ``ENDFOLD`` and None
    for any other comment. Case and surrounding spaces do not matter; a second ``;`` ends the
    title.
    """
    text = comment.strip()
    upper = text.upper()
    if upper.startswith(ENDFOLD[1:]):
        return False, None
    if upper.startswith(FOLD[1:]):
        return True, text[len(FOLD) - 1 :].split(";")[0].strip()
    return None


def ascii_line(text: str) -> str:
    """``text`` as printable ASCII on one line (for comments and titles)."""
    text = " ".join(str(text).split())
    return "".join(c if 32 <= ord(c) < 127 else "?" for c in text)


def edge_title(edge: int, edge_id: str | None = None) -> str:
    """Title of the motions along 0-based edge ``edge``: ``EDGE 1 (e7)`` (id made title-safe)."""
    title = f"{EDGE} {edge + 1}"
    if edge_id:
        title += f" ({_EDGE_ID_UNSAFE_RE.sub('_', ascii_line(edge_id))})"
    return title


def pass_title(i: int, n: int) -> str:
    """Title of the fold around depth pass ``i`` (1-based) of ``n``: ``PASS 2 OF 3`` (it holds
    that pass's sections; no section itself)."""
    return f"PASS {i} OF {n}"


def corner_title(from_edge: int, to_edge: int) -> str:
    """Title of the in-place turn between 0-based edges: ``CORNER 1-2``."""
    return f"{CORNER} {from_edge + 1}-{to_edge + 1}"


def parse_section(title: str | None) -> tuple[str | None, tuple[int, ...]]:
    """Kind and 0-based edges of a section title: ``"CORNER 1-2"`` → ``("corner", (0, 1))``.

    Kinds: ``approach``, ``plunge``, ``leadin``, ``ramp``, ``overlap``, ``leadout``,
    ``retract``, ``home`` (no edges), :data:`KIND_EDGE`
    (one edge), :data:`KIND_CORNER` (two); ``(None, ())`` for any other title.
    """
    if not title:
        return None, ()
    m = _SECTION_RE.match(title.strip())
    if not m:
        return None, ()
    if m.group(1):
        return m.group(1).lower(), ()
    if m.group(2):
        return KIND_EDGE, (int(m.group(2)) - 1,)
    return KIND_CORNER, (int(m.group(3)) - 1, int(m.group(4)) - 1)


def data_ref(table: str, number: int) -> str:
    """``TOOL_DATA[n]`` / ``BASE_DATA[n]`` / ``LOAD_DATA[n]``."""
    return f"{table}[{int(number)}]"


def parse_data_ref(text: str) -> tuple[str, int] | None:
    """``"tool_data[3]"`` → ``("TOOL_DATA", 3)`` (also ``BASE_DATA``, ``LOAD_DATA``); None when
    ``text`` is no such reference."""
    m = _DATA_REF_RE.match(text.strip())
    return None if m is None else (m.group(1).upper(), int(m.group(2)))


def data_field(table: str, number: int, aggregate: str) -> str:
    """Header field ``TOOL_DATA[n]={X ..,...}``."""
    return f"{data_ref(table, number)}={aggregate}"


def parse_data_fields(text: str) -> list[tuple[str, int, str]]:
    """Every ``TOOL_DATA[n]={...}`` / ``BASE_DATA[n]={...}`` in a comment: (table, n, aggregate)."""
    found = _DATA_FIELD_RE.finditer(text)
    return [(m.group(1).upper(), int(m.group(2)), m.group(3)) for m in found]


def robroot_field(aggregate: str) -> str:
    """Header field ``$ROBROOT={X ..,...}``."""
    return f"{ROBROOT}={aggregate}"


def parse_robroot(text: str) -> str | None:
    """The aggregate of a ``$ROBROOT={...}`` in a comment (None: none)."""
    m = _ROBROOT_FIELD_RE.search(text)
    return None if m is None else m.group(1)


def load_field(number: int, mass: str, cm: str, j: str) -> str:
    """Header field ``LOAD_DATA[n]={M ..,CM {...},J {...}}`` from formatted parts."""
    return f"{data_ref(LOAD_DATA, number)}={{M {mass},CM {cm},J {j}}}"


def parse_load_fields(text: str) -> list[tuple[int, str, str, str]]:
    """Every ``LOAD_DATA[n]={M m,CM {...},J {...}}`` in a comment: (n, m, CM, J) texts."""
    return [(int(m.group(1)), m.group(2), m.group(3), m.group(4))
            for m in _LOAD_FIELD_RE.finditer(text)]  # fmt: skip
