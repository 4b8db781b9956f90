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
    "clamped_plate": {
        "clamped_plate.src": "3753c276a3c08cc4b9184002e4b7cf468b14c129651796dbbecec1991169bf06",
        "clamped_plate.dat": "9a868961c919ed0dac47afa06cfd4758b48f2ea1e370cbc45b5ba7ab6af01077",
        "path.csv": "4dd4fc67ab53aa2f53cad7345339517218a86c6e07262be53ee58b88b52b33d7",
        "costmap.csv": "7a1c1092619013569fbde3460fc50a0555f368b3f13d48587d56b7d871db5ae9",
    },
    "hex_boss": {
        "hex_boss.src": "ad220ead4bf3fb590a94eb484ac0781dee9e3af6b399a31d1dcf96b89156fed4",
        "hex_boss.dat": "120797cba6876385985b0638981f6f5f6d29c93ed03fb800a422a31c2c996711",
        "path.csv": "c1e9250cae2077ed62b019e7236e8c2b00fcdd9a21a1a4761cb406588e1339d4",
        "costmap.csv": "aaa829db1cdfc953c1ace9f8e260a6c65a456cff846f28726afab688f09aa722",
    },
    "inclined_pocket": {
        "inclined_pocket.src": "e9d18c85d00a55c3fd78cd03ed5b331b7a6cbce6b354e42615be21780f928ef9",
        "inclined_pocket.dat": "b0fab57c957aef1c4500f480a72167ac6ed3dfbd4c22de623ab7aa9de5086d6c",
        "path.csv": "fc696805a626d277d26c86152c67ac0355bfd93bc7155f5ec970b47cd78b1353",
        "costmap.csv": "dbbbd834ee4265abf4e4996b5ae4eb8c06b6007c2e61c65359fb6fb09a7232e0",
    },
    "multipass_slot": {
        "multipass_slot.src": "5be31526fc298157e945853b47604c468a4c703bfd08c8da1958488d5cb1916f",
        "multipass_slot.dat": "2038b74366384a5e8ad95ff3824d9c3e9a8402471b30de2a78e6725215f29b47",
        "path.csv": "9dcd4e83daf01db2bbd451a2f4f1c5695d97868e9ca2f8f46c4f70e2c63d7991",
        "costmap.csv": "232172a97db30bba8cba11b1d06a74dcac4a02654cdc833f382ebaa78ee59941",
        "costmap_pass2.csv": "4fb9489f3bb230751a5d87084bf84748825de4563cab8b237f6e616d74d3f889",
        "costmap_pass3.csv": "d2f9385151c6cb3e5626861863931b6f430c77172f53987fb5b151ffb66169ea",
    },
    "pocket_wall": {
        "pocket_wall.src": "963ebd28d3b630c94cece5d30df3d250c49c70469b1b78923b43a68dc5c6e492",
        "pocket_wall.dat": "9fc29c1a408b3c99d91976ca1c3b6778a7ea8630f7bc0c990fc2c9e6010fa62d",
        "path.csv": "f36dbe6991c510698c1330edc29df215f1c8c96cbaaa2f72b4b4acabbca4b29a",
        "costmap.csv": "ce031267a19e26c676dca456989b287213eda0bac3b020bf24642a6e6b1738fd",
    },
    "tessellated_arcs": {
        "tessellated_arcs.src": "fefb74c2495b2319e9f75a8b60da0a4d22b411d6330eb1ac96f9198a433d92f9",
        "tessellated_arcs.dat": "34d0496b4e397fea915146c3c063ca8c7938bf229ad40492bb7073c3b8958a3e",
        "path.csv": "8e7f3af9cea7a25085410bfa3beea0132dd3ad53ce30f2123111e420245bdeea",
        "costmap.csv": "3d910d41552d911449ef813b9174ede434a18a59e6e15cc15b452ea9bf67a16c",
    },
    "paper_square": {
        "paper_square.src": "9427cb2d8dcf127e3a93c15bc47dc55d317f44d4d6d5a0b95736680a3e94f069",
        "paper_square.dat": "4e39152e7dbc25bdad0a69e90a8548b20f6bf4ef11542c63233ac837a8e559e9",
        "path.csv": "4ebeb7c2a988597a640e6f66f185eb5241acf6022cee127082b51ea0a20c4f29",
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
