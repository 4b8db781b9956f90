"""Slivers: selected edges shorter than the snap tolerance are merged into their neighbours.

The test part is the paper square (an 86 mm square, top face at z = 59 mm) as a prism whose
corner B is cut by a 0.005 mm chamfer: a CAD sliver edge B1-B2 on the top face.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
from conftest import JOBS, REPO, run_rmp

from rmp.errors import InputError
from rmp.job import load_job
from rmp.product import (
    EdgeRequest,
    SelectedEdge,
    Sliver,
    feature_edges,
    load_stl,
    merge_slivers,
    select_edges,
)

SLIVER_MM = 0.005
TOL_MM = 0.1
A, C, D = (np.array(p, float) for p in ([-43, -43, 59], [43, 43, 59], [-43, 43, 59]))
B = np.array([43.0, -43.0, 59.0])
B1 = B - [SLIVER_MM / np.sqrt(2), 0, 0]  # AB ends here
B2 = B + [0, SLIVER_MM / np.sqrt(2), 0]  # BC starts here
#: an STL stores float32 coordinates: 43 mm to about 4e-6 mm
F32_MM = 1e-5


def prism(polygon_xy: np.ndarray, height: float) -> trimesh.Trimesh:
    """A closed prism over a convex counter-clockwise polygon (n, 2), z from 0 to ``height``."""
    n = len(polygon_xy)
    v = np.vstack([np.c_[polygon_xy, np.zeros(n)], np.c_[polygon_xy, np.full(n, height)]])
    i = np.arange(1, n - 1)
    top = np.c_[np.full(n - 2, n), n + i, n + i + 1]
    bottom = np.c_[np.zeros(n - 2, int), i + 1, i]
    j, k = np.arange(n), (np.arange(n) + 1) % n
    sides = np.vstack([np.c_[j, k, n + k], np.c_[j, n + k, n + j]])
    return trimesh.Trimesh(v, np.vstack([top, bottom, sides]), process=False)


def sliver_square() -> trimesh.Trimesh:
    return prism(np.array([A[:2], B1[:2], B2[:2], C[:2], D[:2]]), 59.0)


@pytest.fixture(scope="module")
def edges(tmp_path_factory):
    stl = tmp_path_factory.mktemp("sliver") / "sliver.stl"
    sliver_square().export(stl)
    return feature_edges(load_stl(stl))


def _edge_id(edges, p, q) -> str:
    for e in edges:
        ends = np.array([e.start, e.end])
        if np.allclose(ends, [p, q], atol=F32_MM) or np.allclose(ends, [q, p], atol=F32_MM):
            return e.id
    raise AssertionError(f"no edge {p} - {q}")


def _by_id(edges, names_points):
    """Requests by edge id, reversed where the stored edge runs the other way."""
    by_id = {e.id: e for e in edges}
    out = []
    for n, p, q in names_points:
        eid = _edge_id(edges, p, q)
        rev = not np.allclose(by_id[eid].start, p, atol=F32_MM)
        out.append(EdgeRequest(n, edge_id=eid, reverse=rev, face="+z"))
    return out


def test_the_sliver_is_a_feature_edge_of_the_part(edges):
    top = [e for e in edges if e.start[2] == e.end[2] == np.float32(59)]
    lengths = sorted(e.length_mm for e in top)
    assert lengths[0] == pytest.approx(SLIVER_MM, abs=F32_MM) and len(lengths) == 5


def test_a_selected_sliver_collapses_to_its_midpoint(edges):
    warnings: list[str] = []
    reqs = _by_id(edges, [("AB", A, B1), ("BB", B1, B2), ("BC", B2, C), ("CD", C, D), ("DA", D, A)])
    sel = select_edges(edges, reqs, TOL_MM, "job.aml", warnings)
    mid = 0.5 * (B1 + B2)
    assert [s.label for s in sel] == ["AB", "BC", "CD", "DA"]
    np.testing.assert_allclose(sel[0].end, mid, atol=F32_MM)
    assert np.array_equal(sel[0].end, sel[1].start)
    # the path is continuous and each end moved by half the sliver
    for a, b in zip(sel[:-1], sel[1:], strict=True):
        assert np.array_equal(a.end, b.start)
    assert np.linalg.norm(sel[0].end - B1) == pytest.approx(SLIVER_MM / 2, abs=F32_MM)
    sliver_id = _edge_id(edges, B1, B2)
    assert len(warnings) == 1 and f"edge 'BB' ({sliver_id})" in warnings[0]
    assert "0.0050 mm long" in warnings[0] and "'AB' and 'BC' join at its midpoint" in warnings[0]


def test_an_unselected_sliver_joins_its_neighbours_at_its_midpoint(edges):
    reqs = _by_id(edges, [("AB", A, B1), ("BC", B2, C)])
    warnings: list[str] = []
    sel = select_edges(edges, reqs, TOL_MM, None, warnings)
    np.testing.assert_allclose(sel[0].end, 0.5 * (B1 + B2), atol=F32_MM)
    assert np.array_equal(sel[0].end, sel[1].start) and warnings == []


def test_a_sliver_at_the_start_is_dropped_whichever_way_it_runs(edges):
    for reverse in (False, True):
        reqs = [EdgeRequest("BB", edge_id=_edge_id(edges, B1, B2), reverse=reverse)]
        reqs += _by_id(edges, [("BC", B2, C)])
        warnings: list[str] = []
        sel = select_edges(edges, reqs, TOL_MM, None, warnings)
        assert [s.label for s in sel] == ["BC"]
        np.testing.assert_allclose([sel[0].start, sel[0].end], [B2, C], atol=F32_MM)
        assert "dropped from the start of the path" in warnings[0]


def test_a_sliver_that_cannot_be_merged_names_edge_length_and_remedy(edges):
    sliver = _edge_id(edges, B1, B2)
    far = _by_id(edges, [("CD", C, D)])
    with pytest.raises(InputError) as exc:
        select_edges(edges, [EdgeRequest("BB", edge_id=sliver), *far], TOL_MM, "job.aml")
    msg = exc.value.message
    assert msg.startswith(f"edge 'BB' ({sliver}) is 0.0050 mm long")
    assert "shorter than the snap tolerance 0.1 mm" in msg
    assert "'CD' does not meet it" in msg and "remove it from MachiningPath" in msg
    with pytest.raises(InputError, match="no longer edge to merge it into: check ModelUnit"):
        select_edges(edges, [EdgeRequest("BB", edge_id=sliver)], TOL_MM, "job.aml")


def test_a_smaller_snap_tolerance_keeps_the_sliver_as_an_edge(edges):
    reqs = _by_id(edges, [("AB", A, B1), ("BB", B1, B2), ("BC", B2, C)])
    sel = select_edges(edges, reqs, SLIVER_MM / 10)
    assert [s.label for s in sel] == ["AB", "BB", "BC"]


def _edge(label, p, q):
    return SelectedEdge(label, label, np.asarray(p, float), np.asarray(q, float), np.eye(3)[2])


def _sliver(label, p, q):
    return Sliver(label, label, np.asarray(p, float), np.asarray(q, float))


def test_a_run_of_slivers_collapses_to_its_centre_or_is_refused_when_too_long():
    x = np.eye(3)[0]
    run = [_sliver("s1", 10 * x, 10.03 * x), _sliver("s2", 10.03 * x, 10.06 * x)]
    warnings: list[str] = []
    out = merge_slivers(
        [_edge("a", 0 * x, 10 * x), *run, _edge("b", 10.06 * x, 20 * x)], TOL_MM, None, warnings
    )
    assert [e.label for e in out] == ["a", "b"]
    np.testing.assert_allclose(out[0].end, 10.03 * x)
    assert np.array_equal(out[0].end, out[1].start) and "their centre" in warnings[0]
    long_run = [_sliver(f"s{i}", (10 + 0.08 * i) * x, (10.08 + 0.08 * i) * x) for i in range(3)]
    with pytest.raises(InputError, match=r"'s0' \(s0\) to edge 's2' \(s2\) .* span 0\.240 mm"):
        merge_slivers([_edge("a", 0 * x, 10 * x), *long_run], TOL_MM)


# --------------------------------------------------------------------------------------------
# end to end: the paper square job on the part with the sliver


def _sliver_job(tmp_path: Path, select_sliver: bool) -> Path:
    shutil.copytree(JOBS / "paper_square", tmp_path / "job")
    shutil.copytree(REPO / "cells", tmp_path / "cells")
    job = tmp_path / "job" / "job.aml"
    sliver_square().export(tmp_path / "job" / "block.stl")
    text = job.read_text(encoding="utf-8")
    # a coarse plan: 20 path units per edge, 5 degree steps
    text = text.replace(
        '"l" AttributeDataType="xs:int"><Value>100<', '"l" AttributeDataType="xs:int"><Value>20<'
    )
    text = text.replace(
        '<Value>1</Value></Attribute>\n        <Attribute Name="MaxRotationRate"',
        '<Value>5</Value></Attribute>\n        <Attribute Name="MaxRotationRate"',
    )
    if select_sliver:
        sliver = _edge_id(feature_edges(load_stl(tmp_path / "job" / "block.stl")), B1, B2)
        element = (
            '<InternalElement ID="BB" Name="BB"><Attribute Name="Edge" '
            f'AttributeDataType="xs:string"><Value>{sliver}</Value></Attribute>'
            "</InternalElement>\n          "
        )
        text = text.replace('<InternalElement ID="BC"', element + '<InternalElement ID="BC"')
    job.write_text(text, encoding="utf-8")
    return job


@pytest.mark.parametrize("select_sliver", [False, True], ids=["unselected", "selected"])
def test_a_part_with_a_sliver_plans_and_verifies(tmp_path, select_sliver):
    job = _sliver_job(tmp_path, select_sliver)
    loaded = load_job(job)
    assert loaded.product.n_edges == 4 and loaded.settings["l"] == 20
    assert loaded.settings["dalpha_step_deg"] == 5
    assert any("merged" in w for w in loaded.warnings) == select_sliver
    out = tmp_path / "out"
    proc = run_rmp("plan", job, "--out", out, "--planner", "grid", "--no-plots", "--json")
    assert proc.returncode == 0, proc.stderr
    assert ("warning: edge 'BB'" in proc.stderr) == select_sliver
    summary = json.loads((out / "summary.json").read_text())
    src = out / f"{summary['program']}.src"
    check = run_rmp("verify", src, "--job", job)
    assert check.returncode == 0, check.stdout + check.stderr


def test_inspect_reports_the_merged_sliver(tmp_path):
    job = _sliver_job(tmp_path, True)
    proc = run_rmp("inspect", job, "--json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    merged = [w for w in doc["job"]["warnings"] if "merged" in w]
    assert len(merged) == 1 and f"warning: {merged[0]}" in proc.stderr.splitlines()
