"""Output files of ``rmp plan`` besides the KRL program: the cost map and path CSVs,
``summary.json``, the plots, and the all-or-nothing output folder.

A leaf: it writes what it is given (the cost map, the program's points and the loads along
them) and computes no physics of its own.

The names below are imported from their modules when first used, so that importing one module
of the package (:mod:`rmp.output.plot_worker`, which a run starts before anything else) does
not import the others.
"""

from __future__ import annotations

import importlib

#: Public name → the module of rmp.output defining it.
_EXPORTS = {
    "atomic_output_dir": "outdir",
    "output_dir_lock": "outdir",
    "SUMMARY_SCHEMA": "summary",
    "build_summary": "summary",
    "costmap_stats": "summary",
    "improvement_pct": "summary",
    "optimality_gap": "summary",
    "summary_text": "summary",
    "validate_summary": "summary",
    "write_summary": "summary",
    "COSTMAP_COLUMNS": "tables",
    "PATH_COLUMNS": "tables",
    "costmap_csv_text": "tables",
    "path_csv_text": "tables",
    "write_costmap_csv": "tables",
    "write_path_csv": "tables",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'rmp.output' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"rmp.output.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
