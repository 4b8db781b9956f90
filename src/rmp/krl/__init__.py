"""KUKA KRL: the program model rmp writes, the ``.src``/``.dat`` writer and the reader.

:class:`RobotProgram` is filled from the planned motion (:func:`program_from_motion`);
:func:`write_krl` writes it, split into parts above a line limit; :func:`read_krl` reads a
program back (rmp's own or a hand-written one) into :class:`KrlProgram` for ``rmp verify``.
Both use :mod:`rmp.krl.grammar`, the one definition of the fold titles and header fields.
The reader is imported when first asked for (``rmp plan`` writes programs, it reads none).
"""

from rmp.krl.grammar import parse_section
from rmp.krl.program import (
    KRL_NAME_MAX,
    LoadData,
    RobotProgram,
    SpindleCommand,
    is_krl_name,
    make_program_name,
    program_from_motion,
)
from rmp.krl.writer import (
    COMPENSATED_HEADER,
    DEFAULT_MAX_LINES,
    krl_file_patterns,
    render_krl,
    write_krl,
)

_READER = ("KrlMotion", "KrlProgram", "read_krl")


def __getattr__(name: str):
    """The reader's names, imported from :mod:`rmp.krl.reader` when first used."""
    if name not in _READER:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from rmp.krl import reader

    value = getattr(reader, name)
    globals()[name] = value
    return value


__all__ = [
    "COMPENSATED_HEADER",
    "DEFAULT_MAX_LINES",
    "KRL_NAME_MAX",
    "KrlMotion",
    "KrlProgram",
    "LoadData",
    "RobotProgram",
    "SpindleCommand",
    "is_krl_name",
    "krl_file_patterns",
    "make_program_name",
    "parse_section",
    "program_from_motion",
    "read_krl",
    "render_krl",
    "write_krl",
]
