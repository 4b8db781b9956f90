"""Output files: atomic output folder, costmap.csv / path.csv, summary.json, PNG plots."""

from __future__ import annotations

import csv
import io
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import DOCS

from rmp.errors import EXIT_ENVIRONMENT, EnvironmentFault, InputError
from rmp.output import (
    SUMMARY_SCHEMA,
    atomic_output_dir,
    build_summary,
    costmap_csv_text,
    costmap_stats,
    optimality_gap,
    path_csv_text,
    summary_text,
    validate_summary,
    write_costmap_csv,
    write_summary,
)
from rmp.rmpspace import CostMap


def synthetic_costmap(n_edges=4, l_units=100, dk=10.0, da=10.0):
    """A cost map with a known analytic cost, an invalid band and 4 edges."""
    k = np.arange(0, n_edges * l_units + 1e-9, dk)
    a = np.arange(-180.0, 180.0 + 1e-9, da)
    K, A = np.meshgrid(k, a, indexing="ij")
    cost = 0.3 + 0.2 * np.sin(np.radians(A) + K / 80.0) ** 2
    valid = ~((A > 60) & (A < 120) & (K > 150) & (K < 260))
    dx = np.stack([cost * np.cos(K), cost * np.sin(K), -0.0 * cost], axis=-1)
    dx[0, 0] = [-1e-9, 2e-9, -0.0]  # rounds to -0.000000 without normalisation
    edge = np.clip(np.ceil(k / l_units).astype(int) - 1, 0, n_edges - 1)
    junction = np.flatnonzero(edge[:-1] != edge[1:])
    return CostMap(
        k=k,
        dalpha_deg=a,
        cost_mm=np.where(valid, cost, np.nan),
        valid=valid,
        dx_mm=dx,
        edge=edge,
        mm_per_k=np.full(k.size, 0.86),
        junction_rows=junction,
        corner_shift_deg=np.full(junction.size, 90.0),
        corner_alpha_deg=a,
        corner_cost_mm=np.zeros((junction.size, a.size)),
        corner_valid=np.ones((junction.size, a.size), bool),
    )


# ---------------------------------------------------------------------------------------------
# atomic output folder


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _leftovers(parent: Path, name: str) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(f".{name}."))


def test_atomic_dir_creates_folder_on_success(tmp_path):
    out = tmp_path / "job"
    with atomic_output_dir(out) as tmp:
        assert tmp.parent == tmp_path and not out.exists()
        (tmp / "a.src").write_text("x")
    assert _snapshot(out) == {"a.src": b"x"}
    assert _leftovers(tmp_path, "job") == []
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o777 & ~umask  # not mkdtemp's 0700


@pytest.mark.parametrize("exc", [RuntimeError("boom"), KeyboardInterrupt()])
def test_atomic_dir_failure_leaves_folder_unchanged(tmp_path, exc):
    out = tmp_path / "job"
    out.mkdir()
    (out / "prog.src").write_text("old program")
    (out / "notes.txt").write_text("user file")
    before = _snapshot(out)
    with pytest.raises(type(exc)):
        with atomic_output_dir(out, replace_patterns=["prog*.src"]) as tmp:
            (tmp / "prog.src").write_text("new program")
            (tmp / "half.csv").write_text("k,")
            raise exc
    assert _snapshot(out) == before
    assert _leftovers(tmp_path, "job") == []


def test_atomic_dir_failure_on_new_folder_leaves_nothing(tmp_path):
    with pytest.raises(ValueError):
        with atomic_output_dir(tmp_path / "new") as tmp:
            (tmp / "x").write_text("x")
            raise ValueError("midway")
    assert list(tmp_path.iterdir()) == []


def test_atomic_dir_replaces_outputs_and_removes_stale_parts(tmp_path):
    out = tmp_path / "job"
    out.mkdir()
    for name in ("prog.src", "prog_P01.src", "prog_P02.src", "summary.json", "notes.txt"):
        (out / name).write_text("old " + name)
    with atomic_output_dir(out, replace_patterns=["prog.src", "prog_P[0-9][0-9].src"]) as tmp:
        (tmp / "prog.src").write_text("new")
        (tmp / "prog_P01.src").write_text("new part")
        (tmp / "summary.json").write_text("{}")
    assert _snapshot(out) == {
        "notes.txt": b"old notes.txt",  # not ours: kept
        "prog.src": b"new",
        "prog_P01.src": b"new part",
        "summary.json": b"{}",
    }  # prog_P02.src of the earlier, longer program is gone
    assert _leftovers(tmp_path, "job") == []


