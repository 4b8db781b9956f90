"""Workpiece materials: Kienzle constants and force-component ratios (``cells/materials.toml``).

Each ``[[material]]`` entry has ``name``, optional ``aliases``, ``kc11_N_mm2`` (k_c1.1),
``mc`` (m_c), ``kr_kt`` (K_r/K_t), ``ka_kt`` (K_a/K_t), ``source`` (where k_c1.1 and m_c come
from) and ``assumption`` (true when the two ratios are assumed rather than sourced), optionally
``note``. Names are looked up case-insensitively, also among the aliases.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

from rmp.errors import InputError
from rmp.io.safexml import read_capped

MAX_MATERIALS_BYTES = 1024 * 1024
_KEYS = {"name", "aliases", "kc11_N_mm2", "mc", "kr_kt", "ka_kt", "source", "assumption", "note"}


@dataclass(frozen=True)
class Material:
    """Kienzle ``k_c = kc11·h^(−mc)`` plus ``K_r = kr_kt·K_t``, ``K_a = ka_kt·K_t``."""

    name: str
    kc11_N_mm2: float
    mc: float
    kr_kt: float
    ka_kt: float
    source: str
    assumption: bool
    aliases: tuple[str, ...] = ()
    note: str = ""


def _norm(name: str) -> str:
    return " ".join(str(name).split()).casefold()


def _number(entry: dict, key: str, path, label: str, lo: float, hi: float) -> float:
    v = entry.get(key)
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise InputError(f"material '{label}': {key} must be a number", path)
    if not lo <= v <= hi:  # compared before float(): a TOML integer may have any size
        shown = f"{v:g}" if isinstance(v, float) else str(v)[:20]
        raise InputError(f"material '{label}': {key} = {shown} outside [{lo:g}, {hi:g}]", path)
    return float(v)


def load_materials(path: str | PathLike) -> dict[str, Material]:
    """All materials of a TOML file, keyed by the casefolded name and each alias."""
    p = Path(path)
    data = read_capped(p, MAX_MATERIALS_BYTES, "materials file")
    try:
        doc = tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError("materials file is not UTF-8 text", p) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"malformed TOML: {exc}", p) from None
    entries = doc.get("material")
    if not isinstance(entries, list) or not entries:
        raise InputError("no [[material]] entries", p)
    out: dict[str, Material] = {}
    for i, e in enumerate(entries):
        if not isinstance(e, dict):
            raise InputError(f"material entry {i + 1} is not a table", p)
        label = str(e.get("name", f"entry {i + 1}"))
        unknown = set(e) - _KEYS
        if unknown:
            raise InputError(f"material '{label}': unknown key(s) {', '.join(sorted(unknown))}", p)
        name = e.get("name")
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"material entry {i + 1} has no name", p)
        aliases = e.get("aliases", [])
        if not isinstance(aliases, list) or not all(isinstance(a, str) for a in aliases):
            raise InputError(f"material '{label}': aliases must be a list of strings", p)
        source = e.get("source")
        if not isinstance(source, str) or not source.strip():
            raise InputError(f"material '{label}' has no source", p)
        assumption = e.get("assumption", False)
        if not isinstance(assumption, bool):
            raise InputError(f"material '{label}': assumption must be true or false", p)
        note = e.get("note", "")
        if not isinstance(note, str):
            raise InputError(f"material '{label}': note must be a string", p)
        m = Material(
            name=name.strip(),
            kc11_N_mm2=_number(e, "kc11_N_mm2", p, label, 1.0, 20000.0),
            mc=_number(e, "mc", p, label, 0.0, 0.99),
            kr_kt=_number(e, "kr_kt", p, label, 0.0, 5.0),
            ka_kt=_number(e, "ka_kt", p, label, 0.0, 5.0),
            source=source.strip(),
            assumption=assumption,
            aliases=tuple(a.strip() for a in aliases),
            note=note,
        )
        for key in (m.name, *m.aliases):
            k = _norm(key)
            if k in out:
                raise InputError(f"material name '{key}' is used twice", p)
            out[k] = m
    return out


def find_material(
    materials: dict[str, Material], name: str, path: str | PathLike | None
) -> Material:
    """The material called ``name`` (or an alias); InputError naming the known ones if absent."""
    m = materials.get(_norm(name))
    if m is None:
        known = sorted({v.name for v in materials.values()})
        raise InputError(f"unknown material '{name}' (known: {'; '.join(known)})", path)
    return m
