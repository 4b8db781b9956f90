"""A thin reader for CAEX 3.0 (AutomationML) documents parsed by :mod:`rmp.io.safexml`.

Elements are matched by local name, so files with the CAEX 3.0 namespace
(``http://www.dke.de/CAEX``) and files without a namespace read the same. Only what rmp needs is
read: ``InternalElement`` trees, their ``Attribute`` values with ``Unit``, ``Frame`` attributes,
role classes and ``ExternalDataReference`` interfaces.
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike

import numpy as np
from lxml import etree

from rmp.errors import InputError
from rmp.io.units import parse_integer, parse_number, to_internal

CAEX_NS = "http://www.dke.de/CAEX"
EXTERNAL_DATA_REFERENCE = (
    "AutomationMLInterfaceClassLib/AutomationMLBaseInterface/ExternalDataConnector/"
    "ExternalDataReference"
)
PPR_CONNECTOR = "AutomationMLInterfaceClassLib/AutomationMLBaseInterface/PPRConnector"
FRAME_TYPE = "AutomationMLBaseAttributeTypeLib/Frame"

Path_ = str | PathLike | None


def local(el) -> str:
    """Local name of an element ('' for comments and processing instructions)."""
    tag = el.tag
    if not isinstance(tag, str):
        return ""
    return tag.rpartition("}")[2]  # "{namespace}name" or "name"


def children(el, name: str) -> list:
    """Direct child elements called ``name``."""
    return [c for c in el if local(c) == name]


def describe(el) -> str:
    """``InternalElement 'Name'`` for messages."""
    name = el.get("Name")
    return f"{local(el)} '{name}'" if name else local(el)


def check_caex_root(root, path: Path_) -> None:
    """The root must be a CAEX 3.0 ``CAEXFile`` with ``FileName`` and source information."""
    if local(root) != "CAEXFile":
        raise InputError(f"not an AutomationML/CAEX file (root element is <{local(root)}>)", path)
    ns = etree.QName(root).namespace
    if ns not in (None, CAEX_NS):
        raise InputError(f"unexpected CAEX namespace '{ns}' (expected {CAEX_NS})", path)
    version = root.get("SchemaVersion")
    if version != "3.0":
        raise InputError(f"CAEX SchemaVersion '{version}' not supported (need 3.0)", path)
    if not root.get("FileName"):
        raise InputError("CAEXFile has no FileName attribute", path)
    if not children(root, "SourceDocumentInformation"):
        raise InputError("CAEXFile has no SourceDocumentInformation", path)


def instance_elements(root) -> list:
    """The top-level ``InternalElement`` of every ``InstanceHierarchy``."""
    out = []
    for ih in children(root, "InstanceHierarchy"):
        out.extend(children(ih, "InternalElement"))
    return out


def role_names(ie) -> set[str]:
    """Last path segment of every role class the element requires or supports."""
    paths = [r.get("RefBaseRoleClassPath", "") for r in children(ie, "RoleRequirements")]
    paths += [r.get("RefRoleClassPath", "") for r in children(ie, "SupportedRoleClass")]
    return {p.rstrip("/").rsplit("/", 1)[-1] for p in paths if p}


def descendants_with_role(el, role: str) -> list:
    """Every ``InternalElement`` below ``el`` (document order) that has role ``role``."""
    return [ie for ie in el.iter() if local(ie) == "InternalElement" and role in role_names(ie)]


def one_with_role(el, role: str, path: Path_, where: str) -> etree._Element:
    """The single ``InternalElement`` with ``role`` below ``el``; InputError if none or several."""
    found = descendants_with_role(el, role)
    if not found:
        raise InputError(f"{where} has no InternalElement with role {role}", path)
    if len(found) > 1:
        names = ", ".join(describe(f) for f in found)
        raise InputError(f"{where} has {len(found)} elements with role {role} ({names})", path)
    return found[0]


def attribute(el, name: str, path: Path_, required: bool = False):
    """Direct child ``Attribute`` named ``name`` (None if absent and not required)."""
    found = [a for a in children(el, "Attribute") if a.get("Name") == name]
    if len(found) > 1:
        raise InputError(f"{describe(el)} has attribute '{name}' {len(found)} times", path)
    if not found:
        if required:
            raise InputError(f"{describe(el)} has no attribute '{name}'", path)
        return None
    return found[0]


def value_text(attr) -> str | None:
    """Text of the attribute's ``Value`` (falls back to ``DefaultValue``); None if neither."""
    for tag in ("Value", "DefaultValue"):
        v = children(attr, tag)
        if v:
            return (v[0].text or "").strip()
    return None


def attr_str(el, name: str, path: Path_, default: str | None = None, required: bool = False):
    """String value of attribute ``name`` of ``el``."""
    a = attribute(el, name, path, required=required)
    if a is None:
        return default
    text = value_text(a)
    if text is None or text == "":
        if required or default is None:
            raise InputError(f"attribute '{name}' of {describe(el)} has no Value", path)
        return default
    return text


