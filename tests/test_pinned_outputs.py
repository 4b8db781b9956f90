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
        "hex_boss.dat": "988a73b0cd857343f2e2ec1989d2c09a2652920b1911930cc1c9113249aa2903",
        "path.csv": "d02e669bf6e2c0cd6ed2405275565224da28f7704995175b202dd8a6f8e9917b",
        "costmap.csv": "fd258559681e887f51374a350312ace405dff3eacdf7310d133814b383d54cf4",
    },
    "inclined_pocket": {
        "inclined_pocket.src": "bb003548b2f4735f5e5eefded646ee0ed20ad0b02d49f1a4fc4ff661040e7b85",
        "inclined_pocket.dat": "0ff13fbea58ee249fc4f5b7105de2febfe4ee78b03100dc4e9d86833543d89a8",
        "path.csv": "d87a794601470a71aa0a86566f28ca982cc785f75120a68fb86c128b7943f3a7",
        "costmap.csv": "dbbbd834ee4265abf4e4996b5ae4eb8c06b6007c2e61c65359fb6fb09a7232e0",
    },
    "paper_square": {
        "paper_square.src": "7f1cef22ef07dfc83a57444c108adfb2b810be56f6979fbd51383992b06f9e3a",
        "paper_square.dat": "d32292a9779b991623fb8a94b413327d2799fef8e95f8e44db2b3655be50602e",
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
