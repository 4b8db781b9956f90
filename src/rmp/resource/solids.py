"""Collision geometry as data: boxes, cylinders, capsules and meshes placed in a parent frame.

A :class:`Solid` is centred on its own frame ``T_parent_solid``: a box spans ``±size/2`` along
its axes, a cylinder (radius, length) and a capsule (radius, length between the centres of its
end spheres) lie along the solid's z axis, a mesh keeps its vertices in the solid frame.
``[[solids]]`` (tool files, parent $FLANGE) and ``[[envelopes]]`` (robot files, parent: the
frame of ``link`` 0..6, 0 the base) are read by :func:`read_solids` (format in
docs/robot-model.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from os import PathLike

import numpy as np

from rmp.errors import InputError
from rmp.resource.rotations import pose_from_xyzabc

SHAPES = ("box", "cylinder", "capsule", "mesh")
#: Largest dimension of a solid, mm (anything larger is a unit error).
MAX_SOLID_MM = 1e5


@dataclass(frozen=True, eq=False)
class Solid:
    """One solid of collision geometry.

    Attributes
    ----------
    name : str
    shape : str
        One of :data:`SHAPES`.
    dims_mm : ndarray, shape (3,)
        Box: size x, y, z; cylinder and capsule: (radius, length, 0); mesh: unused.
    T_parent_solid : ndarray, shape (4, 4)
        The solid's centre frame in its parent frame.
    link : int
        Robot envelopes: the link whose frame is the parent (0 base, 1..6); tool solids: 7
        ($FLANGE); obstacles: -1 (the robot base frame).
    vertices, faces : ndarray, shape (V, 3) and (F, 3), optional
        The mesh of a ``mesh`` solid, in the solid frame.
    """

    name: str
    shape: str
    dims_mm: np.ndarray
    T_parent_solid: np.ndarray = field(default_factory=lambda: np.eye(4))
    link: int = -1
    vertices: np.ndarray | None = field(default=None, repr=False)
    faces: np.ndarray | None = field(default=None, repr=False)

    def half_extents(self) -> np.ndarray:
        """Half extents (3,) of the solid's bounding box in its own frame, mm."""
        d = np.asarray(self.dims_mm, float)
        if self.shape == "box":
            return d / 2.0
        if self.shape == "cylinder":
            return np.array([d[0], d[0], d[1] / 2.0])
        if self.shape == "capsule":
            return np.array([d[0], d[0], d[1] / 2.0 + d[0]])
        return np.max(np.abs(self.vertices), axis=0)

    def grown(self, margin_mm: float) -> Solid:
        """The solid grown by ``margin_mm`` on every face (a mesh stays as it is).

        The grown solid holds every point within ``margin_mm`` of the solid (its corners reach a
        little further: up to √3 · margin for a box corner)."""
        m = float(margin_mm)
        d = np.asarray(self.dims_mm, float)
        if m == 0.0 or self.shape == "mesh":
            return self
        if self.shape == "box":
            return replace(self, dims_mm=d + 2.0 * m)
        if self.shape == "cylinder":
            return replace(self, dims_mm=np.array([d[0] + m, d[1] + 2.0 * m, 0.0]))
        return replace(self, dims_mm=np.array([d[0] + m, d[1], 0.0]))

    def placed(self, T: np.ndarray) -> Solid:
        """The solid with its frame moved to ``T @ T_parent_solid`` (parent now T's parent)."""
        return replace(self, T_parent_solid=np.asarray(T, float) @ self.T_parent_solid)


def box_solid(name: str, size_mm, T_parent_solid=None, link: int = -1) -> Solid:
    """A box of ``size_mm (3,)`` centred on ``T_parent_solid``."""
    T = np.eye(4) if T_parent_solid is None else np.asarray(T_parent_solid, float)
    return Solid(name, "box", np.asarray(size_mm, float), T, link)


