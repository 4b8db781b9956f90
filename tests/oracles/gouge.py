"""The gouge check as it was first written: the surface near the motion found with trimesh's
triangle R-tree, and the tool tested against it chunk by chunk, :data:`CHUNK_POSES` poses at a
time (:mod:`rmp.motion.gouge` prunes the chunks first). Test oracle of the pruning: the
judgement of one chunk (``_chunk_gouge``), the buried-tool test and the samples' hashed lookup
are the check's own, shared."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import trimesh

from rmp.motion import gouge as check
from rmp.motion.gouge import (
    COARSE_STEPS,
    MAX_SAMPLES,
    Gouge,
    GougeCheckTooLarge,
    Strip,
    Swept,
    ToolSolid,
    _boxes,
    _buried,
    _chunk_gouge,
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


class SurfaceSamples(check.SurfaceSamples):
    """The check's surface samples (:class:`rmp.motion.gouge.SurfaceSamples`: the same hashed
    lookup, :meth:`points_in`), built as first written: the cells of the boxes found box by
    box, and every sample point computed at once."""

    def __init__(self, small: np.ndarray, step_mm: float, lo, hi):
        self.step_mm, self.coarse_mm = step_mm, COARSE_STEPS * step_mm
        self.small, self._points, self.order = np.zeros((0, 3, 3)), np.zeros((0, 1, 3)), None
        if small.shape[0] == 0:
            return
        self.origin = small.reshape(-1, 3).min(axis=0)
        self.shape = np.floor((small.reshape(-1, 3).max(axis=0) - self.origin) / self.cell) + 1
        keys = self._key(np.floor((small.mean(axis=1) - self.origin) / self.cell))
        boxes = zip(lo, hi, strict=True)
        used = np.isin(keys, np.concatenate([self._cells(a, b) for a, b in boxes]))
        self.small, keys = small[used], keys[used]
        self._points = barycentric_grid(self.small, COARSE_STEPS)  # edges ≤ COARSE_STEPS steps
        self.order = np.argsort(keys, kind="stable")
        self.keys = keys[self.order]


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
    for b in range(lo.shape[0]):  # every chunk in order, none left out
        g = _chunk_gouge(sw, b, (lo[b], hi[b]), surface, solid, strip, a_p, tol_mm)
        if g is not None:
            return g
    return None
