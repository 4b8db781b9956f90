"""Outputs of ``rmp plan`` and ``rmp verify``: KRL program, CSVs, summary.json, plots, checks."""

from rmp.output.job_outputs import robot_program, write_job_outputs
from rmp.output.krl import DEFAULT_MAX_LINES, krl_file_patterns, render_krl, write_krl
from rmp.output.krl_read import KrlMotion, KrlProgram, read_krl, section_kind
from rmp.output.outdir import atomic_output_dir, output_dir_lock
from rmp.output.program import KINDS, RobotProgram, is_krl_name, make_program_name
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
from rmp.output.verify import Check, VerifyReport, verify_program

__all__ = [
    "COSTMAP_COLUMNS",
    "DEFAULT_MAX_LINES",
    "KINDS",
    "PATH_COLUMNS",
    "SUMMARY_SCHEMA",
    "Check",
    "KrlMotion",
    "KrlProgram",
    "RobotProgram",
    "VerifyReport",
    "atomic_output_dir",
    "build_summary",
    "costmap_csv_text",
    "costmap_stats",
    "improvement_pct",
    "is_krl_name",
    "krl_file_patterns",
    "make_program_name",
    "output_dir_lock",
    "optimality_gap",
    "path_csv_text",
    "read_krl",
    "render_krl",
    "robot_program",
    "section_kind",
    "summary_text",
    "validate_summary",
    "verify_program",
    "write_costmap_csv",
    "write_job_outputs",
    "write_krl",
    "write_path_csv",
    "write_summary",
]
