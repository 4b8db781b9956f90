"""Every module and point name of a written program is a KRL name of at most 24 characters,
however many parts the program is split into (a synthetic 20 000-point program)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from rmp.krl import RobotProgram, is_krl_name, read_krl, render_krl, write_krl
from rmp.krl.writer import krl_file_patterns


def long_program(n_path: int, name: str) -> RobotProgram:
    """A straight edge of ``n_path`` points with approach, plunge and retract."""
    n = n_path + 2
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = np.diag([1.0, -1.0, -1.0])  # tool axis down
    T[:, 0, 3] = 1500.0 + np.linspace(-1.0, 1.0, n) * 100.0
    T[:, 2, 3] = 800.0
    T[0, 2, 3] = T[-1, 2, 3] = 850.0
    kind = np.array(["approach", "plunge", *(["path"] * (n_path - 1)), "retract"])
    edge = np.where(np.isin(kind, ["path", "plunge"]), 0, -1)
    return RobotProgram(
        name=name, job=name, planner="grid", objective="work", seed=None, rmp_version="test",
        tool_number=1, base_number=1, tool_xyzabc=np.zeros(6), spindle_output=1,
        spindle_dwell_s=1.0, home_deg=np.array([0, -90, 90, 0, 0, 0.0]), feed_m_s=0.005,
        entering_feed_m_s=0.001, ori_speed_deg_s=30.0, cdis_mm=0.5, T_base_tcp=T,
        q=np.zeros((n, 6)), status=np.full(n, 2), turn=np.full(n, 2), kind=kind, edge=edge,
        k=np.linspace(0, 100, n), dalpha_deg=np.zeros(n),
    )  # fmt: skip


@pytest.mark.parametrize("name", ["paper_square", "ABCDEFGHIJKLMNOPQRST"])
def test_twenty_thousand_points_keep_every_name_within_24_characters(tmp_path, name):
    prog = long_program(20_000, name)
    files = render_krl(prog, max_lines=180)
    stems = [f[:-4] for f in files if f.endswith(".src")]
    assert len(stems) > 100  # more than 99 parts: the case that used to overflow
    assert all(is_krl_name(s) for s in stems), [s for s in stems if not is_krl_name(s)]
    assert len(set(s.upper() for s in stems)) == len(stems)  # distinct, ignoring case
    for fname, text in files.items():
        # every DEF/DEFDAT names its file; every declared point and every call is a KRL name
        decl = re.findall(r"^DEF(?:DAT)?\s+(\w+)", text, re.M)
        assert decl == [fname[:-4]]
        names = re.findall(r"^DECL\s+\w+\s+(\w+)=", text, re.M)
        names += re.findall(r"^(\w+)\(\s*\)$", text, re.M)
        assert all(is_krl_name(n) for n in names), fname
    # the parts run in order and lose no point; clean-up globs cover every file
    paths = write_krl(prog, tmp_path, max_lines=180)
    back = read_krl(paths[0])
    assert len(back.motions) == prog.n_points + 2  # + two PTP home
    assert [m.point for m in back.motions[1:-1]] == [f"XP{i + 1}" for i in range(prog.n_points)]
    globbed = {p.name for pat in krl_file_patterns(prog.name) for p in tmp_path.glob(pat)}
    assert globbed == {p.name for p in paths}
