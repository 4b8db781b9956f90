"""The path's RMP states, taken as whole stretches of map rows between the rows with inserted
points, are the arrays of the row-by-row construction (``tests/oracles/rmp_states.py``), bit
for bit: on shipped jobs with corners, arcs and smooth chains, and on synthetic maps with knots
on, near and between the rows."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from conftest import JOBS
from oracles.rmp_states import rmp_states_row_by_row

from rmp import planning
from rmp.job import load_job
from rmp.motion import rmp_states
from rmp.rmpspace import GridSpec, RmpSpace, build_costmap


def _same(a, b) -> None:
    for name in ("k", "dalpha_deg", "arc_deg", "kind", "edge"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert np.ascontiguousarray(x).tobytes() == np.ascontiguousarray(y).tobytes(), name


@pytest.mark.parametrize("name", ["paper_square", "hex_boss", "tessellated_arcs"])
def test_states_of_shipped_jobs_are_the_row_by_row_states(name):
    job = load_job(JOBS / name / "job.aml")
    space = RmpSpace.from_job(job)
    cm = build_costmap(job, space, GridSpec(dk=5.0, dalpha_step_deg=5.0))
    path = planning.plan(cm, planner="grid", objective="work", rate_deg_per_mm=2.0)
    for r in (0.0, 4.0):  # no lateral offset, and hex_boss's 4 mm
        got = rmp_states(cm, path, r, knot_k=space.product.knot_k)
        _same(got, rmp_states_row_by_row(cm, path, r, knot_k=space.product.knot_k))
    assert len(got.k) > cm.n_k  # corner (and knot) points inserted


def _synthetic(n_k: int, junctions, seed: int):
    rng = np.random.default_rng(seed)
    k = np.arange(n_k) * 2.5
    edge = np.zeros(n_k, np.int64)
    for j in junctions:
        edge[j + 1 :] += 1
    costmap = SimpleNamespace(
        n_k=n_k, k=k, edge=edge, corner_shift_deg=rng.uniform(-120.0, 120.0, len(junctions))
    )
    corners = [
        SimpleNamespace(
            row=j,
            from_deg=float(rng.uniform(-180, 180)),
            swept_deg=float(rng.uniform(-200, 200)),
            exit_deg=float(rng.uniform(-180, 180)),
        )
        for j in junctions
    ]
    planned = SimpleNamespace(dalpha_deg=rng.uniform(-180.0, 180.0, n_k), corners=corners)
    return costmap, planned, k


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_states_of_synthetic_maps_are_the_row_by_row_states(seed):
    costmap, planned, k = _synthetic(40, [0, 7, 8, 20, 38], seed)
    rng = np.random.default_rng(seed + 10)
    knots = np.concatenate(
        [
            k[[0, 3, 7, 39]],  # on rows
            k[[5, 8, 30]] + 1e-12,  # a hair off a row: that row
            rng.uniform(0.0, k[-1], 25),  # between rows, some after a corner
            k[[7, 20]] + 1.25,  # right after a junction row
        ]
    )
    for radius in (0.0, 3.0):
        for knot_k in (None, knots, knots[:0]):
            got = rmp_states(costmap, planned, radius, knot_k=knot_k)
            _same(got, rmp_states_row_by_row(costmap, planned, radius, knot_k=knot_k))


def test_states_of_a_map_of_one_row():
    costmap, planned, _ = _synthetic(1, [], 5)
    _same(rmp_states(costmap, planned), rmp_states_row_by_row(costmap, planned))
