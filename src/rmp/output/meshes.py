"""Closed, outward-facing triangle meshes of the collision primitives, in numpy.

Each generator returns ``(vertices (V, 3) float, faces (F, 3) int64)`` in the solid's own
frame (centred, the axis of a solid of revolution along z), the faces wound counter-clockwise
seen from outside. The round solids are inscribed polygons: a cylinder's ``sections``-gon, a
capsule's ``latitudes`` points on each half meridian arc between the poles (no point on the
equator: the two middle points sit at ±π/(2·(latitudes − 1)) latitude) revolved in ``sections``
steps; angles start at the solid's x axis (the layout of ``trimesh.creation``'s primitives).
"""

from __future__ import annotations

import numpy as np

#: Sections of a cylinder's polygon and of a capsule's revolution; points on a capsule's meridian.
CYLINDER_SECTIONS = 32
CAPSULE_SECTIONS = 16
CAPSULE_LATITUDES = 16


def _box_faces() -> np.ndarray:
    """The 12 triangles (12, 3) of the unit cube whose corner i has the coordinate bits
    (i >> 2, i >> 1, i) & 1: per axis a and side, the quad in the axes (a + 1, a + 2)."""
    quad = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    faces = []
    for a in range(3):
        u, v = (a + 1) % 3, (a + 2) % 3
        for side in (0, 1):
            bits = np.zeros((4, 3), int)
            bits[:, a], bits[:, u], bits[:, v] = side, quad[:, 0], quad[:, 1]
            corners = bits @ np.array([4, 2, 1])
            corners = corners if side else corners[::-1]  # e_u × e_v = e_a: + side as it is
            faces += [corners[[0, 1, 2]], corners[[0, 2, 3]]]
    return np.array(faces, np.int64)


_BOX_BITS = (np.arange(8)[:, None] >> np.array([2, 1, 0])) & 1
_BOX_FACES = _box_faces()


def box_mesh(extents) -> tuple[np.ndarray, np.ndarray]:
    """The box of ``extents (3,)`` centred on the origin: 8 corners, 12 triangles."""
    return (_BOX_BITS - 0.5) * np.asarray(extents, float), _BOX_FACES.copy()


def revolved_mesh(profile, sections: int) -> tuple[np.ndarray, np.ndarray]:
    """The closed surface of the profile ``(M, 2)`` of (radius, z) revolved about z.

    The profile runs from the bottom pole to the top pole (radius 0 at both ends, > 0 between);
    its M − 2 inner points become rings of ``sections`` vertices at the angles 2π·j/sections.
    Vertices: bottom pole, the rings, top pole; faces: 2·sections·(M − 2) triangles."""
    p = np.asarray(profile, float)
    n, rings = int(sections), len(p) - 2
    phi = 2.0 * np.pi * np.arange(n) / n
    r, z = p[1:-1, 0, None], np.broadcast_to(p[1:-1, 1, None], (rings, n))
    ring = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=-1).reshape(-1, 3)
    vertices = np.vstack([[0.0, 0.0, p[0, 1]], ring, [0.0, 0.0, p[-1, 1]]])
    j, j1 = np.arange(n), (np.arange(n) + 1) % n
    lo = 1 + n * np.arange(rings - 1)[:, None]  # first vertex of each ring below a band
    hi = lo + n
    band = np.concatenate(
        [
            np.stack([lo + j, lo + j1, hi + j1], axis=-1),
            np.stack([lo + j, hi + j1, hi + j], axis=-1),
        ],
        axis=1,
    ).reshape(-1, 3)
    top, last = len(vertices) - 1, 1 + n * (rings - 1)
    bottom_fan = np.stack([np.zeros(n, int), 1 + j1, 1 + j], axis=-1)
    top_fan = np.stack([np.full(n, top), last + j, last + j1], axis=-1)
    return vertices, np.vstack([bottom_fan, band, top_fan]).astype(np.int64)


def cylinder_mesh(radius: float, height: float, sections: int = CYLINDER_SECTIONS):
    """The cylinder of ``radius`` and ``height`` along z, centred: a ``sections``-gon prism."""
    h = float(height) / 2.0
    return revolved_mesh([[0.0, -h], [radius, -h], [radius, h], [0.0, h]], sections)


def capsule_mesh(
    radius: float,
    height: float,
    latitudes: int = CAPSULE_LATITUDES,
    sections: int = CAPSULE_SECTIONS,
):
    """The capsule of ``radius`` whose end-sphere centres lie ``height`` apart on z, centred.

    The meridian: ``latitudes`` (even) points at the latitudes θ from −π/2 to π/2, the lower
    half about the centre −height/2, the upper about +height/2."""
    theta = np.linspace(-np.pi / 2.0, np.pi / 2.0, int(latitudes))
    r = float(radius) * np.cos(theta)
    r[[0, -1]] = 0.0
    z = float(radius) * np.sin(theta) + np.where(theta < 0.0, -0.5, 0.5) * float(height)
    return revolved_mesh(np.column_stack([r, z]), sections)


def transform_points(T, points) -> np.ndarray:
    """``points (V, 3)`` mapped by the homogeneous transform ``T (4, 4)``: R·p + t."""
    T = np.asarray(T, float)
    return np.asarray(points, float) @ T[:3, :3].T + T[:3, 3]
