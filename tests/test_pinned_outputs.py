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
        "hex_boss.dat": "8c114d324569cc0968e9f052170077311a319bc823c8da9204994c60efa3c913",
        "path.csv": "d02e669bf6e2c0cd6ed2405275565224da28f7704995175b202dd8a6f8e9917b",
        "costmap.csv": "fd258559681e887f51374a350312ace405dff3eacdf7310d133814b383d54cf4",
    },
    "inclined_pocket": {
        "inclined_pocket.src": "2b269d5e914a33cc71f0c546f61b7c715a0448276b085a08a2aa8b8a3f78b86c",
        "inclined_pocket.dat": "c49738b5665d109b50fd9930f15c4897c35eb1c6e37d31497732d9552a29a2f2",
        "path.csv": "d87a794601470a71aa0a86566f28ca982cc785f75120a68fb86c128b7943f3a7",
        "costmap.csv": "dbbbd834ee4265abf4e4996b5ae4eb8c06b6007c2e61c65359fb6fb09a7232e0",
    },
    "paper_square": {
        "paper_square.src": "a8ecc386f5fb67a17daf98da2d77912a6fb405657a962a7980b198befb072335",
        "paper_square.dat": "f2c0c5167bbd691617cdb402644ed8dcc3855321f59390cc8a6060b4f0592afe",
        "path.csv": "47d5d3db2653d3aec5a7d1eb59c2456f87c3aca6c3715635410088ebf4760828",
        "costmap.csv": "c0b6c9d2bae58374454c4b260b8263bdb456a11a78913898f845675381e42280",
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
