"""Numbers and units read from job, cell and process files.

Every value a file gives is converted to rmp's internal units on reading: lengths mm, angles deg
(names ending ``_deg``), rotational speed 1/min, feed mm/min, time s, acceleration mm/s²,
rotation rate deg/mm, angular speed deg/s. Unit strings are matched case-insensitively after
trimming.
"""

from __future__ import annotations

import math
import re
from os import PathLike

from rmp.errors import InputError

#: conversion factor to the internal unit, per kind of quantity
UNITS: dict[str, dict[str, float]] = {
    "length": {
        "mm": 1.0,
        "m": 1000.0,
        "cm": 10.0,
        "um": 1e-3,
        "µm": 1e-3,
        "μm": 1e-3,
        "in": 25.4,
        "inch": 25.4,
    },
    "angle": {
        "deg": 1.0,
        "degree": 1.0,
        "degrees": 1.0,
        "°": 1.0,
        "rad": 180.0 / math.pi,
        "radian": 180.0 / math.pi,
    },
    "speed": {  # rotational speed -> 1/min
        "1/min": 1.0,
        "rpm": 1.0,
        "min^-1": 1.0,
        "min-1": 1.0,
        "rev/min": 1.0,
        "1/s": 60.0,
        "rev/s": 60.0,
    },
    "feed": {  # linear speed -> mm/min
        "mm/min": 1.0,
        "m/min": 1000.0,
        "mm/s": 60.0,
        "m/s": 60000.0,
    },
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0},
    "acceleration": {  # -> mm/s²
        "mm/s^2": 1.0,
        "mm/s2": 1.0,
        "mm/s²": 1.0,
        "m/s^2": 1000.0,
        "m/s2": 1000.0,
        "m/s²": 1000.0,
    },
    "rotation_rate": {  # -> deg/mm
        "deg/mm": 1.0,
        "degree/mm": 1.0,
        "rad/mm": 180.0 / math.pi,
        "deg/m": 1e-3,
    },
    "angular_speed": {  # -> deg/s
        "deg/s": 1.0,
        "degree/s": 1.0,
        "°/s": 1.0,
        "rad/s": 180.0 / math.pi,
    },
    "count": {"": 1.0, "1": 1.0, "-": 1.0},
}

#: the internal unit of each kind, for messages
INTERNAL_UNIT = {
    "length": "mm",
    "angle": "deg",
    "speed": "1/min",
    "feed": "mm/min",
    "time": "s",
    "acceleration": "mm/s^2",
    "rotation_rate": "deg/mm",
    "angular_speed": "deg/s",
    "count": "",
}

#: largest magnitude a value of each kind may have, in the internal unit: beyond it the number is
#: not a setting of a milling job but a typo, a wrong unit or garbage (and would overflow the
#: numerics downstream). Lengths: 1 km; angles: ten turns; documented in docs/limits.md.
MAX_MAGNITUDE: dict[str, float] = {
    "length": 1e6,
    "angle": 3600.0,
    "speed": 1e7,
    "feed": 1e8,
    "time": 1e6,
    "acceleration": 1e7,
    "rotation_rate": 1e6,
    "angular_speed": 1e6,
    "count": 1e9,
}

#: whole numbers in files have at most this many digits (any setting fits; Python's int() and
#: float formatting do not have to handle monsters)
MAX_INTEGER_DIGITS = 15

_NUMBER = re.compile(r"^[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?$")
_INTEGER = re.compile(r"^[+-]?\d+$")


def parse_number(text: str | None, what: str, path: str | PathLike | None) -> float:
    """A finite decimal number (``1``, ``-2.5``, ``3e-2``); anything else is an InputError."""
    s = "" if text is None else str(text).strip()
    if not _NUMBER.match(s):
        raise InputError(f"{what}: '{_shown(s)}' is not a number", path)
    value = float(s)
    if not math.isfinite(value):
        raise InputError(f"{what}: '{_shown(s)}' is not a finite number", path)
    return value


def _shown(s: str) -> str:
    """``s`` cut to 40 characters for a message."""
    return s if len(s) <= 40 else s[:37] + "..."


def parse_integer(text: str | None, what: str, path: str | PathLike | None) -> int:
    """A whole number written without a decimal point or exponent (``4``, ``-1``)."""
    s = "" if text is None else str(text).strip()
    if not _INTEGER.match(s):
        raise InputError(f"{what}: '{_shown(s)}' is not a whole number", path)
    if len(s.lstrip("+-").lstrip("0")) > MAX_INTEGER_DIGITS:
        raise InputError(f"{what}: '{_shown(s)}' is too large", path)
    return int(s)


def unit_factor(unit: str | None, kind: str, what: str, path: str | PathLike | None) -> float:
    """Factor that converts a value in ``unit`` to rmp's internal unit of ``kind``."""
    table = UNITS[kind]
    key = "" if unit is None else str(unit).strip().lower()
    if key not in table:
        known = ", ".join(sorted(k for k in table if k)) or "none"
        label = kind.replace("_", " ")
        raise InputError(f"{what}: unknown {label} unit '{unit}' (use one of: {known})", path)
    return table[key]


def to_internal(
    value: float, unit: str | None, kind: str, what: str, path: str | PathLike | None
) -> float:
    """``value`` given in ``unit`` expressed in the internal unit of ``kind``.

    The result must lie within :data:`MAX_MAGNITUDE` of its kind (InputError otherwise).
    """
    return check_magnitude(float(value) * unit_factor(unit, kind, what, path), kind, what, path)


def check_magnitude(value: float, kind: str, what: str, path: str | PathLike | None) -> float:
    """``value`` (internal unit of ``kind``) if finite and within :data:`MAX_MAGNITUDE`."""
    limit = MAX_MAGNITUDE[kind]
    if not math.isfinite(value) or abs(value) > limit:
        unit = INTERNAL_UNIT[kind]
        shown = f"{value:g} {unit}".strip()
        raise InputError(
            f"{what}: {shown} is beyond the largest accepted magnitude {limit:g} {unit}".rstrip(),
            path,
        )
    return value
