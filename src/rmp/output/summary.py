"""``summary.json``: what a planning run did, in one machine-readable file.

:data:`SUMMARY_SCHEMA` is a JSON-Schema (draft 2020-12 subset) description of the file;
:func:`validate_summary` checks a document against it (types, required keys, enums, minimums),
:func:`build_summary` assembles one and :func:`write_summary` writes it with sorted keys and an
indent of 2, so identical runs give identical files (apart from the measured ``seconds``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

_NUM = {"type": "number"}
_NUM_OR_NULL = {"type": ["number", "null"]}
_NONNEG = {"type": "number", "minimum": 0}
_NONNEG_OR_NULL = {"type": ["number", "null"], "minimum": 0}

_STATS = {
    "type": "object",
    "required": ["mean_mm", "max_mm"],
    "properties": {"mean_mm": _NONNEG, "max_mm": _NONNEG},
}
_RESIDUAL = {
    "type": ["object", "null"],
    "required": ["mean_mm", "max_mm", "points"],
    "properties": {
        "mean_mm": _NONNEG,
        "max_mm": _NONNEG,
        "points": {"type": "integer", "minimum": 1},
    },
}

_END = {
    "type": "object",
    "required": ["rule", "deg", "eq15_deg", "reason"],
    "properties": {
        "rule": {
            "type": "string",
            "enum": ["Eq. 15", "reachable minimum"],
            "description": "Eq. 15: the valid minimum-cost δα of the row; reachable minimum: "
            "the valid minimum among the δα a feasible path joins to the other end, used when "
            "no feasible path joins Eq. 15's start and goal",
        },
        "deg": {**_NUM, "description": "the δα the plan starts or ends with"},
        "eq15_deg": {**_NUM, "description": "Eq. 15's choice"},
        "reason": {
            "type": ["string", "null"],
            "description": "why the end is not Eq. 15's; null: it is",
        },
    },
}

SUMMARY_SCHEMA: dict = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "rmp plan summary.json",
    "type": "object",
    "required": [
        "job",
        "program",
        "planner",
        "planner_requested",
        "planner_fallback",
        "objective",
        "seed",
        "rmp_version",
        "costmap",
        "plan",
        "baseline",
        "files",
        "improvement_pct",
        "warnings",
    ],  # fmt: skip
    "properties": {
        "job": {"type": "string", "description": "job name"},
        "program": {"type": "string", "description": "KRL module name (files <program>.src/.dat)"},
        "planner": {"type": "string", "description": "the planner that ran: trrt, grid or none"},
        "planner_requested": {
            "type": "string",
            "description": "the planner asked for: auto (T-RRT where OMPL is available), trrt, "
            "grid or none",
        },
        "planner_fallback": {
            "type": ["string", "null"],
            "description": "why auto ran the grid optimum instead of T-RRT; null: no fallback",
        },
        "objective": {"type": "string", "description": "plan objective (work, mean, max)"},
        "seed": {"type": ["integer", "null"], "description": "random seed of the planner"},
        "rmp_version": {"type": "string"},
        "costmap": {
            "type": "object",
            "required": ["n_k", "n_alpha", "states", "valid_fraction", "seconds"],
            "properties": {
                "n_k": {"type": "integer", "minimum": 1, "description": "k rows"},
                "n_alpha": {"type": "integer", "minimum": 1, "description": "δα columns"},
                "states": {"type": "integer", "minimum": 1, "description": "n_k · n_alpha"},
                "valid_fraction": {"type": "number", "minimum": 0, "maximum": 1},
                "seconds": {**_NONNEG, "description": "time to build the map"},
            },
        },
        "plan": {
            "type": "object",
            "required": [
                "seconds",
                "points",
                "mean_dev_mm",
                "max_dev_mm",
                "mechanical_work",
                "objective_value",
            ],  # fmt: skip
            "properties": {
                "seconds": {**_NONNEG, "description": "planning time"},
                "points": {"type": "integer", "minimum": 0, "description": "program points"},
                "mean_dev_mm": {**_NONNEG, "description": "mean TCP deviation along the path"},
                "max_dev_mm": {**_NONNEG, "description": "largest TCP deviation along the path"},
                "mechanical_work": {**_NUM, "description": "Eq. 12 of the planned path"},
                "objective_value": {**_NUM, "description": "value of the chosen objective"},
                "fallback": {
                    "type": ["string", "null"],
                    "description": "why the grid optimum replaced the chosen planner's path",
                },
                "start": {**_END, "description": "RMP_ini (absent for the δα = 0 baseline)"},
                "goal": {**_END, "description": "RMP_goal (absent for the δα = 0 baseline)"},
            },
        },
        "baseline": {
            "type": "object",
            "required": ["valid", "mean_dev_mm", "max_dev_mm", "mechanical_work"],
            "properties": {
                "valid": {"type": "boolean", "description": "the non-optimised path is feasible"},
                "mean_dev_mm": _NONNEG_OR_NULL,
                "max_dev_mm": _NONNEG_OR_NULL,
                "mechanical_work": _NUM_OR_NULL,
            },
        },
        "optimum": {
            "type": ["object", "null"],
            "required": ["objective_value", "gap"],
            "properties": {
                "objective_value": {**_NUM, "description": "grid optimum of the objective"},
                "gap": {
                    **_NUM_OR_NULL,
                    "description": "(plan − optimum) / |optimum|, a fraction",
                },
            },
        },
        "executable_baseline": {
            "type": ["object", "null"],
            "description": "one tool orientation kept constant in the workpiece frame, the "
            "executable one closest to δα = 0 at the start (docs/method.md); null: none is",
            "required": ["dalpha_start_deg", "mean_dev_mm", "max_dev_mm", "mechanical_work"],
            "properties": {
                "dalpha_start_deg": {**_NUM, "description": "its δα at the start"},
                "mean_dev_mm": _NONNEG,
                "max_dev_mm": _NONNEG,
                "mechanical_work": _NUM,
            },
        },
        "improvement_vs": {
            "type": "string",
            "enum": ["baseline", "executable_baseline"],
            "description": "what improvement_pct compares with: the executable baseline when "
            "the δα = 0 baseline is not executable and a constant orientation is",
        },
        "files": {
            "type": "array",
            "items": {"type": "string"},
            "description": "files written, relative to the output folder, sorted",
        },
        "improvement_pct": {
            **_NUM_OR_NULL,
            "description": "100 · (baseline mean_dev − plan mean_dev) / baseline mean_dev, "
            "the baseline named by improvement_vs",
        },
        "warnings": {"type": "array", "items": {"type": "string"}},
        "deviation": {
            "type": "object",
            "description": "TCP deviation over the program's cutting points, split by cause",
            "required": ["controller_compensation", "gravity", "process", "both", "remaining"],
            "properties": {
                "controller_compensation": {
                    "type": "string",
                    "enum": ["none", "gravity"],
                    "description": "what the controller compensates (cell DeflectionCompensation)",
                },
                "gravity": {**_STATS, "description": "weights of robot and tool alone"},
                "process": {**_STATS, "description": "process force alone"},
                "both": {**_STATS, "description": "weights and process force"},
                "remaining": {
                    **_STATS,
                    "description": "what the controller leaves (what the cost map counts)",
                },
            },
        },
        "compensation": {
            "type": ["object", "null"],
            "description": "offline deflection compensation (rmp plan --compensate)",
            "required": [
                "before",
                "after",
                "after_max_deg",
                "iterations",
                "residual_force_plus20_mm",
            ],
            "properties": {
                "before": {**_STATS, "description": "predicted deviation, uncompensated"},
                "after": {**_STATS, "description": "loaded TCP from the nominal path, compensated"},
                "after_max_deg": {**_NONNEG, "description": "largest orientation residual"},
                "iterations": {"type": "integer", "minimum": 0, "description": "Newton steps"},
                "residual_force_plus20_mm": {
                    "type": "object",
                    "description": "residual when the real force is 20 % above the model, on "
                    "the map states of the plan and of the baseline (null: none reachable)",
                    "required": ["plan", "baseline"],
                    "properties": {"plan": _RESIDUAL, "baseline": _RESIDUAL},
                },
            },
        },
    },
}

_TYPES = {
    "object": lambda v: isinstance(v, Mapping),
    "array": lambda v: isinstance(v, list | tuple),
    "string": lambda v: isinstance(v, str),
    "boolean": lambda v: isinstance(v, bool),
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "number": lambda v: isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v),
    "null": lambda v: v is None,
}


def _validate(value, schema: Mapping, where: str, errors: list[str]) -> None:
    types = schema.get("type")
    if types is not None:
        allowed = [types] if isinstance(types, str) else list(types)
        if not any(_TYPES[t](value) for t in allowed):
            errors.append(f"{where}: expected {' or '.join(allowed)}, got {value!r:.60}")
            return
    if value is None:
        return
    if isinstance(value, int | float) and not isinstance(value, bool):
        if "minimum" in schema and value < schema["minimum"]:
            errors.append(f"{where}: {value} is below the minimum {schema['minimum']}")
        if "maximum" in schema and value > schema["maximum"]:
            errors.append(f"{where}: {value} is above the maximum {schema['maximum']}")
    if "enum" in schema and value not in schema["enum"]:
        errors.append(f"{where}: {value!r} is not one of {schema['enum']}")
    if isinstance(value, Mapping):
        for key in schema.get("required", ()):
            if key not in value:
                errors.append(f"{where}: missing key {key!r}")
        for key, sub in schema.get("properties", {}).items():
            if key in value:
                _validate(value[key], sub, f"{where}.{key}", errors)
    if isinstance(value, list | tuple) and "items" in schema:
        for i, item in enumerate(value):
            _validate(item, schema["items"], f"{where}[{i}]", errors)


def validate_summary(summary, schema: Mapping = SUMMARY_SCHEMA) -> list[str]:
    """Problems of a summary document against :data:`SUMMARY_SCHEMA` (empty list: valid)."""
    errors: list[str] = []
    _validate(summary, schema, "summary", errors)
    return errors


def _plain(value):
    """JSON-ready copy: numpy scalars/arrays to Python, non-finite floats to None."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating | float):
        v = float(value)
        return round(v, 9) if math.isfinite(v) else None
    return value


