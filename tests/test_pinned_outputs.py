"""The shipped jobs' programs and tables, pinned by SHA-256.

A refactoring must not change a byte of what rmp writes. An issue that changes the physics or the
program on purpose updates these pins in the same commit and says why; nothing else may.
Each job is planned in a fresh process with the default planner and seed (OMPL's generator is
process-global).
"""

from __future__ import annotations

import hashlib

import pytest
from conftest import JOBS, SHIPPED_JOBS, run_rmp

#: job -> file -> SHA-256 of the bytes ``rmp plan jobs/<job>/job.aml --no-plots`` writes.
PINS = {
    "hex_boss": {
        "hex_boss.src": "d6e9549cad8013624e255ccf8cf37bc90eadde0bb6c56017b45b274921c5b401",
        "hex_boss.dat": "574e0c0e9842ec631a2f3292afcbb610927b359c7bf90e0c55f77e24598df1dd",
        "path.csv": "df48dbeb458d7e855a486585e8f30926cbfc6eb05c48e440260ae1901acf71db",
        "costmap.csv": "4f631e50bb03495a1935e4eb869da8d847516a57410873968918046b4755916b",
    },
    "inclined_pocket": {
        "inclined_pocket.src": "fb756f8d2cbd19572e27274171b63586ce1e14db8112af49af3c62736bd9ed77",
        "inclined_pocket.dat": "1cf5bee581b8eeeb7ea0d5d7349fbe81320abe477aae57414274efd9ffff9e9c",
        "path.csv": "163090eb373403a42433c24c268337f3c12fa54687c60bbc2f13fd52238bab6d",
        "costmap.csv": "f6e020c5bb199a82efe4064e6f6bafc1488f29b910f077cd30567e091fa631ca",
    },
    "paper_square": {
        "paper_square.src": "8153d36f36aca176261ab357b6e44d805e25309b731c781bb61fad115aeee46e",
        "paper_square.dat": "a6b707fa8e96fabfaaa17db91c802f027a33d6696435a2bf3aba15106a5e123a",
        "path.csv": "aa49dd28fe43790d711b245fb9dad7a0f621a81d6b33d71f7e03b94730ea098c",
        "costmap.csv": "59add06542b811bd9591e3b3815fee642e1f2da4dc8d7076a8a04beabd2c70bf",
    },
}


def test_every_shipped_job_is_pinned():
    assert sorted(PINS) == SHIPPED_JOBS


@pytest.mark.parametrize("job", sorted(PINS))
def test_outputs_match_their_pins(job, tmp_path):
    out = tmp_path / job
    res = run_rmp("plan", JOBS / job / "job.aml", "--out", out, "--quiet", "--no-plots")
    assert res.returncode == 0, res.stderr
    got = {name: hashlib.sha256((out / name).read_bytes()).hexdigest() for name in PINS[job]}
    assert got == PINS[job]
