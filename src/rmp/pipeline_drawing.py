"""The pictures of a run: ``costmap.png``, ``deviation.png`` and ``scene.glb``.

:class:`Drawing` draws each as soon as its data exist: ``costmap.png`` when pass 1 is planned
(:meth:`Drawing.plans_made`), the deviation plot and the scene when the motion and its loads
are known (:meth:`Drawing.motion_known`). With a plotting process
(:mod:`rmp.output.plot_worker`) they are drawn there while the run goes on; without one, here.
Either way the same functions make the same bytes, which :meth:`Drawing.write` puts into the
run's output folder.
"""

from __future__ import annotations

import numpy as np

from rmp.job import Job
from rmp.job.scene import collision_scene
from rmp.krl import RobotProgram
from rmp.motion import CUTTING, ON_PATH, PathLoads, is_kind
from rmp.output.plot_data import map_view, path_axis
from rmp.output.plot_worker import PlotWorker, Ticket, drawing_function
from rmp.rmpspace import CostMap
from rmp.settings import Settings

#: The files a drawing makes, in the order written.
PICTURES = ("costmap.png", "deviation.png", "scene.glb")
#: The worker lane of each picture: the two PNGs side by side, the scene after the cost map.
LANE = {"costmap.png": 0, "deviation.png": 1, "scene.glb": 0}
#: Most motion points whose clearance the scene measures to find the closest pose.
SCENE_CLEARANCE_SAMPLES = 60


def import_plotting() -> None:
    """Import matplotlib and the scene writer (for the plots and scene.glb drawn here) before
    the output folder is made: an import is a second or so in which an ending signal can be
    lost inside the import machinery or a library's ``except BaseException``, and the writing
    phase runs none."""
    from rmp.output import plots, scene

    del plots, scene


class Drawing:
    """The pictures of one run, drawn by ``worker`` (a plotting process) or, without one, in
    this process; ``enabled`` False draws nothing."""

    def __init__(self, job: Job, settings: Settings, worker: PlotWorker | None = None) -> None:
        self.job, self.settings, self.worker = job, settings, worker
        self.enabled = bool(settings.plots)
        self._calls: dict[str, tuple[str, tuple, dict]] = {}
        self._tickets: dict[str, Ticket] = {}

    def _add(self, name: str, call: tuple[str, tuple, dict]) -> None:
        if name in self._calls:
            return
        self._calls[name] = call
        if self.worker is not None:
            self._tickets[name] = self.worker.submit([call], lane=LANE[name])

    def plans_made(self, costmap: CostMap, plans) -> None:
        """Pass 1 is planned: ``costmap.png`` of ``costmap`` with the plan and the baseline."""
        if self.enabled:
            self._add("costmap.png", _costmap_call(self.job, self.settings, costmap, plans))

    def motion_known(self, costmap, plans, program, before: PathLoads, compensated) -> None:
        """The program and the loads along it (``before``: of the uncompensated motion) are
        known: ``deviation.png`` and ``scene.glb``. ``program`` may be the uncompensated
        :class:`~rmp.motion.Motion` itself (its ``k``, ``kind``, ``q`` and ``T_base_tcp`` are
        the program's): the pictures are then sent before the motion's checks. Later calls
        send nothing new."""
        if not self.enabled:
            return
        self.plans_made(costmap, plans)
        calls = _deviation_call(self.job, self.settings, costmap, plans, program, before,
                                compensated)  # fmt: skip
        self._add("deviation.png", calls)
        self._add("scene.glb", _scene_call(self.job, self.settings, program, before))

    def prepare(self) -> None:
        """Before the output folder is made: the imports for drawing here, if it is here."""
        if self.enabled and self.worker is None:
            import_plotting()

    def write(self, tmp) -> list[str]:
        """Write the pictures into the folder ``tmp`` (drawn here, or the plotting process's
        bytes once it is done); returns their file names."""
        names = [name for name in PICTURES if name in self._calls]
        for name in names:
            (tmp / name).write_bytes(self._bytes(name))
        return names

    def _bytes(self, name: str) -> bytes:
        if name in self._tickets:
            return self._tickets[name].result()[0]
        function, args, kwargs = self._calls[name]
        return drawing_function(function)(*args, **kwargs)


def _labels_title(job: Job, settings: Settings) -> tuple[tuple[str, ...], str]:
    labels = tuple(job.product.labels) or tuple(job.product.edge_ids)
    return labels, f"{job.name}: {settings.planner} / {settings.objective}"


def _costmap_call(job, settings, costmap, plans) -> tuple[str, tuple, dict]:
    labels, title = _labels_title(job, settings)
    planned, baseline = plans.planned, plans.baseline
    args = (map_view(costmap), planned.k, planned.dalpha_deg, baseline.k, baseline.dalpha_deg)
    return "costmap_png", args, {"edge_labels": labels, "title": title}


def baseline_on_map(costmap: CostMap, baseline) -> tuple[np.ndarray, np.ndarray]:
    """Deviation (n_k, 3) and validity (n_k,) of the baseline's states on the map (NaN where
    its rotation is off the grid)."""
    j = np.asarray(baseline.j, int)
    rows = np.arange(j.size)
    col = np.clip(j, 0, None)
    dx = np.where((j >= 0)[:, None], np.asarray(costmap.dx_mm, float)[rows, col], np.nan)
    valid = (j >= 0) & np.asarray(costmap.valid, bool)[rows, col]
    return dx, valid


def _deviation_call(job, settings, costmap, plans, program, before, compensated):
    labels, title = _labels_title(job, settings)
    on_path = is_kind(program.kind, ON_PATH)
    base_dx, base_valid = baseline_on_map(costmap, plans.baseline)
    residual = None if compensated is None else compensated.residual_mm[on_path]
    args = (program.k[on_path], before.dx_mm[on_path], plans.baseline.k, base_dx)
    kwargs = {"costmap": path_axis(costmap), "edge_labels": labels, "title": title,
              "baseline_valid": base_valid, "residual_mm": residual}  # fmt: skip
    return "deviation_png", args, kwargs


def _scene_call(job: Job, settings: Settings, program: RobotProgram, before: PathLoads):
    """``scene.glb``: the cell, the path by deviation and the bodies at start, middle, end and
    the pose of least clearance."""
    from rmp.output.scene import scene_parts
    from rmp.resource.collision import clearances

    collision = collision_scene(job, settings.collision_clearance_mm)
    cut = np.flatnonzero(is_kind(program.kind, CUTTING))
    on_path = is_kind(program.kind, ON_PATH)
    q = np.asarray(program.q, float)
    poses = {
        "robot@start": q[cut[0]],
        "robot@middle": q[cut[len(cut) // 2]],
        "robot@end": q[cut[-1]],
    }
    every = np.unique(np.linspace(0, len(q) - 1, min(len(q), SCENE_CLEARANCE_SAMPLES)).astype(int))
    poses["robot@closest"] = q[every[int(np.argmin(clearances(collision, q[every])))]]
    path = np.asarray(program.T_base_tcp, float)[on_path, :3, 3]
    deviation = np.linalg.norm(np.asarray(before.dx_mm, float)[on_path], axis=1)
    parts = scene_parts(collision, job.cell.T_world_base, poses, path, deviation)
    return "scene_glb", (parts,), {}