def _what(el, name: str) -> str:
    return f"attribute '{name}' of {describe(el)}"


def attr_quantity(
    el, name: str, kind: str, path: Path_, default: float | None = None, required: bool = False
) -> float | None:
    """Numeric attribute converted from its ``Unit`` to rmp's internal unit of ``kind``.

    A quantity with a physical kind must carry a ``Unit``; ``kind="count"`` takes none.
    """
    a = attribute(el, name, path, required=required)
    if a is None:
        return default
    return quantity_of(a, kind, path, _what(el, name))


def quantity_of(attr, kind: str, path: Path_, what: str) -> float:
    """Numeric value of an ``Attribute`` element, converted by its ``Unit``."""
    text = value_text(attr)
    if text is None:
        raise InputError(f"{what} has no Value", path)
    value = parse_number(text, what, path)
    unit = attr.get("Unit")
    if kind != "count" and (unit is None or not unit.strip()):
        raise InputError(f"{what} has no Unit", path)
    return to_internal(value, unit, kind, what, path)


def attr_int(el, name: str, path: Path_, default: int | None = None, required: bool = False):
    """Whole-number attribute (no unit)."""
    a = attribute(el, name, path, required=required)
    if a is None:
        return default
    text = value_text(a)
    return parse_integer(text, _what(el, name), path)


def attr_bool(el, name: str, path: Path_, default: bool = False) -> bool:
    """``xs:boolean`` attribute: true/false/1/0."""
    a = attribute(el, name, path)
    if a is None:
        return default
    text = (value_text(a) or "").lower()
    if text in ("true", "1"):
        return True
    if text in ("false", "0"):
        return False
    raise InputError(f"{_what(el, name)}: '{text}' is not a boolean (true/false)", path)


def vector_attr(
    el, name: str, kind: str, path: Path_, keys=("x", "y", "z"), required: bool = False
) -> np.ndarray | None:
    """Attribute with nested numeric attributes ``keys`` (each with its own Unit) -> array."""
    a = attribute(el, name, path, required=required)
    if a is None:
        return None
    return np.array(
        [
            quantity_of(
                attribute(a, k, path, required=True), kind, path, f"{name}.{k} of {describe(el)}"
            )
            for k in keys
        ]
    )


def frame_values(
    el, path: Path_, name: str = "Frame", required: bool = False
) -> tuple[float, float, float, float, float, float] | None:
    """AutomationML ``Frame`` attribute -> its components ``(x, y, z, rx, ry, rz)`` (mm, deg).

    Missing components are 0; every component present needs a Unit. The pose they describe
    (``R = Rz(rz)·Ry(ry)·Rx(rx)``) is built by :func:`rmp.job.frames.frame_pose`.
    """
    a = attribute(el, name, path, required=required)
    if a is None:
        return None
    known = {"x", "y", "z", "rx", "ry", "rz"}
    for sub in children(a, "Attribute"):
        if sub.get("Name") not in known:
            raise InputError(
                f"{name} of {describe(el)} has unknown component '{sub.get('Name')}' "
                "(use x, y, z, rx, ry, rz)",
                path,
            )
    vals = {}
    for k in ("x", "y", "z", "rx", "ry", "rz"):
        sub = attribute(a, k, path)
        kind = "length" if k in ("x", "y", "z") else "angle"
        vals[k] = (
            0.0 if sub is None else quantity_of(sub, kind, path, f"{name}.{k} of {describe(el)}")
        )
    return (vals["x"], vals["y"], vals["z"], vals["rx"], vals["ry"], vals["rz"])


@dataclass(frozen=True)
class ExternalRef:
    """An ``ExternalDataReference`` interface: its name, ``refURI`` and ``MIMEType``."""

    name: str
    uri: str
    mime: str | None


def external_refs(el, path: Path_) -> list[ExternalRef]:
    """The ``ExternalDataReference`` interfaces directly on ``el``."""
    out = []
    for ei in children(el, "ExternalInterface"):
        cls = (ei.get("RefBaseClassPath") or "").rstrip("/")
        if not cls.endswith("ExternalDataReference"):
            continue
        uri = attr_str(ei, "refURI", path, required=True)
        mime = attr_str(ei, "MIMEType", path, default="")
        out.append(ExternalRef(ei.get("Name") or "", uri, mime or None))
    return out


def one_external_ref(el, path: Path_, mimes: tuple[str, ...] | None = None) -> ExternalRef:
    """The single ``ExternalDataReference`` of ``el`` (optionally of one of ``mimes``)."""
    refs = external_refs(el, path)
    if mimes is not None:
        refs = [r for r in refs if r.mime is None or r.mime.lower() in mimes]
    if not refs:
        want = f" of MIMEType {' or '.join(mimes)}" if mimes else ""
        raise InputError(f"{describe(el)} has no ExternalDataReference{want}", path)
    if len(refs) > 1:
        raise InputError(f"{describe(el)} has {len(refs)} ExternalDataReferences; expected 1", path)
    return refs[0]
