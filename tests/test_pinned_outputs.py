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
        "hex_boss.src": "01609689336983a57b8fbdc647a50353be4c9f09d30cf078612ae578062da244",
        "hex_boss.dat": "cb24b7a92d842538ab7d549f3e3be2264e180f76d2fb13c4400f79689a23e82f",
        "path.csv": "dd66e578cfa9c27f44dc24206184900ade63bf0e18d650ebe4c249c83eb57bc2",
        "costmap.csv": "4f631e50bb03495a1935e4eb869da8d847516a57410873968918046b4755916b",
    },
    "inclined_pocket": {
        "inclined_pocket.src": "e9d18c85d00a55c3fd78cd03ed5b331b7a6cbce6b354e42615be21780f928ef9",
        "inclined_pocket.dat": "e9d20d02b050e2c9ec37b015f180f0810dc9418d5ffbd165d9930ad7c37e12d3",
        "path.csv": "2762540541bb2d6b5c9178c44cfce4041540383d1445c04821c22224a582c1c4",
        "costmap.csv": "f6e020c5bb199a82efe4064e6f6bafc1488f29b910f077cd30567e091fa631ca",
    },
    "paper_square": {
        "paper_square.src": "9427cb2d8dcf127e3a93c15bc47dc55d317f44d4d6d5a0b95736680a3e94f069",
        "paper_square.dat": "1ebaf0daa8ce3011857b0d1fba968c0419eb74826900ae1cf2f47fb02c3b5b8d",
        "path.csv": "aa49dd28fe43790d711b245fb9dad7a0f621a81d6b33d71f7e03b94730ea098c",
        "costmap.csv": "59add06542b811bd9591e3b3815fee642e1f2da4dc8d7076a8a04beabd2c70bf",
    },
}


def test_every_shipped_job_is_pinned():
    assert sorted(PINS) == SHIPPED_JOBS


@pytest.mark.ompl
@pytest.mark.parametrize("job", sorted(PINS))
def test_outputs_match_their_pins(job, tmp_path):
    out = tmp_path / job
    res = run_rmp("plan", JOBS / job / "job.aml", "--out", out, "--quiet", "--no-plots")
    assert res.returncode == 0, res.stderr
    got = {name: hashlib.sha256((out / name).read_bytes()).hexdigest() for name in PINS[job]}
    assert got == PINS[job]