def costmap_stats(costmap, seconds: float) -> dict:
    """The ``costmap`` entry of the summary from a CostMap and its build time."""
    valid = np.asarray(costmap.valid, bool)
    n_k, n_a = int(np.asarray(costmap.k).shape[0]), int(np.asarray(costmap.dalpha_deg).shape[0])
    return {
        "n_k": n_k,
        "n_alpha": n_a,
        "states": n_k * n_a,
        "valid_fraction": float(valid.mean()) if valid.size else 0.0,
        "seconds": float(seconds),
    }


def improvement_pct(plan_mean_dev_mm, baseline_mean_dev_mm) -> float | None:
    """100 · (baseline − plan) / baseline of the mean deviation; None without a baseline."""
    if baseline_mean_dev_mm is None or plan_mean_dev_mm is None:
        return None
    b = float(baseline_mean_dev_mm)
    if not (math.isfinite(b) and b > 0):
        return None
    return 100.0 * (b - float(plan_mean_dev_mm)) / b


def optimality_gap(plan_value, optimum_value) -> float | None:
    """(plan − optimum) / |optimum| (0 when both are 0); None when undefined."""
    if plan_value is None or optimum_value is None:
        return None
    p, o = float(plan_value), float(optimum_value)
    if not (math.isfinite(p) and math.isfinite(o)):
        return None
    if o == 0.0:
        return 0.0 if p == 0.0 else None
    return (p - o) / abs(o)


