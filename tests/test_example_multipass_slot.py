"""The shipped ``multipass_slot`` job against its design: a slot 8 mm wide, 6 mm deep through a
120 × 60 × 30 mm bar, three passes of 2 mm on the centre line, each entering on a 5° ramp.

The numbers below are the design's (jobs/multipass_slot/job.aml, process.xml, and the cell's
robot base), not read from rmp: the bar's frame is at (2300, 1500, 700) mm in the world and the
robot base at (500, 1500, 0) mm, both unrotated, so a point of the bar is at
(x + 1800, y, z + 700) in the robot base frame.
"""

from __future__ import annotations

import csv
import json
import math
import re

import numpy as np
import pytest
from conftest import JOBS, run_rmp

JOB = JOBS / "multipass_slot" / "job.aml"
BAR_IN_BASE = np.array([1800.0, 0.0, 700.0])
TOP_Z, STEP, PASSES, RAMP_DEG, X_ENDS = 30.0, 2.0, 3, 5.0, (-60.0, 60.0)
FEED_M_S = 0.03 * 4 * 2400 / 60000.0  # f_z · z · n
ENTERING_M_S = 100 / 60000.0


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("multipass_slot")
    res = run_rmp("plan", JOB, "--out", out, "--quiet", "--no-plots")
    assert res.returncode == 0, res.stderr
    return out


def _rows(out):
    with (out / "path.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    P = np.array([[float(r[c]) for c in ("x_mm", "y_mm", "z_mm")] for r in rows]) - BAR_IN_BASE
    return P, np.array([int(r["pass"]) for r in rows]), np.array([r["kind"] for r in rows])


@pytest.mark.ompl
def test_every_pass_mills_the_centre_line_at_its_depth(planned):
    P, passes, kinds = _rows(planned)
    assert sorted(set(passes.tolist())) == [1, 2, 3]
    for p in range(1, PASSES + 1):
        on = P[(passes == p) & (kinds == "path")]
        assert np.max(np.abs(on[:, 1])) <= 0.01  # the centre line y = 0
        assert np.max(np.abs(on[:, 2] - (TOP_Z - p * STEP))) <= 0.01
        # from one k step (1.2 mm) past the ramp's return to the end of the slot
        assert on[:, 0].min() <= X_ENDS[0] + 1.2 + 0.01 and on[:, 0].max() >= X_ENDS[1] - 0.01
        assert np.all((on[:, 0] >= X_ENDS[0] - 0.01) & (on[:, 0] <= X_ENDS[1] + 0.01))


@pytest.mark.ompl
def test_every_pass_ramps_in_at_the_set_angle_from_its_surface(planned):
    P, passes, kinds = _rows(planned)
    for p in range(1, PASSES + 1):
        top = P[(passes == p) & (kinds == "plunge")][0]
        bottom, back = P[(passes == p) & (kinds == "ramp")]
        assert top[2] == pytest.approx(TOP_Z - (p - 1) * STEP, abs=1e-4)  # the pass's surface
        assert bottom[2] == pytest.approx(TOP_Z - p * STEP, abs=1e-4)
        assert top[0] == pytest.approx(X_ENDS[0], abs=1e-4)
        angle = math.degrees(math.atan2(top[2] - bottom[2], bottom[0] - top[0]))
        assert angle == pytest.approx(RAMP_DEG, abs=1e-3)
        assert back == pytest.approx(np.array([X_ENDS[0], 0.0, TOP_Z - p * STEP]), abs=1e-4)


@pytest.mark.ompl
def test_summary_passes_and_program_feeds(planned):
    doc = json.loads((planned / "summary.json").read_text())
    got = [(p["pass"], p["depth_mm"], p["a_p_mm"]) for p in doc["passes"]]
    assert got == [(1, 2.0, 2.0), (2, 4.0, 2.0), (3, 6.0, 2.0)]
    assert doc["entry"]["lead_in"] == "ramp" and doc["entry"]["ramp_angle_deg"] == RAMP_DEG
    # the force of a pass is that of its own a_p = 2 mm: a third of one 6 mm cut's (F ∝ a_p)
    forces = [p["force_N"] for p in doc["passes"]]
    assert len(set(forces)) == 1
    # each pass has its own plan on its own cost map: the deflection figures differ
    assert len({p["mean_dev_mm"] for p in doc["passes"]}) == PASSES
    assert {p["costmap"] for p in doc["passes"]} <= set(doc["files"])
    src = (planned / "multipass_slot.src").read_text()
    speeds = {float(v) for v in re.findall(r"\$VEL\.CP=([0-9.]+)", src)}
    assert speeds == {round(FEED_M_S, 6), round(ENTERING_M_S, 6)}
    assert src.count("PTP XHOMERMP") == 2 and src.count(";FOLD APPROACH") == PASSES


@pytest.mark.ompl
def test_the_program_verifies(planned):
    res = run_rmp("verify", planned / "multipass_slot.src", "--job", JOB)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "passes" in res.stdout and "entries" in res.stdout
