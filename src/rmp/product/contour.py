"""Assembling the contour: selected edges shorter than the snap tolerance are merged away.

CAD exports leave *slivers*: feature edges of a few micrometres between two real edges (a
rounding of a corner, a seam). A selected edge whose length is at most the snap tolerance is a
sliver; a run of consecutive slivers collapses to one point, the centroid ``c`` of the run's
endpoints (a single sliver: its midpoint), and the neighbouring edges are joined there:

* between two edges: the end of the one before and the start of the one after become ``c``
  (each moves by at most the snap tolerance);
* at the start or the end of the path: the run is dropped, the neighbouring edge keeps its
  point.

The neighbours must reach the run (their touching ends within the snap tolerance of ``c``), the
run must lie within half the snap tolerance of ``c``, and the path must keep at least one edge;
otherwise the sliver cannot be merged and the error names it, its length and what to do. Every
merge is reported as a warning. An unselected sliver between two selected edges is a gap within
the snap tolerance; :func:`~rmp.product.select_edges` joins the edges at its midpoint too.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from os import PathLike

import numpy as np

from rmp.errors import InputError
from rmp.tolerances import ZERO_LENGTH_MM


@dataclass(frozen=True, eq=False)
class Sliver:
    """A selected edge no longer than the snap tolerance (STL coordinates, mm)."""

    label: str
    edge_id: str
    start: np.ndarray  # (3,)
    end: np.ndarray  # (3,)

    @property
    def length_mm(self) -> float:
        return float(np.linalg.norm(self.end - self.start))


def _fmt(p: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in np.asarray(p) + 0.0) + ")"


def _name(s: Sliver) -> str:
    return f"edge '{s.label}' ({s.edge_id})"


def _too_short(s: Sliver, tol: float) -> str:
    if s.length_mm <= ZERO_LENGTH_MM:
        return f"{_name(s)} has zero length (start and end at {_fmt(s.start)})"
    return (
        f"{_name(s)} is {s.length_mm:.4f} mm long (from {_fmt(s.start)} to {_fmt(s.end)}), "
        f"shorter than the snap tolerance {tol:g} mm"
    )


def _runs(items: list) -> list[tuple[int, int]]:
    """Index ranges ``[i, j)`` of the maximal runs of consecutive :class:`Sliver` items."""
    flags = np.array([isinstance(it, Sliver) for it in items] + [False])
    edges = np.flatnonzero(np.diff(np.concatenate([[False], flags]).astype(int)))
    return list(zip(edges[0::2].tolist(), edges[1::2].tolist(), strict=True))


def _collapse_point(run: list[Sliver], tol: float, path) -> np.ndarray:
    """Centroid of the run's endpoints, shape (3,); every endpoint within ``tol / 2`` of it (a
    single sliver always is)."""
    pts = np.array([p for s in run for p in (s.start, s.end)])  # (2r, 3)
    c = pts.mean(axis=0)
    far = float(np.linalg.norm(pts - c, axis=1).max())
    if far > tol / 2:
        raise InputError(
            f"{_name(run[0])} to {_name(run[-1])} are each shorter than the snap tolerance "
            f"{tol:g} mm but together span {2 * far:.3f} mm: select the edge they approximate "
            "by Start and End, or lower SnapTolerance",
            path,
        )
    return c


def _check_reach(run: list[Sliver], c: np.ndarray, end: np.ndarray, who, tol: float, path):
    """The neighbour ``who`` touches the run: its point ``end`` (3,) within ``tol`` of ``c``."""
    gap = float(np.linalg.norm(end - c))
    if gap > tol:
        if run[0].length_mm <= ZERO_LENGTH_MM:
            fix = "remove it from MachiningPath or correct its Start and End"
        else:
            fix = "remove it from MachiningPath or check the order of the edges"
        raise InputError(
            f"{_too_short(run[0], tol)}, and '{who.label}' does not meet it ({gap:.3f} mm "
            f"apart): {fix}",
            path,
        )


def merge_slivers(
    items: list,
    tol_mm: float,
    path: str | PathLike | None = None,
    warnings: list[str] | None = None,
) -> list:
    """Selected edges in machining order with every :class:`Sliver` merged away.

    ``items`` holds :class:`~rmp.product.SelectedEdge` and :class:`Sliver` objects; the result
    holds only the edges, their junction points moved as the module docstring describes. One
    warning per merged run is appended to ``warnings``.

    Raises
    ------
    InputError
        A sliver that cannot be merged: no longer edge on the path, neighbours that do not reach
        it, or a run of slivers longer than the snap tolerance.
    """
    runs = _runs(items)
    if not runs:
        return list(items)
    if all(isinstance(it, Sliver) for it in items):
        longest = max(items, key=lambda s: s.length_mm)
        if longest.length_mm <= ZERO_LENGTH_MM:
            fix = "correct its Start and End"
        else:
            fix = "check ModelUnit (the STL may be in metres) or lower SnapTolerance"
        raise InputError(
            f"{_too_short(longest, tol_mm)}, and the machining path has no longer edge to merge "
            f"it into: {fix}",
            path,
        )
    out = list(items)
    for i, j in runs:
        run = items[i:j]
        c = _collapse_point(run, tol_mm, path)
        before = out[i - 1] if i > 0 else None
        after = out[j] if j < len(items) else None
        if before is not None:
            _check_reach(run, c, before.end, before, tol_mm, path)
        if after is not None:
            _check_reach(run, c, after.start, after, tol_mm, path)
        if before is not None and after is not None:
            out[i - 1] = dataclasses.replace(before, end=c.copy())
            out[j] = dataclasses.replace(after, start=c.copy())
            where = "its midpoint" if len(run) == 1 else "their centre"
            how = f"'{before.label}' and '{after.label}' join at {where} {_fmt(c)}"
        else:
            how = f"dropped from the {'start' if before is None else 'end'} of the path"
        if warnings is not None:
            names = ", ".join(_name(s) for s in run)
            length = sum(s.length_mm for s in run)
            warnings.append(
                f"{names}: {length:.4f} mm long, shorter than the snap tolerance {tol_mm:g} "
                f"mm: merged, {how}"
            )
    return [it for it in out if not isinstance(it, Sliver)]