def test_atomic_dir_file_held_open_is_an_environment_error_and_leaves_folder_unchanged(
    tmp_path, monkeypatch
):
    """Windows refuses to replace a file another program holds open (a sharing violation)."""
    import rmp.output.outdir as outdir

    out = tmp_path / "job"
    out.mkdir()
    for name in ("a.src", "b.csv", "c.json"):
        (out / name).write_text("old " + name)
    before = _snapshot(out)
    real_replace = os.replace

    def replace(src, dst):  # the open file cannot be moved away
        if Path(src) == out / "b.csv":
            raise PermissionError(13, "The process cannot access the file")
        real_replace(src, dst)

    monkeypatch.setattr(outdir.os, "replace", replace)
    with pytest.raises(EnvironmentFault) as err:
        with atomic_output_dir(out) as tmp:
            for name in ("a.src", "b.csv", "c.json"):
                (tmp / name).write_text("new " + name)
    assert err.value.exit_code == EXIT_ENVIRONMENT and err.value.path == str(out / "b.csv")
    assert "while replacing it" in err.value.message and "open" in err.value.message
    assert _snapshot(out) == before
    assert _leftovers(tmp_path, "job") == []


def test_atomic_dir_rejects_a_file(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(InputError, match="not a folder"):
        with atomic_output_dir(tmp_path / "f"):
            pass


# ---------------------------------------------------------------------------------------------
# CSVs


def test_costmap_csv_columns_rows_and_values(tmp_path):
    cm = synthetic_costmap()
    path = write_costmap_csv(tmp_path / "costmap.csv", cm)
    raw = path.read_bytes()
    assert b"\r" not in raw and raw.endswith(b"\n")
    rows = list(csv.reader(io.StringIO(raw.decode())))
    assert rows[0] == ["k", "dalpha_deg", "cost_mm", "valid", "dx_mm", "dy_mm", "dz_mm"]
    body = rows[1:]
    assert len(body) == cm.n_k * cm.n_alpha
    table = np.array([[float(v) for v in r] for r in body])
    np.testing.assert_allclose(table[:, 0], np.repeat(cm.k, cm.n_alpha))
    np.testing.assert_allclose(table[:, 1], np.tile(cm.dalpha_deg, cm.n_k))
    np.testing.assert_allclose(table[:, 2], cm.cost_mm.ravel(), atol=5e-7)  # NaN == NaN
    assert set(r[3] for r in body) == {"0", "1"}
    np.testing.assert_array_equal(table[:, 3].astype(bool), cm.valid.ravel())
    np.testing.assert_allclose(table[:, 4:], cm.dx_mm.reshape(-1, 3), atol=5e-7)
    assert not re.search(r"(^|,)-0\.0+(,|$)", raw.decode(), re.M)
    assert body[0][4:7] == ["0.000000", "0.000000", "0.000000"]
    assert costmap_csv_text(cm) == raw.decode()  # deterministic


def test_path_csv_columns_and_units():
    n = 5
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = np.diag([1.0, -1.0, -1.0])  # A 0, B 0, C 180
    T[:, :3, 3] = np.column_stack([np.linspace(1500, 1586, n), np.zeros(n), np.full(n, 900.0)])
    q = np.radians(np.tile([10.0, -80.0, 100.0, -5.0, 60.0, 200.0], (n, 1)))
    tau = np.tile([1.0e6, -2.5e5, 12345.6, 0.0, 1.0, -1.0e3], (n, 1))  # N·mm
    dq = np.radians(np.tile([1e-3, -2e-3, 0.0, 0.0, 0.0, 5e-4], (n, 1)))
    dx = np.tile([0.03, -0.04, 0.12], (n, 1))
    text = path_csv_text(
        k=np.arange(n) * 25.0, dalpha_deg=np.linspace(-10, 10, n), T_base_tcp=T, q=q,
        status=np.full(n, 2), turn=np.full(n, 10), tau_Nmm=tau, dq_rad=dq, dx_mm=dx,
    )  # fmt: skip
    rows = list(csv.reader(io.StringIO(text)))
    expected = (
        "k,dalpha_deg,x_mm,y_mm,z_mm,a_deg,b_deg,c_deg,a1_deg,a2_deg,a3_deg,a4_deg,a5_deg,a6_deg,"
        "s,t,tau1_Nm,tau2_Nm,tau3_Nm,tau4_Nm,tau5_Nm,tau6_Nm,dq1_deg,dq2_deg,dq3_deg,dq4_deg,"
        "dq5_deg,dq6_deg,dev_mm,dev_x_mm,dev_y_mm,dev_z_mm,dev_gravity_mm,dev_process_mm,"
        "dev_both_mm,x_cmd_mm,y_cmd_mm,z_cmd_mm,a_cmd_deg,b_cmd_deg,c_cmd_deg,residual_mm"
    )
    assert ",".join(rows[0]) == expected
    assert len(rows) == n + 1
    r = dict(zip(rows[0], rows[3], strict=True))
    assert (r["k"], r["dalpha_deg"], r["x_mm"]) == ("50.0000", "0.00000", "1543.0000")
    assert abs(float(r["c_deg"])) == 180.0 and float(r["a_deg"]) == 0 and float(r["b_deg"]) == 0
    assert (r["a1_deg"], r["a6_deg"], r["s"], r["t"]) == ("10.00000", "200.00000", "2", "10")
    assert (r["tau1_Nm"], r["tau2_Nm"], r["tau3_Nm"], r["tau6_Nm"]) == (
        "1000.0000", "-250.0000", "12.3456", "-1.0000",
    )  # fmt: skip
    assert float(r["dq2_deg"]) == pytest.approx(-2e-3) and float(r["dq6_deg"]) == 5e-4
    assert float(r["dev_mm"]) == pytest.approx(0.13, abs=1e-6)
    assert r["dev_z_mm"] == "0.120000"
    # without compensation the programmed pose is the nominal one and the residual the deviation
    assert (r["x_cmd_mm"], r["c_cmd_deg"], r["residual_mm"]) == (r["x_mm"], r["c_deg"], r["dev_mm"])
    assert r["dev_gravity_mm"] == "nan"  # no split given
    assert text.endswith("\n") and "\r" not in text


# ---------------------------------------------------------------------------------------------
# summary.json


def _summary(**over):
    cm = synthetic_costmap()
    args = dict(
        job="paper_square", program="paper_square", planner="trrt", objective="work", seed=1,
        rmp_version="0.1.0", costmap=costmap_stats(cm, 0.123456),
        plan={"seconds": 0.5, "points": 412, "mean_dev_mm": 0.30, "max_dev_mm": 0.41,
              "mechanical_work": 1.25, "objective_value": 1.25},
        baseline={"valid": True, "mean_dev_mm": 0.40, "max_dev_mm": 0.52,
                  "mechanical_work": np.float64(2.0)},
        files=["paper_square.src", "costmap.csv", "paper_square.dat"],
        optimum_objective_value=1.0, warnings=["a warning"],
    )  # fmt: skip
    args.update(over)
    return build_summary(**args)


def test_summary_keys_values_and_validation():
    s = _summary()
    assert validate_summary(s) == []
    for key in ("job", "program", "planner", "objective", "seed", "rmp_version", "costmap",
                "plan", "baseline", "optimum", "files", "improvement_pct", "warnings"):  # fmt: skip
        assert key in s
    cm = synthetic_costmap()
    assert s["costmap"]["states"] == cm.n_k * cm.n_alpha == s["costmap"]["n_k"] * 37
    assert s["costmap"]["valid_fraction"] == pytest.approx(cm.valid.mean())
    assert s["improvement_pct"] == pytest.approx(25.0)  # (0.40 - 0.30) / 0.40
    assert s["optimum"] == {"objective_value": 1.0, "gap": pytest.approx(0.25)}
    assert s["files"] == sorted(s["files"])
    assert isinstance(s["baseline"]["mechanical_work"], float)


def test_improvement_is_against_the_executable_baseline_when_the_baseline_cannot_run():
    executable = {"dalpha_start_deg": -66.0, "mean_dev_mm": 0.60, "max_dev_mm": 0.7,
                  "mechanical_work": 1.5}  # fmt: skip
    s = _summary(executable_baseline=executable)  # the δα = 0 baseline is valid: it is used
    assert s["improvement_vs"] == "baseline" and s["improvement_pct"] == pytest.approx(25.0)
    invalid = {"valid": False, "mean_dev_mm": 0.40, "max_dev_mm": 0.52, "mechanical_work": 2.0}
    s = _summary(baseline=invalid, executable_baseline=executable)
    assert s["improvement_vs"] == "executable_baseline"
    assert s["improvement_pct"] == pytest.approx(50.0)  # (0.60 - 0.30) / 0.60
    assert s["executable_baseline"] == executable and validate_summary(s) == []
    s = _summary(baseline=invalid)  # no constant orientation is executable either
    assert s["improvement_vs"] == "baseline" and s["executable_baseline"] is None


def test_summary_without_baseline_or_optimum():
    s = _summary(
        baseline={"valid": False, "mean_dev_mm": None, "max_dev_mm": None,
                  "mechanical_work": float("nan")},
        optimum_objective_value=None,
    )  # fmt: skip
    assert s["improvement_pct"] is None and "optimum" not in s
    assert s["baseline"]["mechanical_work"] is None
    assert validate_summary(s) == []
    assert optimality_gap(0.0, 0.0) == 0.0 and optimality_gap(1.0, 0.0) is None


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda s: s.pop("plan"), "missing key 'plan'"),
        (lambda s: s["costmap"].update(n_k="41"), "summary.costmap.n_k: expected integer"),
        (lambda s: s["plan"].update(max_dev_mm=-1.0), "below the minimum"),
        (lambda s: s["costmap"].update(valid_fraction=1.5), "above the maximum"),
        (lambda s: s.update(seed=True), "summary.seed: expected integer or null"),
        (lambda s: s.update(files=["a", 3]), "summary.files[1]: expected string"),
        (lambda s: s["plan"].update(seconds=float("inf")), "summary.plan.seconds"),
    ],
)
def test_summary_validator_finds_problems(mutate, message):
    s = json.loads(summary_text(_summary()))
    mutate(s)
    errors = validate_summary(s)
    assert any(message in e for e in errors), errors


