"""The gouge check as it was first written: the surface near the motion found with trimesh's
triangle R-tree, and the tool tested against it chunk by chunk, :data:`CHUNK_POSES` poses at a
time (:mod:`rmp.motion.gouge` prunes the chunks first). Test oracle of the pruning: the
per-pose test (``_penetration``) and the buried-tool test are the check's own, shared."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import trimesh

from rmp.motion.gouge import (
    CHUNK_POSES,
    COARSE_STEPS,
    MAX_SAMPLES,
    Gouge,
    GougeCheckTooLarge,
    Strip,
    Swept,
    ToolSolid,
    _boxes,
    _buried,
    _penetration,
)
from rmp.motion.triangles import barycentric_grid
from rmp.tolerances import GOUGE_SAMPLE_MM, GOUGE_TOL_MM


def _clip(vertices, faces, lo: np.ndarray, hi: np.ndarray):
    """The triangles ``faces`` clipped to the box ``lo, hi (3,)``: (vertices, faces)."""
    v, f = np.asarray(vertices, float), np.asarray(faces, int)
    for i in range(3):
        for sign, at in ((1.0, lo), (-1.0, hi)):
            if len(f) == 0:
                return v, f
            normal = np.zeros(3)
            normal[i] = sign
            v, f = trimesh.intersections.slice_faces_plane(v, f, normal, at)[:2]
    return v, f


def _near_triangles(mesh, lo, hi, step_mm: float):
    """The surface near the boxes ``lo, hi (B, 3)`` as small triangles (F, 3, 3) and the
    sample spacing (``step_mm``, or coarser so that at most ``MAX_SAMPLES`` are taken).

    The triangles overlapping a box (trimesh's triangle tree), clipped to the boxes' common
    bounding box (trimesh's plane slicing) and subdivided (trimesh) to edges of at most
    ``COARSE_STEPS`` spacings.
    """
    tree = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).triangles_tree
    near = sorted({int(i) for a, b in zip(lo, hi, strict=True)
                   for i in tree.intersection((*a, *b))})  # fmt: skip
    v, f = _clip(mesh.vertices, mesh.faces[near], lo.min(axis=0), hi.max(axis=0))
    if len(f) == 0:
        return np.zeros((0, 3, 3)), step_mm
    # halving the edges down to c = COARSE_STEPS·step makes at most 4·(ℓ/c)² triangles of a
    # triangle of longest edge ℓ, each with a grid of (n + 1)(n + 2)/2 samples (n = COARSE_STEPS)
    tri = v[f]
    longest2 = (np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2) ** 2).max(axis=1).sum()
    grid = (COARSE_STEPS + 1) * (COARSE_STEPS + 2) / 2
    bound = np.sqrt(4.0 * grid * longest2 / (COARSE_STEPS**2 * MAX_SAMPLES))
    step_mm = max(step_mm, float(bound))
    v, f = trimesh.remesh.subdivide_to_size(v, f, max_edge=COARSE_STEPS * step_mm, max_iter=60)
    return np.asarray(v, float)[f], step_mm


class SurfaceSamples:
    """The workpiece surface near the boxes ``lo, hi (B, 3)`` of a swept tool: the small
    triangles ``(F, 3, 3)`` of :func:`_near_triangles` (edges ≤ ``COARSE_STEPS`` × ``step_mm``)
    sampled on a barycentric grid every ``step_mm``, hashed by their centroid's cell so that
    :meth:`points_in` finds the samples in a box.
    """

    def __init__(self, small: np.ndarray, step_mm: float, lo, hi):
        self.step_mm, self.coarse_mm = step_mm, COARSE_STEPS * step_mm
        self.points, self.order = np.zeros((0, 1, 3)), None
        if small.shape[0] == 0:
            return
        self.origin = small.reshape(-1, 3).min(axis=0)
        self.shape = np.floor((small.reshape(-1, 3).max(axis=0) - self.origin) / self.cell) + 1
        keys = self._key(np.floor((small.mean(axis=1) - self.origin) / self.cell))
        boxes = zip(lo, hi, strict=True)
        used = np.isin(keys, np.concatenate([self._cells(a, b) for a, b in boxes]))
        small, keys = small[used], keys[used]
        self.points = barycentric_grid(small, COARSE_STEPS)  # edges ≤ COARSE_STEPS spacings
        self.order = np.argsort(keys, kind="stable")
        self.keys = keys[self.order]

    @property
    def cell(self) -> float:
        return 2.0 * self.coarse_mm

    def _key(self, cells: np.ndarray) -> np.ndarray:
        nx, ny, _ = self.shape.astype(np.int64)
        c = cells.astype(np.int64)
        return (c[..., 2] * ny + c[..., 1]) * nx + c[..., 0]

    def _cells(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Keys of the cells holding the centroids of triangles that may overlap a box."""
        a = np.clip(np.floor((lo - self.coarse_mm - self.origin) / self.cell), 0, self.shape - 1)
        b = np.clip(np.floor((hi + self.coarse_mm - self.origin) / self.cell), 0, self.shape - 1)
        axes = [np.arange(a[i], b[i] + 1) for i in range(3)]
        return self._key(np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3))

    def points_in(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The sample points in the box ``lo, hi (3,)``: (n, 3)."""
        if self.order is None:
            return np.zeros((0, 3))
        keys = self._cells(lo, hi)
        left = np.searchsorted(self.keys, keys, "left")
        right = np.searchsorted(self.keys, keys, "right")
        tri = [self.order[i:j] for i, j in zip(left, right, strict=True) if j > i]
        if not tri:
            return np.zeros((0, 3))
        P = self.points[np.concatenate(tri)].reshape(-1, 3)
        x, y, z = P.T
        keep = (x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1])
        return P[keep & (z >= lo[2]) & (z <= hi[2])]


def find_gouge(
    mesh,
    sw: Swept,
    solid: ToolSolid,
    strip: Strip,
    step_mm: float = GOUGE_SAMPLE_MM,
    tol_mm: float = GOUGE_TOL_MM,
) -> Gouge | None:
    """The first gouge of the swept tool ``sw`` in the workpiece ``mesh`` (None: no gouge).

    Raises GougeCheckTooLarge when the motion or the surface near it needs a spacing coarser
    than the cutter radius (``MAX_POSES``, ``MAX_SAMPLES``).

    Only the flutes cut: the strip ends at the flute length when a_p is deeper, and material
    of the strip above the flutes is the shank's gouge.
    """
    a_p = strip.depth_mm
    strip = replace(strip, depth_mm=min(a_p, solid.flute_mm))
    lo, hi = _boxes(sw, solid, tol_mm)
    small, surface_step = _near_triangles(mesh, lo, hi, step_mm)
    if max(surface_step, sw.step_mm) > solid.radius_mm:
        raise GougeCheckTooLarge(max(surface_step, sw.step_mm))
    surface = SurfaceSamples(small, surface_step, lo, hi)
    if _buried(mesh, sw, solid):
        top = sw.tip[0] - solid.length_mm * sw.axis[0]
        return Gouge(int(sw.seg[0]), float(sw.t[0]), "shank", np.nan, top)
    for b in range(lo.shape[0]):
        P = surface.points_in(lo[b], hi[b])
        if P.size == 0:
            continue
        j = np.arange(b * CHUNK_POSES, min((b + 1) * CHUNK_POSES, sw.tip.shape[0]))
        pose, n, depth, h, h_ref = _penetration(sw, j, P, solid, strip, tol_mm)
        if pose.size:
            at = pose == pose.min()
            w = int(np.argmax(np.where(at, depth, -np.inf)))
            short = sw.cutting[pose[w]] and solid.flute_mm < h_ref[w] <= a_p + tol_mm
            part = "shank" if h[w] > solid.flute_mm or short else "cutter"
            at = int(pose[w])
            return Gouge(int(sw.seg[at]), float(sw.t[at]), part, float(depth[w]), P[n[w]])
    return None
