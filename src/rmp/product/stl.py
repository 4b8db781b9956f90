"""Loading a workpiece STL (binary or ASCII) as a checked :class:`rmp.product.mesh.Mesh`.

rmp reads the bytes itself (at most :data:`MAX_STL_BYTES`), decides binary vs. ASCII from the
file's structure (binary: ``84 + 50·n`` bytes for the ``n`` in its header), and rejects: a
missing or empty file, anything that is neither STL form, more than :data:`MAX_TRIANGLES`
triangles, non-finite coordinates or coordinates beyond :data:`MAX_COORD_MM`, a mesh whose
triangles all have zero area, a triangle soup (no two triangles share an edge) and
inconsistently wound triangles (the outward normals could not be trusted). Zero-area slivers
among good triangles are dropped. Identical vertices are merged. A closed mesh that is inside-out
(negative volume), or an open one whose windings disagree with the normals stored in the file, is
flipped so that face normals point out of the material.
"""

from __future__ import annotations

import re
from os import PathLike
from pathlib import Path

import numpy as np

from rmp.errors import InputError
from rmp.io.safexml import read_capped
from rmp.io.units import unit_factor
from rmp.product.mesh import Mesh, face_normals_of, merged_vertices

#: size cap for an STL file
MAX_STL_BYTES = 256 * 1024 * 1024
#: triangle-count cap
MAX_TRIANGLES = 2_000_000
#: coordinates beyond this (mm) are not a workpiece
MAX_COORD_MM = 1e6

