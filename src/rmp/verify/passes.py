"""Depth passes and entry/exit moves as ``rmp verify`` measures them.

A program of n passes runs each from its ``APPROACH`` to its ``RETRACT``; pass i (0-based) must
follow the job's contour shifted along the tool axis by −(n−1−i)·a_p
(:meth:`~rmp.process.model.EntryPlan.pass_shift_mm`). :func:`fit_passes` measures every pass
against its own contour; :func:`entry_problems` checks the lead-in/out arcs (tangent to the
path, on the side without material), the ramp (its angle, its depth) and the overlap (its
length), all from the program's targets alone.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rmp.job.model import Job
from rmp.krl.reader import KrlMotion
from rmp.motion.timing import angle_between
from rmp.process import pass_process
from rmp.tolerances import VEL_CP_STEP_M_S
from rmp.verify.path import PathFit, PathGeometry, edge_gaps, fit_path, path_geometry


def pass_of(motions: list[KrlMotion]) -> np.ndarray:
    """1-based pass of every motion (N,): a pass begins at each ``approach``; 0 before the
    first (the home move)."""
    return np.cumsum([m.kind == "approach" for m in motions]).astype(int)


def pass_geometries(job: Job) -> list[PathGeometry]:
    """The milling path of every depth pass of ``job``, first pass first."""
    n = job.process.n_passes
    if n == 1:
        return [path_geometry(job)]
    return [path_geometry(replace(job, process=pass_process(job.process, i))) for i in range(n)]


def _concat(fits: list[PathFit], sels: list[np.ndarray]) -> PathFit:
    """One :class:`PathFit` of the whole program from the fits of its passes."""

    def cat(name, dtype=float):
        parts = [np.asarray(getattr(f, name), dtype) for f in fits]
        return np.concatenate(parts) if parts else np.zeros(0, dtype)

    idx = np.concatenate([s[f.idx] for f, s in zip(fits, sels, strict=True)]).astype(int)
    seg = np.concatenate([s[f.seg] for f, s in zip(fits, sels, strict=True)]).astype(int)
    edge_sets = [es for f in fits for es in f.edge_sets]
    bad = [int(s[i]) for f, s in zip(fits, sels, strict=True) for i in f.bad_edge]
    return PathFit(idx, edge_sets, bad, cat("target_mm"), seg, cat("middle_mm"), cat("axis_deg"))


def fit_passes(job: Job, motions: list[KrlMotion], T_tcp: np.ndarray) -> PathFit:
    """:func:`fit_path` of every pass against its own contour (program passes beyond the
    job's are measured against the last one)."""
    geometries = pass_geometries(job)
    if len(geometries) == 1:
        return fit_path(geometries[0], motions, T_tcp)
    which = pass_of(motions)
    fits, sels = [], []
    for p in range(1, which.max() + 1):
        sel = np.flatnonzero(which == p)
        g = geometries[min(p, len(geometries)) - 1]
        fits.append(fit_path(g, [motions[i] for i in sel], T_tcp[sel]))
        sels.append(sel)
    return _concat(fits, sels)


def pass_gaps(job: Job, motions, T_tcp, tol_mm: float) -> list[float]:
    """Worst unmilled length (mm) of each pass's contour by that pass's cutting targets."""
    which = pass_of(motions)
    out = []
    for p, g in enumerate(pass_geometries(job), start=1):
        cut = np.array([i for i, m in enumerate(motions) if which[i] == p
                        and m.kind not in ("approach", "retract", "home", None)], int)  # fmt: skip
        if cut.size == 0:
            out.append(float(np.max(g.lengths)))
            continue
        out.append(float(edge_gaps(g, T_tcp[cut, :3, 3], tol_mm).max()))
    return out


def _free_side(job: Job) -> np.ndarray | None:
    """The lateral tool offset's direction on the first edge (base frame), None without."""
    lateral = np.array(job.process.offset_mm, float)
    lateral[2] = 0.0
    if np.linalg.norm(lateral) < 1e-9:
        return None
    s = np.asarray(job.product.rotations, float)[0] @ lateral
    return s / np.linalg.norm(s)


def circle_centre(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Centre (3,) of the circle through three points (3,)."""
    u, v = b - a, c - a
    w = np.cross(u, v)
    return a + (np.cross(w, u) * (v @ v) + np.cross(v, w) * (u @ u)) / (2.0 * (w @ w))


def arc_tangent_error_rad(arc: np.ndarray, direction: np.ndarray, at_end: bool) -> float:
    """Angle between a lead arc's tangent at its path end and the path ``direction`` (3,).

    ``arc (n, 3)`` are the arc's points (n ≥ 3) in program order; the lead-in meets the path
    at its last point, the lead-out at its first (``at_end`` False)."""
    a, b, c = arc[0], arc[len(arc) // 2], arc[-1]
    centre = circle_centre(a, b, c)
    p, q = (arc[-1], arc[-2]) if at_end else (arc[0], arc[1])
    axis = np.cross(b - a, c - b)
    tangent = np.cross(axis, p - centre)
    if at_end:
        tangent *= np.sign(tangent @ (p - q))
    else:
        tangent *= np.sign(tangent @ (q - p))
    return float(angle_between(tangent, direction))


def ramp_angle_deg(top: np.ndarray, bottom: np.ndarray, axis: np.ndarray) -> float:
    """Descent angle (deg) of the straight move ``top → bottom`` below the plane ⟂ ``axis``."""
    d = bottom - top
    down = float(d @ axis)
    return float(np.degrees(np.arctan2(down, np.linalg.norm(d - down * axis))))


def pass_entries(motions: list[KrlMotion], T_tcp: np.ndarray) -> list[dict]:
    """Per pass, the target positions of each entry/exit kind and the first and last path
    point: ``{kind: (m, 3)}`` with the keys plunge, leadin, ramp, path, overlap, leadout."""
    which = pass_of(motions)
    out = []
    for p in range(1, which.max() + 1):
        sel = np.flatnonzero(which == p).tolist()
        by = {}
        for kind in ("plunge", "leadin", "ramp", "path", "overlap", "leadout"):
            idx = [i for i in sel if motions[i].kind == kind]
            by[kind] = T_tcp[idx, :3, 3] if idx else np.zeros((0, 3))
        first = next((by[k] for k in ("leadin", "ramp") if len(by[k])), by["plunge"])
        by["start"] = first[-1] if len(first) else None  # the first point on the contour
        by["axis"] = T_tcp[sel[0], :3, 2]
        by["motions"] = [motions[i] for i in sel]
        out.append(by)
    return out


def entry_problems(job: Job, motions, T_tcp, tol_mm: float, tol_deg: float) -> list[str]:
    """What is wrong with the entries and exits of every pass (empty: nothing)."""
    e, problems = job.process.entry, []
    side = _free_side(job)
    for p, by in enumerate(pass_entries(motions, T_tcp), start=1):
        z, path = by["axis"], by["path"]
        if len(path) < 1:
            continue
        if e.lead_in == "arc" and len(by["leadin"]):
            arc = np.vstack([by["plunge"][-1:], by["leadin"]])
            direction = path[0] - arc[-1]
            err = np.degrees(arc_tangent_error_rad(arc, direction, at_end=True))
            if err > tol_deg:
                problems.append(f"pass {p}: lead-in arc {err:.4f} deg off the path's tangent")
            if side is not None and np.min((arc - arc[-1]) @ side) < -tol_mm:
                problems.append(f"pass {p}: lead-in arc enters the material side")
        if e.lead_in == "ramp" and len(by["ramp"]) >= 2:
            got = ramp_angle_deg(by["plunge"][-1], by["ramp"][0], z)
            length = np.linalg.norm(by["ramp"][0] - by["plunge"][-1])
            if abs(np.tan(np.radians(got)) - np.tan(np.radians(e.ramp_angle_deg))) * length > (
                tol_mm
            ):
                problems.append(f"pass {p}: ramp descends at {got:.4f} deg, not "
                                f"{e.ramp_angle_deg:g} deg")  # fmt: skip
        if e.lead_out == "arc" and len(by["leadout"]) >= 2:
            start = by["overlap"][-1] if len(by["overlap"]) else path[-1]
            arc = np.vstack([start[None], by["leadout"]])
            direction = start - (by["overlap"][-2] if len(by["overlap"]) > 1 else path[-1])
            if np.linalg.norm(direction) < 1e-9:
                direction = path[1] - path[0]
            err = np.degrees(arc_tangent_error_rad(arc, direction, at_end=False))
            if err > tol_deg:
                problems.append(f"pass {p}: lead-out arc {err:.4f} deg off the path's tangent")
        if e.overlap_mm > 0 and len(by["overlap"]):
            past = float(np.linalg.norm(by["overlap"][-1] - by["start"]))
            if abs(past - e.overlap_mm) > tol_mm:
                problems.append(f"pass {p}: overlap {past:.4f} mm, not {e.overlap_mm:g} mm")
        entering = job.process.entering_feed_mm_min / 60000.0
        feed = job.process.feed_mm_min / 60000.0
        for m in by["motions"]:
            want = {"plunge": entering, "leadin": entering, "ramp": entering,
                    "overlap": feed, "leadout": feed}.get(m.kind)  # fmt: skip
            if want is not None and (
                m.vel_cp is None or abs(m.vel_cp - want) > VEL_CP_STEP_M_S / 2
            ):
                problems.append(f"pass {p}: {m.kind} move at $VEL.CP {m.vel_cp}, not {want:.6g}")
                break
    return problems
