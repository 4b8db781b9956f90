"""Job input (paper section 6.1): safe XML, AutomationML job and cell files, the :class:`Job`."""

from rmp.job.caex import CAEX_NS, EXTERNAL_DATA_REFERENCE
from rmp.job.cells import bundled_cells_dir, find_cells_dir, load_cell
from rmp.job.frames import frame_matrix, invert_frame, rotation_zyx
from rmp.job.loader import load_job
from rmp.job.model import Cell, Cutter, Job, Table
from rmp.job.safexml import MAX_XML_BYTES, parse_xml_bytes, read_xml, resolve_ref

__all__ = [
    "CAEX_NS",
    "Cell",
    "Cutter",
    "EXTERNAL_DATA_REFERENCE",
    "Job",
    "MAX_XML_BYTES",
    "Table",
    "bundled_cells_dir",
    "find_cells_dir",
    "frame_matrix",
    "invert_frame",
    "load_cell",
    "load_job",
    "parse_xml_bytes",
    "read_xml",
    "resolve_ref",
    "rotation_zyx",
]