#: a number in an ASCII STL; unambiguous (digits, then optionally '.' and digits), so a long run
#: of digits cannot make the match backtrack quadratically
_FLOAT = rb"([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf)\w*)"
_VERTEX = re.compile(rb"vertex\s+" + _FLOAT + rb"\s+" + _FLOAT + rb"\s+" + _FLOAT, re.I)
_NORMAL = re.compile(rb"facet\s+normal\s+" + _FLOAT + rb"\s+" + _FLOAT + rb"\s+" + _FLOAT, re.I)
_BINARY = np.dtype([("normal", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def _parse_binary(data: bytes, path) -> tuple[np.ndarray, np.ndarray]:
    n = int(np.frombuffer(data, "<u4", 1, 80)[0])
    if n > MAX_TRIANGLES:
        raise InputError(f"STL has {n} triangles, more than the limit of {MAX_TRIANGLES}", path)
    rec = np.frombuffer(data, _BINARY, n, 84)
    with np.errstate(invalid="ignore"):  # signalling NaNs in garbage; rejected by the caller
        return rec["v"].astype(float), rec["normal"].astype(float)


def _parse_ascii(data: bytes, path) -> tuple[np.ndarray, np.ndarray]:
    n_facets = data.count(b"endfacet")
    if n_facets > MAX_TRIANGLES:
        raise InputError(
            f"STL has {n_facets} triangles, more than the limit of {MAX_TRIANGLES}", path
        )
    vertices = _VERTEX.findall(data)
    normals = _NORMAL.findall(data)
    if n_facets == 0 or len(vertices) != 3 * n_facets or len(normals) != n_facets:
        raise InputError(
            "not a valid ASCII STL (facet/vertex structure broken: "
            f"{n_facets} facets, {len(vertices)} vertices)",
            path,
        )
    try:
        v = np.array(vertices, dtype=float).reshape(n_facets, 3, 3)
        nrm = np.array(normals, dtype=float).reshape(n_facets, 3)
    except ValueError:
        raise InputError("not a valid ASCII STL (unreadable numbers)", path) from None
    return v, nrm


def _parse(data: bytes, path) -> tuple[np.ndarray, np.ndarray]:
    if len(data) >= 84:
        n = int(np.frombuffer(data, "<u4", 1, 80)[0])
        if 84 + 50 * n == len(data):
            if n == 0:
                raise InputError("STL contains no triangles", path)
            return _parse_binary(data, path)
    head = data.lstrip()[:5].lower()
    if head == b"solid":
        return _parse_ascii(data, path)
    raise InputError("not an STL file (neither binary nor ASCII STL structure)", path)


def _refuse_too_many_binary_triangles(p: Path, max_triangles: int) -> None:
    """Refuse a binary STL over the triangle cap from its header, before reading its body."""
    try:
        if not p.is_file():  # never open a FIFO or device: read_capped refuses them
            return
        size = p.stat().st_size
        with p.open("rb") as fh:
            head = fh.read(84)
    except OSError:
        return  # missing or unreadable: read_capped reports it
    if len(head) == 84:
        n = int(np.frombuffer(head, "<u4", 1, 80)[0])
        if 84 + 50 * n == size and n > max_triangles:
            raise InputError(f"STL has {n} triangles, more than the limit of {max_triangles}", p)


def _directed_edge_duplicates(faces: np.ndarray) -> bool:
    """True when some directed edge occurs twice: two neighbours wound the same way."""
    d = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    u, counts = np.unique(d, axis=0, return_counts=True)
    return bool(np.any(counts > 1))


def load_stl(
    path: str | PathLike,
    unit: str = "mm",
    *,
    max_bytes: int = MAX_STL_BYTES,
    max_triangles: int = MAX_TRIANGLES,
) -> Mesh:
    """Read a workpiece STL; coordinates scaled from ``unit`` to mm.

    Returns
    -------
    Mesh
        Merged vertices, outward face normals, ``source`` = the path.

    Raises
    ------
    InputError
        For every problem listed in the module docstring, naming ``path``.
    """
    p = Path(path)
    scale = unit_factor(unit, "length", "STL unit", p)
    _refuse_too_many_binary_triangles(p, max_triangles)
    data = read_capped(p, max_bytes, "STL file")
    if not data.strip():
        raise InputError("empty STL file", p)
    tri, stored_normals = _parse(data, p)
    if len(tri) > max_triangles:
        raise InputError(f"STL has {len(tri)} triangles, more than the limit of {max_triangles}", p)
    if not np.all(np.isfinite(tri)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(tri), axis=(1, 2)))[0])
        raise InputError(f"STL triangle {bad + 1} has non-finite (NaN/inf) coordinates", p)
    tri = tri * scale
    if np.abs(tri).max() > MAX_COORD_MM:
        raise InputError(
            f"STL coordinates reach {np.abs(tri).max():.3g} mm, beyond {MAX_COORD_MM:.0e} mm: "
            "not a workpiece (wrong unit or garbage data)",
            p,
        )
    extent = float(np.linalg.norm(tri.reshape(-1, 3).max(0) - tri.reshape(-1, 3).min(0)))
    if extent <= 0.0:
        raise InputError("degenerate STL: all vertices coincide", p)
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    good = area2 > (1e-9 * extent) ** 2
    if not np.any(good):
        raise InputError("degenerate STL: every triangle has zero area", p)
    tri, stored_normals = tri[good], stored_normals[good]
    vertices, inverse = merged_vertices(tri.reshape(-1, 3))
    f = inverse.reshape(-1, 3)
    # merging may collapse a tiny sliver to repeated vertices: drop those faces too
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])
    f, stored_normals = f[keep], stored_normals[keep]
    if len(f) == 0:
        raise InputError("degenerate STL: no triangle left after merging vertices", p)
    mesh = Mesh.from_faces(vertices, f, str(p))
    if len(f) > 1 and len(mesh.edges_unique) == 3 * len(f):
        raise InputError("STL triangles share no edges: a triangle soup, not a surface", p)
    if _directed_edge_duplicates(f):
        raise InputError(
            "STL triangles are not consistently oriented (neighbouring faces wound the same "
            "way), so outward normals cannot be told; re-export the part as a clean solid",
            p,
        )
    if mesh.is_watertight:
        flip = mesh.volume < 0
    else:
        finite = np.isfinite(stored_normals).all(1)
        agree = np.einsum("ij,ij->i", mesh.face_normals[finite], stored_normals[finite]).sum()
        flip = agree < 0
    if flip:
        f = np.ascontiguousarray(f[:, ::-1])
        mesh = Mesh(vertices, f, face_normals_of(vertices, f), str(p))
    return mesh
