"""Job input (paper section 6.1): the AutomationML job and cell files, the :class:`Job`."""

from rmp.job.cells import bundled_cells_dir, find_cells_dir, load_cell
from rmp.job.frames import frame_pose
from rmp.job.loader import load_job, read_job_element
from rmp.job.model import CONTROLLER_COMPENSATION, Cell, Cutter, Job, Table

__all__ = [
    "CONTROLLER_COMPENSATION",
    "Cell",
    "Cutter",
    "Job",
    "Table",
    "bundled_cells_dir",
    "find_cells_dir",
    "frame_pose",
    "load_cell",
    "load_job",
    "read_job_element",
]