def test_build_summary_rejects_an_invalid_document():
    with pytest.raises(ValueError, match="plan"):
        _summary(plan={"seconds": 1.0})


def test_summary_file_is_sorted_indented_and_reproducible(tmp_path):
    a = write_summary(tmp_path / "a.json", _summary()).read_bytes()
    b = write_summary(tmp_path / "b.json", _summary()).read_bytes()
    assert a == b and a.endswith(b"}\n")
    doc = json.loads(a)
    assert list(doc) == sorted(doc) and a.decode().startswith('{\n  "baseline": {')
    assert validate_summary(doc) == []


def test_docs_schema_matches_the_code():
    text = (DOCS / "outputs.md").read_text()
    block = re.search(r"<!-- summary-schema -->\s*```json\n(.*?)```", text, re.S)
    assert block, "docs/outputs.md lacks the summary schema block"
    assert json.loads(block.group(1)) == SUMMARY_SCHEMA


# ---------------------------------------------------------------------------------------------
# plots


def test_plots_are_written_without_a_screen(tmp_path):
    import matplotlib
    import matplotlib.image as mpimg

    from rmp.output.plots import plot_costmap, plot_deviation

    assert matplotlib.get_backend().lower() == "agg"
    cm = synthetic_costmap()
    plan_a = 20 * np.sin(cm.k / 50.0)
    base_a = np.zeros(cm.n_k)
    p1 = plot_costmap(tmp_path / "costmap.png", cm, cm.k, plan_a, cm.k, base_a,
                      edge_labels=["AB", "BC", "CD", "DA"], title="paper_square")  # fmt: skip
    dx = np.column_stack([0.1 * np.sin(cm.k / 30), 0.05 * np.cos(cm.k / 40), 0.02 + 0 * cm.k])
    p2 = plot_deviation(tmp_path / "deviation.png", cm.k, dx, cm.k, 1.5 * dx, costmap=cm,
                        edge_labels=["AB", "BC", "CD", "DA"])  # fmt: skip
    for p in (p1, p2):
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and b"matplotlib" not in data.lower()
        img = mpimg.imread(p)
        assert img.shape[0] > 500 and img.shape[1] > 1000
