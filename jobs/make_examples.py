"""Write the workpiece STLs of the example jobs, reproducibly: ``python jobs/make_examples.py``.

Each part is a prismatic block (flat bottom at z = 0, a planar top face that may be inclined)
with a polygonal pocket sunk into, or a boss raised from, its top face. The meshes are built
triangle by triangle and checked (closed, consistently wound, positive volume, exact top-face
area) before they are written as binary STL with trimesh. Like CAD exports, the long straight
edges are split into several collinear triangle edges; ``rmp edges`` merges them again.

Parts (mm, in the part's own frame):

* ``paper_square/block.stl`` — ST-37 block 160 x 160 x 60 with an 86 x 86 mm, 1 mm deep square
  pocket in the top face; the pocket floor edges are the paper's square A-B-C-D (section 6.2).
* ``hex_boss/plate.stl`` — C45 plate 240 x 200 x 25 with a hexagonal boss (60 mm sides,
  5 mm high) to be contour-milled.
* ``inclined_pocket/wedge.stl`` — 6061-T6 wedge 160 x 120, 40 mm high at x = −80 and 100 mm at
  x = +80 (top face inclined atan(60/160) = 20.56°), with an 80 x 60 mm, 1 mm deep pocket in
  the inclined face.
* ``multipass_slot/bar.stl`` — C45 bar 120 x 60 x 30 with a straight slot 8 mm wide and 6 mm
  deep along x through its whole length (floor at z = 24, walls at y = ±4), milled in three
  passes of 2 mm by a D8 slot drill on the centre line y = 0.
* ``clamped_plate/plate.stl`` — aluminium plate 220 x 180 x 20 with a 100 x 60 mm, 1 mm deep
  rectangular pocket; the job clamps it with a strap clamp beside the pocket (a box fixture of
  the job, not part of the mesh).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent


def _subdivide(poly: np.ndarray, pieces: int) -> np.ndarray:
    """Insert ``pieces - 1`` collinear points on every side of a closed polygon (n, d)."""
    out = []
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        for t in np.arange(pieces) / pieces:
            out.append(a + t * (b - a))
    return np.array(out)


def _area(poly2: np.ndarray) -> float:
    x, y = poly2[:, 0], poly2[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _zipper(outer2: np.ndarray, inner2: np.ndarray, centre: np.ndarray):
    """Triangulate the ring between two CCW polygons star-shaped about ``centre``.

    Returns triangles as index pairs (ring, index) with ring 0 = outer, 1 = inner, CCW.
    """

    def ordered(poly):
        ang = np.arctan2(poly[:, 1] - centre[1], poly[:, 0] - centre[0])
        start = int(np.argmin(ang))
        idx = [(start + k) % len(poly) for k in range(len(poly))]
        a = np.unwrap(ang[idx])
        a = a - a[0] + ang[start]
        return idx, a

    oi, oa = ordered(outer2)
    ii, ia = ordered(inner2)
    oi, oa = oi + [oi[0]], np.append(oa, oa[0] + 2 * np.pi)
    ii, ia = ii + [ii[0]], np.append(ia, ia[0] + 2 * np.pi)
    tris = []
    i = j = 0
    while i < len(oi) - 1 or j < len(ii) - 1:
        advance_outer = j == len(ii) - 1 or (i < len(oi) - 1 and oa[i + 1] <= ia[j + 1])
        if advance_outer:
            tris.append(((0, oi[i]), (0, oi[i + 1]), (1, ii[j])))
            i += 1
        else:
            tris.append(((0, oi[i]), (1, ii[j + 1]), (1, ii[j])))
            j += 1
    return tris


def prism_with_feature(
    outer_xy: np.ndarray,
    slope_x: float,
    height_at_origin: float,
    feature_uv: np.ndarray,
    feature_height: float,
    pieces: int = 3,
    centre_uv=None,
) -> trimesh.Trimesh:
    """A prism over ``outer_xy`` (CCW) from z = 0 to the plane z = h0 + slope_x·x, with a
    feature polygon ``feature_uv`` (CCW, in the top plane's u/v coordinates centred on the plane
    point above the origin) raised by ``feature_height`` (> 0: boss) or sunk (< 0: pocket).
    Both polygons must be star-shaped about ``centre_uv`` (default: the feature's vertex mean),
    the centre of the top face's triangulation."""
    outer_xy = _subdivide(np.asarray(outer_xy, float), pieces)
    feature_uv = _subdivide(np.asarray(feature_uv, float), pieces)
    theta = np.arctan(slope_x)
    u = np.array([np.cos(theta), 0.0, np.sin(theta)])
    v = np.array([0.0, 1.0, 0.0])
    n = np.cross(u, v)
    o = np.array([0.0, 0.0, height_at_origin])

    n_out, n_in = len(outer_xy), len(feature_uv)
    bottom = np.column_stack([outer_xy, np.zeros(n_out)])
    top = np.column_stack([outer_xy, height_at_origin + slope_x * outer_xy[:, 0]])
    rim = o + feature_uv[:, :1] * u + feature_uv[:, 1:] * v
    inner = rim + feature_height * n
    # fan centres for the bottom and the pocket floor / boss top (no zero-area triangles)
    centres = np.array([bottom.mean(axis=0), inner.mean(axis=0)])
    verts = np.vstack([bottom, top, rim, inner, centres])
    B, T, R, F = 0, n_out, 2 * n_out, 2 * n_out + n_in
    CB, CF = F + n_in, F + n_in + 1

    faces = []
    for i in range(n_out):  # bottom, facing -z
        faces.append((CB, B + (i + 1) % n_out, B + i))
    for i in range(n_out):  # sides
        j = (i + 1) % n_out
        faces += [(B + i, B + j, T + j), (B + i, T + j, T + i)]
    top_uv = np.column_stack([(top - o) @ u, (top - o) @ v])
    centre = feature_uv.mean(axis=0) if centre_uv is None else np.asarray(centre_uv, float)
    for tri in _zipper(top_uv, feature_uv, centre):
        faces.append(tuple((T if ring == 0 else R) + k for ring, k in tri))
    for i in range(n_in):  # feature walls: into a pocket / out of a boss (sign of the height)
        j = (i + 1) % n_in
        faces += [(R + i, R + j, F + j), (R + i, F + j, F + i)]
    for i in range(n_in):  # pocket floor / boss top, facing +n
        faces.append((CF, F + i, F + (i + 1) % n_in))

    mesh = trimesh.Trimesh(verts, np.array(faces), process=False)
    # checks: no sliver, closed, consistently wound, outward, exact top-face area
    top_faces = np.flatnonzero(mesh.face_normals @ n > 1 - 1e-9)
    top_level = (mesh.triangles_center[top_faces] - o) @ n
    ring = np.abs(top_level) < 1e-6
    expected = _area(top_uv) - _area(feature_uv)
    checks = {
        "a zero-area triangle": mesh.area_faces.min() > 1e-3,
        "not a closed, consistently wound solid": mesh.is_watertight and mesh.is_winding_consistent,
        "inside-out": mesh.volume > 0,
        "top face area wrong": abs(mesh.area_faces[top_faces[ring]].sum() - expected)
        < 1e-6 * expected,
    }
    for what, ok in checks.items():
        if not ok:
            raise RuntimeError(f"generated mesh is bad: {what}")
    return mesh


def regular_polygon(n: int, radius: float, phase_deg: float = 0.0) -> np.ndarray:
    a = np.radians(phase_deg + 360.0 * np.arange(n) / n)
    return radius * np.column_stack([np.cos(a), np.sin(a)])


def rectangle(sx: float, sy: float) -> np.ndarray:
    return np.array([[-sx / 2, -sy / 2], [sx / 2, -sy / 2], [sx / 2, sy / 2], [-sx / 2, sy / 2]])


def through_slot(length: float, width: float, height: float, slot_w: float, slot_d: float):
    """A bar ``length`` (x) × ``width`` (y) × ``height`` (z), centred on x = y = 0 with its
    bottom at z = 0, with a slot ``slot_w`` wide and ``slot_d`` deep along x through it."""
    w, sw, h, f = width / 2, slot_w / 2, height, height - slot_d
    # cross-section in (y, z), counter-clockwise, and its triangulation (no T-junctions)
    yz = np.array([[-w, 0], [w, 0], [w, h], [sw, h], [sw, f], [-sw, f], [-sw, h], [-w, h]])
    cap = [(0, 1, 4), (1, 2, 3), (1, 3, 4), (0, 4, 5), (0, 5, 6), (0, 6, 7)]
    n = len(yz)
    x0, x1 = -length / 2, length / 2
    verts = np.vstack([np.column_stack([np.full(n, x), yz]) for x in (x0, x1)])
    faces = [(a, c, b) for a, b, c in cap]  # the x0 end faces -x
    faces += [(n + a, n + b, n + c) for a, b, c in cap]  # the x1 end faces +x
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]
    mesh = trimesh.Trimesh(verts, np.array(faces), process=False)
    expected = length * (width * height - slot_w * slot_d)
    if not (mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
            and abs(mesh.volume - expected) < 1e-6 * expected):  # fmt: skip
        raise RuntimeError("generated mesh is bad: not a closed, outward solid of its volume")
    return mesh


def parts() -> dict[str, trimesh.Trimesh]:
    """The example workpieces, keyed by their path relative to ``jobs/``."""
    return {
        "paper_square/block.stl": prism_with_feature(
            rectangle(160, 160), 0.0, 60.0, rectangle(86, 86), -1.0
        ),
        "hex_boss/plate.stl": prism_with_feature(
            rectangle(240, 200), 0.0, 25.0, regular_polygon(6, 60.0), 5.0
        ),
        "inclined_pocket/wedge.stl": prism_with_feature(
            rectangle(160, 120), 60.0 / 160.0, 70.0, rectangle(80, 60), -1.0
        ),
        "multipass_slot/bar.stl": through_slot(120.0, 60.0, 30.0, 8.0, 6.0),
        "clamped_plate/plate.stl": prism_with_feature(
            rectangle(220, 180), 0.0, 20.0, rectangle(100, 60), -1.0
        ),
    }


def main() -> None:
    for rel, mesh in parts().items():
        out = HERE / rel
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(trimesh.exchange.stl.export_stl(mesh))
        print(f"{rel}: {len(mesh.faces)} triangles, volume {mesh.volume:.1f} mm^3")


if __name__ == "__main__":
    main()
