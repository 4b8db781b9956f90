"""A glTF 2.0 binary (``.glb``) of a node tree of coloured meshes and lines, in numpy and json.

The file: a 12-byte header (``glTF``, version 2, total length), a JSON chunk (padded with
spaces) and a BIN chunk (padded with zeros), all little-endian, every chunk and buffer view
4-byte aligned. Each :class:`Primitive` becomes one mesh of POSITION (float32 VEC3, with the
min/max the specification requires), COLOR_0 (normalised uint8 RGBA per vertex) and, for
triangles, uint32 indices; equal data is stored once. The same tree gives the same bytes.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass

import numpy as np

TRIANGLES, LINES = 4, 1
_FLOAT, _UINT8, _UINT32 = 5126, 5121, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_TYPES = {1: "SCALAR", 3: "VEC3", 4: "VEC4"}
#: A plain white, non-metallic material: line colours show as their COLOR_0.
_LINE_MATERIAL = {
    "pbrMetallicRoughness": {
        "baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0, "roughnessFactor": 0,
    }
}  # fmt: skip


@dataclass(frozen=True)
class Primitive:
    """Triangles (``indices (F, 3)``) or lines (``indices`` None: vertices 2i, 2i + 1 are
    segment i) through ``positions (V, 3)``, coloured per vertex by ``colours (V, 4)`` RGBA
    0-255."""

    positions: np.ndarray
    colours: np.ndarray
    indices: np.ndarray | None = None

    def __post_init__(self) -> None:
        v = np.asarray(self.positions)
        if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0:
            raise ValueError(f"positions must be (V > 0, 3), got {v.shape}")
        if np.shape(self.colours) != (len(v), 4):
            raise ValueError(f"colours must be ({len(v)}, 4), got {np.shape(self.colours)}")
        if self.indices is None and len(v) % 2:
            raise ValueError("lines need an even number of vertices")
        if self.indices is not None:
            f = np.asarray(self.indices)
            if f.ndim != 2 or f.shape[1] != 3 or (f.size and not 0 <= f.min() <= f.max() < len(v)):
                raise ValueError("indices must be (F, 3) vertex numbers")


@dataclass(frozen=True)
class Node:
    """A named node: its transform ``matrix (4, 4)`` in its parent (None: the identity), its
    ``children`` and at most one ``mesh``."""

    name: str
    matrix: np.ndarray | None = None
    children: tuple[Node, ...] = ()
    mesh: Primitive | None = None


class _Buffer:
    """The BIN chunk being filled: buffer views and their accessors, equal data stored once."""

    def __init__(self) -> None:
        self.blobs: list[bytes] = []
        self.size = 0
        self.views: list[dict] = []
        self.accessors: list[dict] = []
        self._seen: dict[tuple, int] = {}

    def accessor(self, data: np.ndarray, component: int, target: int, normalized=False) -> int:
        """The accessor of ``data (count, width)`` (width 1, 3 or 4), added if new."""
        blob = np.ascontiguousarray(data).tobytes()
        key = (component, data.shape[1], normalized, target, blob)
        if key in self._seen:
            return self._seen[key]
        self.views.append(
            {"buffer": 0, "byteOffset": self.size, "byteLength": len(blob), "target": target}
        )
        self.blobs.append(blob + bytes(-len(blob) % 4))
        self.size += len(self.blobs[-1])
        cast = float if component == _FLOAT else int
        acc = {"bufferView": len(self.views) - 1, "componentType": component}
        if normalized:
            acc["normalized"] = True
        acc |= {
            "count": len(data),
            "type": _TYPES[data.shape[1]],
            "min": [cast(x) for x in data.min(axis=0)],
            "max": [cast(x) for x in data.max(axis=0)],
        }
        self.accessors.append(acc)
        self._seen[key] = len(self.accessors) - 1
        return self._seen[key]


def _mesh(prim: Primitive, name: str, buf: _Buffer) -> dict:
    """The glTF mesh of ``prim``, its data added to ``buf``."""
    pos = np.asarray(prim.positions, "<f4")
    attributes = {
        "POSITION": buf.accessor(pos, _FLOAT, _ARRAY_BUFFER),
        "COLOR_0": buf.accessor(np.asarray(prim.colours, np.uint8), _UINT8, _ARRAY_BUFFER, True),
    }
    if prim.indices is None:
        return {
            "name": name,
            "primitives": [{"attributes": attributes, "mode": LINES, "material": 0}],
        }
    faces = np.asarray(prim.indices, "<u4").reshape(-1, 1)
    indices = buf.accessor(faces, _UINT32, _ELEMENT_ARRAY_BUFFER)
    return {
        "name": name,
        "primitives": [{"attributes": attributes, "indices": indices, "mode": TRIANGLES}],
    }


def _flatten(root: Node) -> list[Node]:
    """The nodes of the tree below and including ``root``, in depth-first pre-order."""
    out, stack = [], [root]
    while stack:
        node = stack.pop()
        out.append(node)
        stack.extend(reversed(node.children))
    return out


def _document(roots: tuple[Node, ...], generator: str) -> tuple[dict, bytes]:
    """The glTF JSON document of the trees ``roots`` and its binary buffer."""
    nodes = [n for root in roots for n in _flatten(root)]
    index = {id(n): i for i, n in enumerate(nodes)}
    buf, meshes, out = _Buffer(), [], []
    for node in nodes:
        entry: dict = {"name": node.name}
        if node.children:
            entry["children"] = [index[id(c)] for c in node.children]
        if node.matrix is not None and not np.array_equal(node.matrix, np.eye(4)):
            entry["matrix"] = [float(x) for x in np.asarray(node.matrix, float).T.ravel()]
        if node.mesh is not None:
            entry["mesh"] = len(meshes)
            meshes.append(_mesh(node.mesh, node.name, buf))
        out.append(entry)
    doc = {
        "asset": {"version": "2.0", "generator": generator},
        "scene": 0,
        "scenes": [{"nodes": [index[id(r)] for r in roots]}],
        "nodes": out,
    }
    if meshes:
        doc |= {"meshes": meshes, "accessors": buf.accessors, "bufferViews": buf.views}
        doc["buffers"] = [{"byteLength": buf.size}]
    if any(p.get("mode") == LINES for m in meshes for p in m["primitives"]):
        doc["materials"] = [_LINE_MATERIAL]
    return doc, b"".join(buf.blobs)


def glb_bytes(roots: tuple[Node, ...], generator: str = "rmp") -> bytes:
    """The ``.glb`` file of the node trees ``roots`` (the scene's top-level nodes)."""
    doc, binary = _document(tuple(roots), generator)
    text = json.dumps(doc, separators=(",", ":"), allow_nan=False).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text
    if binary:
        chunks += struct.pack("<I4s", len(binary), b"BIN\x00") + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks
