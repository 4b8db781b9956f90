"""The lowest layer: safe XML, physical units and numbers in files, CAEX (AutomationML) helpers.

Nothing here knows the method; every reader of rmp builds on it.
"""

from rmp.io.caex import CAEX_NS, EXTERNAL_DATA_REFERENCE
from rmp.io.safexml import MAX_XML_BYTES, parse_xml_bytes, read_capped, read_xml, resolve_ref
from rmp.io.units import parse_integer, parse_number, to_internal, unit_factor

__all__ = [
    "CAEX_NS",
    "EXTERNAL_DATA_REFERENCE",
    "MAX_XML_BYTES",
    "parse_integer",
    "parse_number",
    "parse_xml_bytes",
    "read_capped",
    "read_xml",
    "resolve_ref",
    "to_internal",
    "unit_factor",
]