def mesh_solid(name: str, vertices, faces, T_parent_solid=None) -> Solid:
    """A triangle mesh, vertices (V, 3) in the frame ``T_parent_solid``."""
    T = np.eye(4) if T_parent_solid is None else np.asarray(T_parent_solid, float)
    v = np.asarray(vertices, float)
    return Solid(name, "mesh", np.zeros(3), T, -1, v, np.asarray(faces, np.int64))


def _fail(path, where: str, what: str):
    raise InputError(f"{where}: {what}", path)


def _number(entry: dict, key: str, where: str, path) -> float:
    v = entry.get(key)
    if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v < MAX_SOLID_MM:
        _fail(
            path, f"{where}{key}", f"expected a positive number below {MAX_SOLID_MM:g}, got {v!r}"
        )
    return float(v)


def _pose(entry: dict, where: str, path) -> np.ndarray:
    v = entry.get("pose", [0.0] * 6)
    ok = isinstance(v, list) and len(v) == 6
    ok = ok and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
    if not ok or not np.all(np.abs(np.asarray(v, float)) < MAX_SOLID_MM):
        _fail(path, f"{where}pose", "expected [x, y, z, a, b, c] (mm, deg)")
    return pose_from_xyzabc(np.asarray(v, float))


def _solid(entry, where: str, path, link: int) -> Solid:
    if not isinstance(entry, dict):
        _fail(path, where.rstrip("."), "expected a table")
    allowed = {"name", "shape", "size_mm", "radius_mm", "length_mm", "pose", "link"}
    unknown = sorted(set(entry) - allowed)
    if unknown:
        _fail(path, where + unknown[0], "unknown field")
    name = entry.get("name")
    if not isinstance(name, str) or not name.strip():
        _fail(path, where + "name", f"expected a non-empty string, got {name!r}")
    shape = entry.get("shape")
    if shape not in SHAPES[:3]:
        _fail(path, where + "shape", f"expected one of box, cylinder, capsule, got {shape!r}")
    if shape == "box":
        size = entry.get("size_mm")
        if not isinstance(size, list) or len(size) != 3:
            _fail(path, where + "size_mm", "expected [x, y, z] (mm)")
        dims = np.array([_number({"v": s}, "v", where + "size_mm", path) for s in size])
    else:
        r, length = (_number(entry, k, where, path) for k in ("radius_mm", "length_mm"))
        dims = np.array([r, length, 0.0])
    return Solid(name.strip(), shape, dims, _pose(entry, where, path), link)


def read_solids(doc: dict, key: str, path: str | PathLike, links: bool) -> tuple[Solid, ...]:
    """The ``[[key]]`` array of tables of a parsed TOML file as solids.

    ``links``: every entry names its ``link`` 0..6 (robot ``[[envelopes]]``); else the solids
    are in $FLANGE (tool ``[[solids]]``, link 7). Raises InputError ``key[i].field: problem``.
    """
    entries = doc.get(key, [])
    if not isinstance(entries, list):
        _fail(path, key, "expected an array of tables")
    out = []
    for i, entry in enumerate(entries):
        where = f"{key}[{i}]."
        link = 7
        if links:
            link = entry.get("link") if isinstance(entry, dict) else None
            if isinstance(link, bool) or not isinstance(link, int) or not 0 <= link <= 6:
                _fail(path, where + "link", f"expected a link number 0..6, got {link!r}")
        elif isinstance(entry, dict) and "link" in entry:
            _fail(path, where + "link", "tool solids are in $FLANGE (no link)")
        out.append(_solid(entry, where, path, link))
    names = [s.name for s in out]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        _fail(path, key, f"two solids are named '{dup}'")
    return tuple(out)


def world_aabbs(solid_half: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounds of boxes of half extents ``solid_half (..., 3)`` at frames
    ``T (..., 4, 4)``: centre (..., 3) and half extents |R| · h (..., 3)."""
    half = np.einsum("...ij,...j->...i", np.abs(T[..., :3, :3]), solid_half)
    return T[..., :3, 3], half
