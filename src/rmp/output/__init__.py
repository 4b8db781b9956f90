"""Output files of ``rmp plan`` besides the KRL program: the cost map and path CSVs,
``summary.json``, the plots, and the all-or-nothing output folder.

A leaf: it writes what it is given (the cost map, the program's points and the loads along
them) and computes no physics of its own.
"""

from rmp.output.outdir import atomic_output_dir, output_dir_lock
from rmp.output.summary import (
    SUMMARY_SCHEMA,
    build_summary,
    costmap_stats,
    improvement_pct,
    optimality_gap,
    summary_text,
    validate_summary,
    write_summary,
)
from rmp.output.tables import (
    COSTMAP_COLUMNS,
    PATH_COLUMNS,
    costmap_csv_text,
    path_csv_text,
    write_costmap_csv,
    write_path_csv,
)

__all__ = [
    "COSTMAP_COLUMNS",
    "PATH_COLUMNS",
    "SUMMARY_SCHEMA",
    "atomic_output_dir",
    "build_summary",
    "costmap_csv_text",
    "costmap_stats",
    "improvement_pct",
    "output_dir_lock",
    "optimality_gap",
    "path_csv_text",
    "summary_text",
    "validate_summary",
    "write_costmap_csv",
    "write_path_csv",
    "write_summary",
]
