"""Depth passes of a job: the job of each pass, one motion of all passes, their output figures.

A process with ``TotalDepth`` and ``DeepCut`` mills n = ceil(TotalDepth / DeepCut) passes of
a_p = TotalDepth / n each (:class:`~rmp.process.model.EntryPlan`); pass i (0-based) is the job's
contour shifted along the tool axis by −(n−1−i)·a_p, the last pass on the contour. Every pass
has its own cost map and plan (:func:`rmp.pipeline.run_passes`); the program runs them in order,
each from its approach to its retract, between one PTP home at the start and one at the end.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rmp.job import Job
from rmp.motion import Motion
from rmp.motion.entry import is_closed, ramp_length_mm
from rmp.process import pass_process

#: Cost map of pass i ≥ 2 (pass 1's is ``costmap.csv``).
PASS_COSTMAP = "costmap_pass{}.csv"
#: Globs of the per-pass files (for removing outputs of earlier runs).
PASS_FILE_PATTERNS = ("costmap_pass*.csv",)


@dataclass(frozen=True)
class PassRun:
    """One depth pass as planned: its job (shifted process), space, cost map, plans, motion."""

    index: int
    job: Job
    space: object
    costmap: object
    costmap_seconds: float
    plans: object
    motion: Motion
    costmap_csv: object = None  # rmp.output.beside.FileBeside making its costmap.csv, or None


def pass_job(job: Job, i: int) -> Job:
    """The job of depth pass ``i`` (0-based): the process shifted to the pass's depth."""
    return job if job.process.n_passes == 1 else replace(job, process=pass_process(job.process, i))


def join_motions(motions: list[Motion]) -> Motion:
    """The motions of the passes in program order, one :class:`Motion`."""
    fields = ("T_base_tcp", "q", "kind", "edge", "k", "dalpha_deg", "R_base_feed")
    return Motion(*(np.concatenate([getattr(m, f) for m in motions]) for f in fields))


def pass_index(motions: list[Motion]) -> np.ndarray:
    """1-based pass of every point of :func:`join_motions` (N,)."""
    return np.concatenate([np.full(len(m.kind), i + 1) for i, m in enumerate(motions)])


def entry_block(job: Job) -> dict:
    """The summary ``entry`` entry: lead-in/out, their sizes, the overlap."""
    e = job.process.entry
    return {
        "lead_in": e.lead_in,
        "lead_out": e.lead_out,
        "lead_radius_mm": float(e.lead_radius_mm),
        "ramp_angle_deg": float(e.ramp_angle_deg),
        "ramp_length_mm": ramp_length_mm(e),
        "overlap_mm": float(e.overlap_mm if is_closed(job) else 0.0),
    }


def passes_block(runs: list[PassRun]) -> list[dict]:
    """The summary ``passes`` entry: per pass its depth, a_p, force, plan figures, points."""
    out = []
    for run in runs:
        e, planned = run.job.process.entry, run.plans.planned
        out.append({
            "pass": run.index + 1,
            "depth_mm": float((run.index + 1) * e.step_mm),
            "shift_mm": float(e.pass_shift_mm(run.index)),
            "a_p_mm": float(e.step_mm),
            "force_N": float(run.job.process.force_N),
            "mean_dev_mm": float(planned.mean_mm),
            "max_dev_mm": float(planned.max_mm),
            "points": int(len(run.motion.kind)),
            "costmap": "costmap.csv" if run.index == 0 else PASS_COSTMAP.format(run.index + 1),
            **ends_entries(planned),
        })  # fmt: skip
    return out


def ends_entries(path) -> dict:
    """The summary's ``start`` and ``goal`` of a ``PlannedPath``: the rule that chose each end
    and Eq. 15's choice (``planning.Ends``); none for the δα = 0 baseline."""
    ends = path.extra.get("ends")
    return {} if ends is None else {end: ends.entry(end) for end in ("start", "goal")}


def ends_notes(paths) -> list[str]:
    """The warnings of the ``PlannedPath`` of each pass whose start or goal is not Eq. 15's
    (``pass i: `` before them when there are several passes)."""
    out = []
    for i, path in enumerate(paths):
        ends = path.extra.get("ends")
        notes = [] if ends is None else ends.notes()
        out += [f"pass {i + 1}: {n}" if len(paths) > 1 else n for n in notes]
    return out


def with_pass_columns(text: str, passes: np.ndarray, kinds: np.ndarray) -> str:
    """``path.csv`` text with the columns ``pass`` (1-based) and ``kind`` appended."""
    lines = text.rstrip("\n").split("\n")
    rows = [f"{line},{int(p)},{k}" for line, p, k in zip(lines[1:], passes, kinds, strict=True)]
    return "\n".join([lines[0] + ",pass,kind", *rows]) + "\n"
