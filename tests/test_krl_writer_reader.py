"""KRL writer and reader: round trip, names, splitting, determinism, hand-edited and bad input."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rmp.errors import InputError
from rmp.krl import (
    RobotProgram,
    is_krl_name,
    make_program_name,
    read_krl,
    render_krl,
    write_krl,
)


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _kuka(abc_deg):
    """Independent Rz(A)·Ry(B)·Rx(C) (the test's own, not rmp's)."""
    a, b, c = np.radians(abc_deg)
    return _rz(a) @ _ry(b) @ _rx(c)


def square_program(n_per_edge=12, name="paper_square", T_base_krlbase=None, rng_seed=0):
    """A synthetic 4-edge square program with corner turns, approach and retract.

    Poses only matter here (the writer does not use q); Status/Turn vary so their round trip is
    visible.
    """
    rng = np.random.default_rng(rng_seed)
    corners = np.array([[1500, -43, 800], [1586, -43, 800], [1586, 43, 800], [1500, 43, 800.0]])
    T, kind, edge, k, dal, S, Tn = [], [], [], [], [], [], []

    def frame(p, xdir, dalpha):
        z = np.array([0, 0, -1.0])
        x = xdir / np.linalg.norm(xdir)
        R = np.column_stack([x, np.cross(z, x), z]) @ _rz(np.radians(dalpha))
        M = np.eye(4)
        M[:3, :3], M[:3, 3] = R, p
        return M

    def lift(M, d):
        out = M.copy()
        out[:3, 3] -= d * M[:3, 2]
        return out

    alpha = 10.0
    for e in range(4):
        a, b = corners[e], corners[(e + 1) % 4]
        for j in range(n_per_edge + 1):
            if e > 0 and j == 0:
                continue
            s = j / n_per_edge
            alpha += rng.normal(0, 0.8)
            T.append(frame(a + s * (b - a), b - a, alpha))
            kind.append("path")
            edge.append(e)
            k.append(100 * e + 100 * s)
            dal.append(alpha)
            S.append(2)
            Tn.append(int(rng.integers(0, 64)))
        if e < 3:  # two in-place corner steps
            for step in (1, 2):
                nxt = corners[(e + 2) % 4] - b
                M = frame(b, b - a, alpha)
                turn = np.arctan2(np.cross(b - a, nxt)[2], np.dot(b - a, nxt))
                M[:3, :3] = M[:3, :3] @ _rz(-turn * step / 2)
                T.append(M)
                kind.append("corner")
                edge.append(e)
                k.append(100 * (e + 1))
                dal.append(alpha)
                S.append(2)
                Tn.append(int(rng.integers(0, 64)))
    T = np.array(T)
    kind[0] = "plunge"
    T = np.concatenate([lift(T[0], 50)[None], T, lift(T[-1], 50)[None]])
    kind = ["approach", *kind, "retract"]
    edge = [-1, *edge, -1]
    k = [np.nan, *k, np.nan]
    dal = [np.nan, *dal, np.nan]
    S = [2, *S, 2]
    Tn = [2, *Tn, 2]
    n = len(kind)
    return RobotProgram(
        name=name,
        job="paper square",
        planner="trrt",
        objective="work",
        seed=7,
        rmp_version="0.1.0",
        tool_number=3,
        base_number=5,
        tool_xyzabc=np.array([0, 0, 250.0, 0, 0, 0]),
        spindle_output=12,
        spindle_dwell_s=2.5,
        home_deg=np.array([0, -90, 90, 0, 0, 0.0]),
        feed_m_s=0.005,
        entering_feed_m_s=0.001,
        ori_speed_deg_s=30.0,
        cdis_mm=0.5,
        T_base_tcp=T,
        q=np.zeros((n, 6)),
        status=np.array(S),
        turn=np.array(Tn),
        kind=np.array(kind),
        edge=np.array(edge),
        k=np.array(k),
        dalpha_deg=np.array(dal),
        T_base_krlbase=np.eye(4) if T_base_krlbase is None else T_base_krlbase,
    )


def _pose(values):
    M = np.eye(4)
    M[:3, :3] = _kuka(values[3:])
    M[:3, 3] = values[:3]
    return M


def test_round_trip_values_status_turn_and_structure(tmp_path):
    prog = square_program()
    paths = write_krl(prog, tmp_path)
    assert [p.name for p in paths] == ["paper_square.src", "paper_square.dat"]
    src = paths[0].read_text()
    assert re.search(r"^DEF paper_square\( \)\r?$", src, re.M)
    assert re.search(r"^DEFDAT paper_square PUBLIC\r?$", paths[1].read_text(), re.M)
    back = read_krl(paths[0])
    # home, approach..retract, home
    assert len(back.motions) == prog.n_points + 2
    home0, *mid, home1 = back.motions
    assert home0.target == home1.target == "E6AXIS" and home0.command == "PTP"
    np.testing.assert_allclose(home0.values, prog.home_deg, atol=1e-5)
    assert [m.kind for m in mid] == prog.kind.tolist()
    worst_mm = worst_rot = 0.0
    for m, T, s, t in zip(mid, prog.T_base_tcp, prog.status, prog.turn, strict=True):
        assert m.target == "E6POS"
        assert (m.status, m.turn) == (int(s), int(t))
        P = _pose(np.array(m.values))
        worst_mm = max(worst_mm, np.abs(P[:3, 3] - T[:3, 3]).max())
        worst_rot = max(worst_rot, np.abs(P[:3, :3] - T[:3, :3]).max())
        assert (m.tool, m.base) == (3, 5)
    print(f"round trip: worst position {worst_mm:.2e} mm, worst rotation entry {worst_rot:.2e}")
    assert worst_mm <= 5e-5 + 1e-12  # %.4f
    assert worst_rot < 1e-6  # %.5f deg ≈ 1.7e-7 rad
    # commands, feeds, blending, spindle
    assert mid[0].command == "PTP" and all(m.command == "LIN" for m in mid[1:])
    assert mid[1].vel_cp == pytest.approx(0.001)  # plunge
    path = [m for m in mid if m.kind == "path"]
    assert all(m.vel_cp == pytest.approx(0.005) for m in path)
    # spindle on from the plunge until the tool is out again, off for the approach and home
    assert all(m.output_on(12) == pytest.approx(2.5) for m in mid[1:])
    assert mid[0].output_on(12) is None and home1.output_on(12) is None
    for i, m in enumerate(mid):
        nxt = mid[i + 1] if i + 1 < len(mid) else None
        same_edge = nxt is not None and nxt.kind == "path" and nxt.edges == m.edges
        assert m.blended == (m.kind == "path" and same_edge), (i, m.kind)
        if m.blended:
            assert m.approximation == "C_DIS" and m.cdis_mm == pytest.approx(0.5)
    corners = [m for m in mid if m.kind == "corner"]
    assert len(corners) == 6 and all(m.vel_ori1 == pytest.approx(30.0) for m in corners)
    assert [c.edges for c in corners[::2]] == [(0, 1), (1, 2), (2, 3)]
    assert back.header_frames["TOOL_DATA"][0] == 3
    np.testing.assert_allclose(back.header_frames["TOOL_DATA"][1], [0, 0, 250, 0, 0, 0])


def test_krl_lines_follow_the_kss_conventions(tmp_path):
    prog = square_program(n_per_edge=3)
    files = render_krl(prog)
    src = files["paper_square.src"]
    dat = files["paper_square.dat"]
    assert "\r\n" in src and "\n" not in src.replace("\r\n", "")
    for line in ("BAS(#INITMOV,0)", "$TOOL=TOOL_DATA[3]", "$BASE=BASE_DATA[5]", "$ORI_TYPE=#VAR",
                 "$OUT[12]=TRUE", "WAIT SEC 2.500", "$OUT[12]=FALSE", "$VEL.CP=0.005000",
                 "$APO.CDIS=0.5000", "$VEL.ORI1=30.000"):  # fmt: skip
        assert line in src.split("\r\n"), line
    decl = re.compile(
        r"^DECL E6POS XP\d+=\{X -?\d+\.\d{4},Y -?\d+\.\d{4},Z -?\d+\.\d{4},"
        r"A -?\d+\.\d{5},B -?\d+\.\d{5},C -?\d+\.\d{5},S \d+,T \d+,"
        r"E1 0\.0,E2 0\.0,E3 0\.0,E4 0\.0,E5 0\.0,E6 0\.0\}$"
    )
    e6pos = [ln for ln in dat.split("\r\n") if ln.startswith("DECL E6POS")]
    assert len(e6pos) == prog.n_points and all(decl.match(ln) for ln in e6pos)
    assert "timestamp" not in src.lower() and "-0.0000," not in dat and "-0.00000," not in dat
    assert src.isascii() and dat.isascii()


def test_negative_zero_is_normalised():
    prog = square_program(n_per_edge=2)
    prog.T_base_tcp[1, 1, 3] = -1e-9  # would print as -0.0000
    dat = render_krl(prog)["paper_square.dat"]
    assert "Y 0.0000," in dat.split("\r\n")[5] or "Y 0.0000," in dat
    assert "-0.0000," not in dat


def test_output_is_byte_identical(tmp_path):
    out = []
    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
        out.append(write_krl(square_program(), tmp_path / sub, max_lines=100))
    a, b = out
    assert len(a) == len(b) > 2
    for pa, pb in zip(a, b, strict=True):
        assert pa.name == pb.name and pa.read_bytes() == pb.read_bytes()


def test_split_calls_every_part_and_loses_nothing(tmp_path):
    prog = square_program(n_per_edge=80)  # ~330 points
    (tmp_path / "one").mkdir()
    (tmp_path / "split").mkdir()
    whole = read_krl(write_krl(prog, tmp_path / "one")[0])
    paths = write_krl(prog, tmp_path / "split", max_lines=100)
    srcs = [p for p in paths if p.suffix == ".src"]
    assert len(srcs) >= 4
    main = srcs[0].read_text()
    parts = [p.stem for p in srcs[1:]]
    assert parts == [f"paper_square_P{i:02d}" for i in range(1, len(parts) + 1)]
    calls = re.findall(r"^(paper_square_P\d\d)\( \)\r?$", main, re.M)
    assert calls == parts
    for p in paths:
        text = p.read_text()
        assert len(text.split("\r\n")) - 1 <= 100 or p.suffix == ".dat"
        kw = "DEF" if p.suffix == ".src" else "DEFDAT"
        assert re.search(rf"^{kw} {p.stem}\b", text, re.M), p.name
        assert is_krl_name(p.stem) and len(p.stem) <= 24
    split = read_krl(srcs[0])
    assert len(split.modules) == len(srcs)
    assert len(split.motions) == len(whole.motions)
    for m1, m2 in zip(whole.motions, split.motions, strict=True):
        assert (m1.command, m1.values, m1.status, m1.turn, m1.point) == (
            m2.command, m2.values, m2.status, m2.turn, m2.point,
        )  # fmt: skip
        assert (m1.vel_cp, m1.vel_ori1, m1.approximation, m1.kind, m1.edges) == (
            m2.vel_cp, m2.vel_ori1, m2.approximation, m2.kind, m2.edges,
        )  # fmt: skip
        assert m1.output_on(12) == m2.output_on(12)


def test_base_frame_expresses_points_in_base(tmp_path):
    T_base_krlbase = np.eye(4)
    T_base_krlbase[:3, :3] = _kuka([30.0, 0.0, 0.0])
    T_base_krlbase[:3, 3] = [1000.0, -200.0, 300.0]
    prog = square_program(n_per_edge=3, T_base_krlbase=T_base_krlbase)
    back = read_krl(write_krl(prog, tmp_path)[0])
    for m, T in zip(back.motions[1:-1], prog.T_base_tcp, strict=True):
        np.testing.assert_allclose(T_base_krlbase @ _pose(np.array(m.values)), T, atol=1e-4)


@pytest.mark.parametrize(
    ("job", "expected"),
    [
        ("paper_square", "paper_square"),
        ("paper square (v2)", "paper_square_v2"),
        ("123 job", "P_123_job"),
        ("lin", "lin_PRG"),
        ("con-", "con_PRG"),  # CON.src cannot be a file on Windows
        ("LPT1", "LPT1_PRG"),
        ("console", "console"),
        ("", "rmp_program"),
        ("Fräs-Job", "Fr_s_Job"),
    ],
)
def test_make_program_name(job, expected):
    assert make_program_name(job) == expected
    assert is_krl_name(make_program_name(job))


def test_long_program_names_stay_short_and_distinct():
    a = make_program_name("a very long job name for the left fixture 01")
    b = make_program_name("a very long job name for the left fixture 02")
    assert a != b and len(a) <= 20 and len(b) <= 20 and is_krl_name(a) and is_krl_name(b)
    assert a == make_program_name("a very long job name for the left fixture 01")
    assert not is_krl_name("1abc") and not is_krl_name("a-b") and not is_krl_name("x" * 25)


HAND = """&ACCESS RVP
; edited by hand
def Hand( )   ; main
  decl e6pos p_local = {x 1500, y 0, z 900, a 0, b 90, c 0, s 'B010', t 'B000010'}
  bas (#initmov, 0)
  $tool = tool_data[2]
  $BASE=BASE_DATA[0]
  ptp XHOME
  continue $out[3] = true
  wait sec 1.5
  $vel.cp = 0.002 ; m/s
  lin   p_local   c_dis
  lin {x 1510}
  sub1( )
end

def sub1()
  ;fold EDGE 2 (e9)
  $Vel.Cp=5E-3
  LIN xp1 C_DIS ; first
  ;endfold
END
"""

HAND_DAT = """DEFDAT hand
DECL E6AXIS XHOME={A1 0.0,A2 -90.0,A3 90.0,A4 0.0,A5 0.0,A6 0.0}
DECL INT counter=0
DECL E6POS XP1={X 1520.5,Y 1.0,Z 900.0,A 0.0,B 90.0,C 0.0,S 6,T 2}
ENDDAT
"""


def test_reader_accepts_hand_edited_krl(tmp_path):
    (tmp_path / "hand.src").write_text(HAND)
    (tmp_path / "hand.dat").write_text(HAND_DAT)
    prog = read_krl(tmp_path / "hand.src")
    cmds = [(m.command, m.target) for m in prog.motions]
    assert cmds == [("PTP", "E6AXIS"), ("LIN", "E6POS"), ("LIN", "E6POS"), ("LIN", "E6POS")]
    home, local, inline, xp1 = prog.motions
    assert local.status == 2 and local.turn == 2 and local.blended
    assert local.vel_cp == pytest.approx(0.002) and local.output_on(3) == pytest.approx(1.5)
    assert inline.values == (1510.0, 0.0, 900.0, 0.0, 90.0, 0.0) and inline.status == 2
    assert xp1.values[0] == pytest.approx(1520.5) and xp1.vel_cp == pytest.approx(0.005)
    assert xp1.kind == "path" and xp1.edges == (1,) and xp1.module.lower() == "hand"
    assert home.tool == 2 and home.base == 0


@pytest.mark.parametrize(
    ("src", "dat", "message", "line", "file"),
    [
        ("DEF bad( )\nLIN XP1 C_DIS\nEND\n", "DEFDAT bad\nDECL E6POS XP1={X 1,Y 2}\nENDDAT\n",
         "lacks", 2, "bad.dat"),
        ("DEF bad( )\nLIN XP1\nEND\n", "DEFDAT bad\nDECL E6POS XP1={X 1,Y 2,Z 3,A 0,B 0,C abc}\n"
         "ENDDAT\n", "expected a number", 2, "bad.dat"),
        ("DEF bad( )\nIF TRUE THEN\nENDIF\nEND\n", "DEFDAT bad\nENDDAT\n", "control flow", 2,
         "bad.src"),
        ("DEF bad( )\n$VEL.CP=0.1\nLIN XP9\nEND\n", "DEFDAT bad\nENDDAT\n", "not declared", 3,
         "bad.src"),
        ("DEF other( )\nEND\n", "DEFDAT bad\nENDDAT\n", "does not match", 1, "bad.src"),
        ("DEF bad( )\nfoo bar baz\nEND\n", "DEFDAT bad\nENDDAT\n", "unsupported", 2, "bad.src"),
        ("DEF bad( )\nmissing_part( )\nEND\n", "DEFDAT bad\nENDDAT\n", "not found", 2, "bad.src"),
        ("DEF bad( )\n$VEL.CP=0.1\n", "DEFDAT bad\nENDDAT\n", "no END", None, "bad.src"),
        ("DEF bad( )\nEND\n", "DEFDAT bad\nDECL E6POS XP1={X 1,X 2}\nENDDAT\n", "twice", 2,
         "bad.dat"),
    ],
)  # fmt: skip
def test_malformed_krl_raises_input_error_with_line(tmp_path, src, dat, message, line, file):
    (tmp_path / "bad.src").write_text(src)
    (tmp_path / "bad.dat").write_text(dat)
    with pytest.raises(InputError) as err:
        read_krl(tmp_path / "bad.src")
    assert err.value.path.endswith(file)
    assert message in err.value.message
    if line is not None:
        assert f"line {line}:" in err.value.message


def test_missing_or_wrong_files_are_input_errors(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_krl(tmp_path / "nope.src")
    (tmp_path / "x.txt").write_text("DEF x( )\nEND\n")
    with pytest.raises(InputError, match="expected a KRL .src"):
        read_krl(tmp_path / "x.txt")
    (tmp_path / "bin.src").write_bytes(b"DEF bin( )\x00\nEND\n")
    with pytest.raises(InputError, match="not a text file"):
        read_krl(tmp_path / "bin.src")


_coord = st.floats(-3000, 3000, allow_nan=False)
_ang = st.floats(-180, 180, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(
    xyz=st.tuples(_coord, _coord, _coord),
    abc=st.tuples(_ang, st.sampled_from([-90.0, 90.0]) | st.floats(-90, 90), _ang),
    status=st.integers(0, 7),
    turn=st.integers(0, 63),
)
def test_round_trip_of_any_pose(tmp_path_factory, xyz, abc, status, turn):
    """Any pose (gimbal lock included) survives writer → reader within the printed precision."""
    prog = square_program(n_per_edge=2)
    prog.T_base_tcp[3] = _pose(np.array([*xyz, *abc]))
    prog.status[3], prog.turn[3] = status, turn
    folder = tmp_path_factory.mktemp("pose")
    m = read_krl(write_krl(prog, folder)[0]).motions[4]  # home, approach, plunge, path, this
    P = _pose(np.array(m.values))
    assert np.abs(P[:3, 3] - prog.T_base_tcp[3, :3, 3]).max() <= 5e-5 + 1e-9
    assert np.abs(P[:3, :3] - prog.T_base_tcp[3, :3, :3]).max() < 2e-7
    assert (m.status, m.turn) == (status, turn)


_SPLIT_PROGRAM = square_program(n_per_edge=60)


@settings(max_examples=25, deadline=None)
@given(max_lines=st.integers(100, 420))
def test_every_split_module_fits_its_line_limit(tmp_path_factory, max_lines):
    """Whatever the limit, every module fits it and the motions read back are the unsplit ones."""
    folder = tmp_path_factory.mktemp("split")
    try:
        paths = write_krl(_SPLIT_PROGRAM, folder, max_lines=max_lines)
    except ValueError as exc:  # only the main program's calls may not fit
        assert "main program's calls" in str(exc)
        return
    srcs = [p for p in paths if p.suffix == ".src"]
    for p in srcs:
        assert len(p.read_bytes().split(b"\r\n")) - 1 <= max_lines, p.name
    whole = read_krl(write_krl(_SPLIT_PROGRAM, tmp_path_factory.mktemp("whole"))[0])
    split = read_krl(srcs[0])
    key = [(m.command, m.values, m.vel_cp, m.vel_ori1, m.approximation, m.section)
           for m in whole.motions]  # fmt: skip
    assert [(m.command, m.values, m.vel_cp, m.vel_ori1, m.approximation, m.section)
            for m in split.motions] == key  # fmt: skip