def build_summary(
    *,
    job: str,
    program: str,
    planner: str,
    objective: str,
    seed: int | None,
    rmp_version: str,
    costmap: Mapping,
    plan: Mapping,
    baseline: Mapping,
    files: Sequence[str],
    optimum_objective_value: float | None = None,
    warnings: Sequence[str] = (),
    extra: Mapping | None = None,
    planner_requested: str | None = None,
    planner_fallback: str | None = None,
    executable_baseline: Mapping | None = None,
) -> dict:
    """Assemble and validate a summary document.

    ``costmap`` is :func:`costmap_stats`; ``plan`` and ``baseline`` hold the keys the schema
    requires (extra keys are kept). ``improvement_pct`` and ``optimum.gap`` are computed here.
    ``extra`` adds further top-level keys. ``planner_requested`` defaults to ``planner``;
    ``planner_fallback`` says why ``auto`` did not run T-RRT (None: no fallback).
    ``executable_baseline`` (the constant-orientation
    baseline's ``dalpha_start_deg`` and deviations, None when there is none): when the δα = 0
    baseline is not ``valid``, ``improvement_pct`` compares with it (``improvement_vs``).

    Raises
    ------
    ValueError
        The document does not match :data:`SUMMARY_SCHEMA`.
    """
    plan = dict(plan)
    baseline = dict(baseline)
    versus = "baseline"
    reference = baseline
    if executable_baseline is not None and baseline.get("valid") is False:
        versus, reference = "executable_baseline", executable_baseline
    doc = {
        "job": job,
        "program": program,
        "planner": planner,
        "planner_requested": planner if planner_requested is None else planner_requested,
        "planner_fallback": planner_fallback,
        "objective": objective,
        "seed": None if seed is None else int(seed),
        "rmp_version": rmp_version,
        "costmap": dict(costmap),
        "plan": plan,
        "baseline": baseline,
        "files": sorted(str(f) for f in files),
        "improvement_pct": improvement_pct(plan.get("mean_dev_mm"), reference.get("mean_dev_mm")),
        "improvement_vs": versus,
        "executable_baseline": None if executable_baseline is None else dict(executable_baseline),
        "warnings": [str(w) for w in warnings],
    }
    if optimum_objective_value is not None:
        doc["optimum"] = {
            "objective_value": float(optimum_objective_value),
            "gap": optimality_gap(plan.get("objective_value"), optimum_objective_value),
        }
    if extra:
        doc.update(extra)
    doc = _plain(doc)
    errors = validate_summary(doc)
    if errors:
        raise ValueError("invalid summary: " + "; ".join(errors))
    return doc


def summary_text(summary: Mapping) -> str:
    """JSON text with sorted keys, indent 2, ``\\n`` line ends and a final newline."""
    return json.dumps(_plain(summary), sort_keys=True, indent=2, allow_nan=False) + "\n"


def write_summary(path, summary: Mapping) -> Path:
    """Write :func:`summary_text` to ``path``; returns the path."""
    path = Path(path)
    path.write_bytes(summary_text(summary).encode("utf-8"))
    return path
