"""The program states what the controller must hold: $ROBROOT, BASE_DATA, TOOL_DATA, LOAD_DATA
and the spindle speed; the reader reads them back as written."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from test_krl_names import long_program

from rmp.errors import InputError
from rmp.krl import LoadData, SpindleCommand, read_krl, write_krl
from rmp.resource import pose_from_xyzabc, xyzabc_from_pose


def _program(**kw):
    T_world_base = pose_from_xyzabc([500.0, 1500.0, 0.0, 10.0, 0.0, 0.0])
    T_base_part = pose_from_xyzabc([1700.0, -50.0, 700.0, 30.0, 5.0, -2.0])
    return replace(long_program(20, "hdr"), T_world_base=T_world_base,
                   T_base_krlbase=T_base_part, **kw)  # fmt: skip


def test_header_frames_and_load_read_back(tmp_path):
    load = LoadData(3, 40.2, (-8.86, 12.26, 104.41, 0.0, 0.0, 0.0), (0.113, 0.4, 0.4))
    prog = _program(load=load, spindle_speed=SpindleCommand(2400.0, output=2, max_rpm=24000.0))
    src = write_krl(prog, tmp_path)[0]
    back = read_krl(src)
    frames = back.header_frames
    np.testing.assert_allclose(pose_from_xyzabc(frames["$ROBROOT"][1]), prog.T_world_base,
                               atol=1e-4)  # fmt: skip
    base_number, base = frames["BASE_DATA"]
    assert base_number == prog.base_number
    np.testing.assert_allclose(pose_from_xyzabc(base), prog.T_world_base @ prog.T_base_krlbase,
                               atol=1e-4)  # fmt: skip
    assert back.header_load == (3, 40.2, load.cm_xyzabc, load.j_kg_m2)
    assert {m.load for m in back.motions} == {3}
    cutting = [m for m in back.motions if m.kind == "path"]
    assert all(dict(m.anouts) == {2: 0.1} for m in cutting)
    # the points are in the workpiece base: back to the robot base they are the commanded TCP
    pos = [m for m in back.motions if m.target == "E6POS"]
    T = prog.T_base_krlbase @ pose_from_xyzabc(np.array([m.values for m in pos]))
    np.testing.assert_allclose(T, prog.T_base_tcp, atol=1e-4)
    np.testing.assert_allclose(xyzabc_from_pose(T[0])[:3], prog.T_base_tcp[0, :3, 3], atol=1e-4)


def test_a_tool_without_inertia_says_so(tmp_path):
    prog = _program(load=LoadData(1, 12.0, (0.0, 0.0, 80.0, 0.0, 0.0, 0.0), None))
    text = write_krl(prog, tmp_path)[0].read_text()
    assert "J {X 0.0000,Y 0.0000,Z 0.0000}" in text and "J not in the tool file" in text
    assert "speed not set by the program" in text and "$ANOUT" not in text


def test_a_spindle_call_is_recorded_and_selections_are_checked(tmp_path):
    prog = _program(spindle_speed=SpindleCommand(1500.0, call="SPINDLE_RPM"))
    src = write_krl(prog, tmp_path)[0]
    text = src.read_text()
    assert "SPINDLE_RPM(1500.0)\n" in text.replace("\r\n", "\n")
    back = read_krl(src)
    assert dict(back.motions[-2].calls) == {"SPINDLE_RPM": "1500.0"}
    # BAS(#TOOL, n) selects the tool and its load; $BASE cannot take a LOAD_DATA
    src.write_text(text.replace("$TOOL=TOOL_DATA[1]", "BAS(#TOOL,6)"))
    assert {m.load for m in read_krl(src).motions} == {6}
    src.write_text(text.replace("$BASE=BASE_DATA[1]", "$BASE=LOAD_DATA[1]"))
    with pytest.raises(InputError, match="unsupported \\$BASE value"):
        read_krl(src)
    src.write_text(text.replace("SPINDLE_RPM(1500.0)", "$ANOUT[1]=1.5"))
    with pytest.raises(InputError, match="outside"):
        read_krl(src)
