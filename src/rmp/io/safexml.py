"""Reading untrusted XML and resolving file references safely.

Job, cell and process files come from users; rmp reads them like hostile input:

* the bytes are read by rmp itself, at most :data:`MAX_XML_BYTES` (16 MiB) — nothing is
  un-gzipped, fetched or followed;
* the text must be UTF-8 (an optional BOM is accepted), must not be empty, and must contain no
  ``<!DOCTYPE`` / ``<!ENTITY`` (so no external entities, no entity expansion bombs); the parsed
  tree is checked for a DOCTYPE again;
* parsing uses :func:`lxml.etree.fromstring` with ``resolve_entities=False, no_network=True,
  load_dtd=False, huge_tree=False``; a schema named in ``xsi:schemaLocation`` is never loaded.

References (``refURI``) are relative paths only: no URL scheme (``http:``, ``file:``), no
absolute path, no drive letter, no backslash, no control characters; percent-escapes are decoded
and the result is checked again. The resolved path (after following symlinks) must stay inside
the allowed root folder.
"""

from __future__ import annotations

import re
from os import PathLike
from pathlib import Path
from urllib.parse import unquote

from lxml import etree

from rmp.errors import InputError

#: size cap for any XML file rmp reads (job, cell, process)
MAX_XML_BYTES = 16 * 1024 * 1024

_DOCTYPE = re.compile(rb"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)
_ENCODING = re.compile(rb"^\s*<\?xml[^>]*?encoding\s*=\s*[\"']([^\"']+)[\"']", re.IGNORECASE)
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:")


def read_capped(path: str | PathLike, max_bytes: int, what: str = "file") -> bytes:
    """The bytes of ``path``; InputError when it is missing, not a file or over ``max_bytes``."""
    p = Path(path)
    try:
        if not p.exists():
            raise InputError(f"{what} not found", p)
        if not p.is_file():
            raise InputError(f"{what} is not a regular file", p)
        # the size on disk first: an oversized file is refused without reading it
        if p.stat().st_size > max_bytes:
            raise InputError(f"{what} is larger than the {format_size(max_bytes)} limit", p)
        with p.open("rb") as fh:
            data = fh.read(max_bytes + 1)  # the cap holds even if the file grows meanwhile
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror or exc}", p) from None
    if len(data) > max_bytes:
        raise InputError(f"{what} is larger than the {format_size(max_bytes)} limit", p)
    return data


def format_size(n_bytes: int) -> str:
    """``16 MiB``, ``1.5 KiB``, ``100 bytes``: a byte count for messages."""
    for factor, unit in ((1 << 30, "GiB"), (1 << 20, "MiB"), (1 << 10, "KiB")):
        if n_bytes >= factor:
            return f"{n_bytes / factor:g} {unit}"
    return f"{n_bytes} bytes"


def _parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        huge_tree=False,
        dtd_validation=False,
        attribute_defaults=False,
    )


def parse_xml_bytes(data: bytes, path: str | PathLike | None = None) -> etree._Element:
    """Parse ``data`` as untrusted XML (rules in the module docstring); returns the root element."""
    if not data.strip():
        raise InputError("empty file (no XML)", path)
    if data.startswith(b"\x1f\x8b"):
        raise InputError("compressed data, not XML text", path)
    body = data[3:] if data.startswith(b"\xef\xbb\xbf") else data
    try:
        body.decode("utf-8", errors="strict")
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (bad byte at offset {exc.start})", path) from None
    if b"\x00" in body:
        raise InputError("not XML text (contains NUL bytes)", path)
    declared = _ENCODING.match(body)
    if declared and declared.group(1).decode("ascii", "replace").lower() not in ("utf-8", "utf8"):
        raise InputError(
            f"XML encoding '{declared.group(1).decode('ascii', 'replace')}' not supported "
            "(files must be UTF-8)",
            path,
        )
    if _DOCTYPE.search(body):
        raise InputError("DOCTYPE/ENTITY declarations are not allowed in rmp input files", path)
    try:
        root = etree.fromstring(body, parser=_parser())
    except etree.XMLSyntaxError as exc:
        raise InputError(f"malformed XML: {exc}", path) from None
    except ValueError as exc:  # lxml raises ValueError for a few unparsable inputs
        raise InputError(f"malformed XML: {exc}", path) from None
    if root is None:
        raise InputError("malformed XML: no root element", path)
    docinfo = root.getroottree().docinfo
    if docinfo.doctype or docinfo.internalDTD is not None or docinfo.externalDTD is not None:
        raise InputError("DOCTYPE declarations are not allowed in rmp input files", path)
    return root


def read_xml(path: str | PathLike, max_bytes: int = MAX_XML_BYTES, what: str = "XML file"):
    """Read and parse an untrusted XML file; returns the root element (``lxml.etree._Element``)."""
    return parse_xml_bytes(read_capped(path, max_bytes, what), path)


def _check_ref_text(text: str, ref: str, what: str, source) -> None:
    if any(ord(c) < 32 or ord(c) == 127 for c in text):
        raise InputError(f"{what} refURI '{ref!r}' contains control characters", source)
    if "\\" in text:
        raise InputError(f"{what} refURI '{ref}' contains a backslash (use '/')", source)
    if _SCHEME.match(text):
        raise InputError(
            f"{what} refURI '{ref}' must be a relative path, not a URL or a drive path", source
        )
    if text.startswith(("/", "~")):
        raise InputError(f"{what} refURI '{ref}' must be a relative path, not absolute", source)


def resolve_ref(
    ref: str | None,
    *,
    base_dir: str | PathLike,
    root: str | PathLike,
    source: str | PathLike | None,
    what: str = "file",
) -> Path:
    """The file a ``refURI`` names, relative to ``base_dir`` and confined to ``root``.

    Parameters
    ----------
    ref : str
        The ``refURI`` value as written.
    base_dir : path-like
        Folder the reference is relative to (the referring file's folder, or a library root).
    root : path-like
        The resolved file must lie inside this folder (checked after resolving symlinks).
    source : path-like
        The referring file, for error messages.
    what : str
        What is referenced, for error messages ("workpiece STL", "robot model" ...).
    """
    text = "" if ref is None else str(ref).strip()
    if not text:
        raise InputError(f"{what}: empty refURI", source)
    _check_ref_text(text, text, what, source)
    decoded = unquote(text)
    _check_ref_text(decoded, text, what, source)
    root_r = Path(root).resolve()
    try:
        resolved = (Path(base_dir) / decoded).resolve()
    except (OSError, RuntimeError) as exc:  # e.g. a symlink loop
        raise InputError(f"{what} refURI '{text}' cannot be resolved: {exc}", source) from None
    if not resolved.is_relative_to(root_r):
        raise InputError(
            f"{what} refURI '{text}' points outside the allowed folder {root_r.name}/", source
        )
    if not resolved.exists():
        raise InputError(f"{what} refURI '{text}': file not found", source)
    if not resolved.is_file():
        raise InputError(f"{what} refURI '{text}' is not a regular file", source)
    return resolved
