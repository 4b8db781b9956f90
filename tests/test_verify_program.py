"""``rmp verify`` on synthetic programs built with the real robot model.

A square job in front of the KR 270: path frames from Algorithm 1 and Eq. 2, joint solutions from
the resource IK, then RobotProgram → KRL → verify. The pristine program passes; each defect
(0.05 mm off the path, a Status flip inside an edge, a wrong Turn, a fast corner turn, no dwell,
a missing piece of an edge, a wrong tool, narrower joint limits) fails its own check.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from rmp import resource
from rmp.errors import InputError
from rmp.job.model import Cell, Job, SpindleSpeed
from rmp.krl import LoadData, RobotProgram, SpindleCommand, write_krl
from rmp.process import ProcessModel
from rmp.product import ProductModel
from rmp.product.model import edge_rotation
from rmp.verify import select_turn, verify_program
from rmp.verify.checks import CHECKS

L = 100
DK = 5.0
ORI_SPEED = 30.0


def _rz(deg):
    t = np.radians(deg)
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


@pytest.fixture(scope="module")
def square_job(robot, ee):
    corners = np.array([[1550, -43, 900], [1636, -43, 900], [1636, 43, 900], [1550, 43, 900.0]])
    starts, ends = corners, np.roll(corners, -1, axis=0)
    rotations = edge_rotation(ends - starts, np.tile([0, 0, -1.0], (4, 1)))
    product = ProductModel(starts, ends, rotations, ("e1", "e2", "e3", "e4"), L)
    process = ProcessModel(
        spindle_speed_rpm=1000.0, feed_mm_min=300.0, entering_feed_mm_min=60.0, depth_mm=1.0,
        radial_engagement_mm=8.0, tool_diameter_mm=8.0, teeth=4,
        offset_mm=np.array([0.0, 0.0, 1.0]), offset_abc_deg=np.zeros(3),
        dalpha_min_deg=-180.0, dalpha_max_deg=180.0, force_N=142.5,
        force_vector_N=np.array([-40.0, 140.0, 20.0]),
    )  # fmt: skip
    T_base_B = np.eye(4)
    T_base_B[:3, :3] = _rz(15.0)
    T_base_B[:3, 3] = [1200.0, -300.0, 400.0]
    cell = Cell(
        name="test cell", path=REPO / "cells", robot=robot, end_effector=ee,
        T_world_base=np.eye(4), gravity_base_mm_s2=np.array([0, 0, -9810.0]), tool_number=4,
        base_number=2, spindle_output=7, spindle_dwell_s=2.0, cutter=None, load_number=5,
        spindle_speed=SpindleSpeed("call", subprogram="SPINDLE_RPM"),
        home_rad=np.asarray(robot.home, float),
    )  # fmt: skip
    # the workpiece frame T_base_B is BASE_DATA[2]: the program's points are in it
    return Job("square", REPO / "square.aml", cell, product, process, "ST-37", {},
               T_base_part=T_base_B)  # fmt: skip


def _motion(job):
    """Approach, plunge, the four edges with δα varying and in-place corner turns, retract."""
    product, process = job.product, job.process
    frames, kinds, edges, ks, als = [], [], [], [], []
    k_all = np.arange(0, 4 * L + 1e-9, DK)
    e_of = product.edge_of(k_all)
    # the TCP x axis heading (from above) the tool keeps: near HOME's 180°, 40° more on edges
    # 2 and 4 (so every corner turns 40° in place), with a gentle wave along the edges
    heading_w = 180.0 + 40.0 * (e_of % 2) + 15.0 * np.sin(k_all / 60.0)
    heading_e = np.degrees(np.arctan2(product.rotations[e_of, 1, 0], product.rotations[e_of, 0, 0]))
    alpha = (heading_e - heading_w + 180.0) % 360.0 - 180.0  # z points down: Rz(δα) turns by −δα
    T_path = product.frames(k_all) @ process.frames(alpha)
    for i in range(k_all.size):
        frames.append(T_path[i])
        kinds.append("path")
        edges.append(int(e_of[i]))
        ks.append(k_all[i])
        als.append(alpha[i])
        if i + 1 < k_all.size and e_of[i + 1] != e_of[i]:
            # in-place turn at the vertex to the next edge's orientation, steps ≤ 45°
            R_a, R_b = T_path[i][:3, :3], T_path[i + 1][:3, :3]
            R_rel = R_a.T @ R_b
            phi = np.degrees(np.arctan2(R_rel[1, 0], R_rel[0, 0]))
            n = int(np.ceil(abs(phi) / 45.0))
            for j in range(1, n + 1):
                M = T_path[i].copy()
                M[:3, :3] = R_a @ _rz(phi * j / n)
                frames.append(M)
                kinds.append("corner")
                edges.append(int(e_of[i]))
                ks.append(k_all[i])
                als.append(alpha[i] + phi * j / n)
    T = np.array(frames)

    def up(M):  # 50 mm back along the tool axis
        out = M.copy()
        out[:3, 3] -= 50.0 * M[:3, 2]
        return out

    T = np.concatenate([up(T[0])[None], T, up(T[-1])[None]])
    kinds = np.array(["approach", *kinds, "retract"])
    kinds[1] = "plunge"
    return (
        T,
        kinds,
        np.array([-1, *edges, -1]),
        np.array([np.nan, *ks, np.nan]),
        np.array([np.nan, *als, np.nan]),
    )


@pytest.fixture(scope="module")
def program(square_job):
    job = square_job
    robot, ee = job.cell.robot, job.cell.end_effector
    T, kinds, edges, ks, als = _motion(job)
    T_flange = T @ np.linalg.inv(ee.T_flange_tcp)
    for status in (2, 6, 3, 7, 0, 4, 1, 5):
        q, ok = resource.ik_for_status(robot, T_flange, status)
        if ok.all():
            q = resource.unwrap_joints(q)
            if resource.within_limits(robot, q).all():
                break
    else:  # pragma: no cover - the fixture geometry is reachable
        pytest.fail("synthetic square not reachable")
    S, Tn = resource.status_turn(robot, q)
    tool = resource.xyzabc_from_pose(ee.T_flange_tcp)
    return RobotProgram(
        name="square", job="square", planner="trrt", objective="work", seed=1,
        rmp_version="test", tool_number=4, base_number=2, tool_xyzabc=tool, spindle_output=7,
        spindle_dwell_s=2.0, home_deg=np.degrees(robot.home), feed_m_s=0.005,
        entering_feed_m_s=0.001, ori_speed_deg_s=ORI_SPEED, cdis_mm=0.5, T_base_tcp=T, q=q,
        status=S, turn=Tn, kind=kinds, edge=edges, k=ks, dalpha_deg=als,
        T_base_krlbase=job.T_base_part,
        load=LoadData(5, ee.mass_kg, (*ee.com_mm, *ee.inertia_abc_deg),
                      None if ee.inertia_kg_m2 is None else tuple(ee.inertia_kg_m2)),
        spindle_speed=SpindleCommand(1000.0, call="SPINDLE_RPM"),
    )  # fmt: skip


def _write(program, folder: Path, **kw) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    return write_krl(program, folder, **kw)[0]


def _edit_point(dat: Path, name: str, edit) -> None:
    text = dat.read_text()
    pat = re.compile(rf"^(DECL E6POS {name}=\{{)([^}}]*)(\}})", re.M)
    m = pat.search(text)
    assert m, name
    comps = dict(c.split(" ") for c in m.group(2).split(","))
    edit(comps)
    body = ",".join(f"{k} {v}" for k, v in comps.items())
    dat.write_text(text[: m.start(2)] + body + text[m.end(2) :])


def _mid_edge_point(program, edge=1) -> str:
    idx = np.flatnonzero((program.kind == "path") & (program.edge == edge))
    return f"XP{idx[idx.size // 2] + 1}"


def test_pristine_program_passes(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    report = verify_program(src, square_job)
    print("\n".join(report.lines()))
    assert report.ok, report.lines()
    names = [c.name for c in report.checks]
    assert names == ["setup", "base frame", "load data", "reachable", "turn", "joint limits",
                     "path position", "tool axis", "path coverage", "passes", "entries",
                     "status", "joint speed",
                     "spindle", "spindle speed", "gouge", "collisions"]  # fmt: skip
    assert report.check("path position").worst < 1e-3  # formatting precision only
    assert report.check("tool axis").worst < 1e-4
    # the read-back joints equal the planned ones (Turn resolved to the executed values)
    np.testing.assert_allclose(report.q_rad[1:-1], program.q, atol=1e-5)


def test_split_program_passes(program, square_job, tmp_path):
    src = _write(program, tmp_path, max_lines=100)
    assert len(list(tmp_path.glob("*.src"))) >= 2
    report = verify_program(src, square_job)
    assert report.ok, report.lines()
    assert len(report.files) == 2 * len(list(tmp_path.glob("*.src")))


def test_point_off_the_path_fails(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    name = _mid_edge_point(program)
    _edit_point(src.with_suffix(".dat"), name, lambda c: c.update(Z=f"{float(c['Z']) + 0.05:.4f}"))
    report = verify_program(src, square_job)
    pos = report.check("path position")
    print(pos.text)
    assert not pos.ok and pos.worst == pytest.approx(0.05, abs=2e-4) and name in pos.text
    assert report.check("tool axis").ok and report.check("status").ok


def test_tilted_tool_axis_fails(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    _edit_point(src.with_suffix(".dat"), _mid_edge_point(program),
                lambda c: c.update(C=f"{float(c['C']) + 0.05:.5f}"))  # fmt: skip
    report = verify_program(src, square_job)
    axis = report.check("tool axis")
    assert not axis.ok and axis.worst == pytest.approx(0.05, abs=1e-3)


def test_status_flip_inside_an_edge_fails(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    s0 = int(program.status[0])
    _edit_point(src.with_suffix(".dat"), _mid_edge_point(program),
                lambda c: c.update(S=str(s0 ^ 4)))  # wrist flip  # fmt: skip
    report = verify_program(src, square_job)
    st = report.check("status")
    print(st.text)
    assert not st.ok and "2 Status changes" in st.text and "2 inside edges" in st.text
    assert not report.ok


def test_turn_without_a_matching_solution_fails(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    # A2 is negative everywhere on the KR 270: a Turn claiming A2 >= 0 fits no solution
    _edit_point(src.with_suffix(".dat"), _mid_edge_point(program),
                lambda c: c.update(T=str(int(c["T"]) & ~2)))  # fmt: skip
    report = verify_program(src, square_job)
    assert not report.check("turn").ok and report.check("turn").worst == 1


def test_turn_choosing_the_other_a6_turn_is_a_joint_speed_jump(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    _edit_point(src.with_suffix(".dat"), _mid_edge_point(program),
                lambda c: c.update(T=str(int(c["T"]) ^ 32)))  # fmt: skip
    report = verify_program(src, square_job)
    assert report.check("turn").ok  # A6 ± 360° is within ±350° ...
    assert not report.check("joint speed").ok  # ... but a full turn in one path step


def test_fast_corner_turn_exceeds_joint_speed(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    text = src.read_text().replace(f"$VEL.ORI2={ORI_SPEED:.3f}", "$VEL.ORI2=2000.0")
    text = text.replace(f"$VEL.ORI1={ORI_SPEED:.3f}", "$VEL.ORI1=2000.0")
    src.write_text(text)
    report = verify_program(src, square_job)
    speed = report.check("joint speed")
    print(speed.text)
    assert not speed.ok and speed.worst > 100.0


def test_joint_speed_matches_an_independent_estimate(program, square_job, tmp_path):
    """Corner steps: A-axis speed = Δq / (turn angle / $VEL.ORI2); path steps: Δq / (d / v)."""
    src = _write(program, tmp_path)
    report = verify_program(src, square_job)
    q = np.degrees(program.q)
    T = program.T_base_tcp
    worst = 0.0
    for i in range(1, program.n_points):
        d = np.linalg.norm(T[i, :3, 3] - T[i - 1, :3, 3])
        R = T[i - 1, :3, :3].T @ T[i, :3, :3]
        ang = np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
        v = {"plunge": 1.0, "retract": 1.0}.get(str(program.kind[i]), 5.0)  # mm/s
        t = max(d / v, ang / ORI_SPEED)
        worst = max(worst, np.max(np.abs(q[i] - q[i - 1]) / t / np.degrees(
            square_job.cell.robot.qdot_max)))  # fmt: skip
    assert report.check("joint speed").worst == pytest.approx(100 * worst, rel=1e-3)


def test_missing_dwell_and_missing_edge_piece_fail(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    text = src.read_bytes().decode("ascii")
    src.write_text(text.replace("WAIT SEC 2.000", "WAIT SEC 0.5"))
    report = verify_program(src, square_job)
    assert not report.check("spindle").ok and report.check("spindle").worst == 0.5
    # drop the last four points of edge 3 and the corner turn after it: the LIN then cuts the
    # corner from k = 280 on edge 3 straight to k = 305 on edge 4
    drop = np.flatnonzero((program.kind == "path") & (program.edge == 2))[-4:].tolist()
    drop += np.flatnonzero((program.kind == "corner") & (program.edge == 2)).tolist()
    names = {f"XP{i + 1}" for i in drop}
    lines = [ln for ln in text.split("\r\n") if not (ln.startswith("LIN ")
                                                       and ln.split()[1] in names)]  # fmt: skip
    src.write_text("\r\n".join(lines))
    report = verify_program(src, square_job)
    cov = report.check("path coverage")
    pos = report.check("path position")
    print(cov.text, "|", pos.text)
    assert not cov.ok and cov.worst == pytest.approx(20 / L * 86.0, abs=1e-3)
    assert not pos.ok and "between them" in pos.text and "leaves the path" in pos.text


def test_wrong_base_load_or_spindle_speed_fail(program, square_job, tmp_path):
    """The header's BASE_DATA, the $LOAD selection, the header's load and the speed call."""
    src = _write(program, tmp_path)
    text = src.read_bytes().decode("ascii")
    assert verify_program(src, square_job).ok
    # the base the header names is not the job's workpiece frame: 0.5 mm off in x
    moved = re.sub(r"(BASE_DATA\[2\]=\{X )([-0-9.]+)",
                   lambda m: m.group(1) + f"{float(m.group(2)) + 0.5:.4f}", text)  # fmt: skip
    src.write_text(moved)
    base = verify_program(src, square_job).check("base frame")
    assert not base.ok and base.worst == pytest.approx(0.5, abs=1e-6)
    # no $LOAD selection; a header mass other than the tool file's
    src.write_text(text.replace("$LOAD=LOAD_DATA[5]\r\n", ""))
    load = verify_program(src, square_job).check("load data")
    assert not load.ok and "not with LOAD_DATA[5]" in load.text
    src.write_text(re.sub(r"LOAD_DATA\[5\]=\{M [0-9.]+", "LOAD_DATA[5]={M 30.000", text))
    load = verify_program(src, square_job).check("load data")
    assert not load.ok and "differs from the tool's" in load.text
    # the speed call with another speed, and without the call at all
    assert "SPINDLE_RPM(1000.0)" in text
    src.write_text(text.replace("SPINDLE_RPM(1000.0)", "SPINDLE_RPM(1200.0)"))
    speed = verify_program(src, square_job).check("spindle speed")
    assert not speed.ok and speed.worst == pytest.approx(200.0) and "1200.0 1/min" in speed.text
    src.write_text(text.replace("SPINDLE_RPM(1000.0)\r\n", ""))
    speed = verify_program(src, square_job).check("spindle speed")
    assert not speed.ok and "no speed set" in speed.text


def test_analog_spindle_speed_is_checked_against_the_spindle_maximum(program, square_job, tmp_path):
    program = replace(program, spindle_speed=SpindleCommand(1000.0, output=3, max_rpm=24000.0))
    cell = replace(square_job.cell, spindle_speed=SpindleSpeed("anout", 3, 24000.0))
    job = replace(square_job, cell=cell)
    src = _write(program, tmp_path)
    text = src.read_bytes().decode("ascii")
    assert "$ANOUT[3]=0.041667" in text and "$ANOUT[3]=0.0\r\n" in text
    report = verify_program(src, job)
    assert report.check("spindle speed").ok, report.lines()
    # the same value read against a 30000 1/min spindle is 1250 1/min
    other = replace(job, cell=replace(cell, spindle_speed=SpindleSpeed("anout", 3, 30000.0)))
    speed = verify_program(src, other).check("spindle speed")
    assert not speed.ok and speed.worst == pytest.approx(0.041667 * 30000 - 1000, abs=1e-6)
    with pytest.raises(ValueError, match="outside"):
        SpindleCommand(30000.0, output=3, max_rpm=24000.0)
    with pytest.raises(ValueError, match="KRL name"):
        SpindleCommand(1000.0, call="S(1);$OUT[9]=TRUE")


def test_wrong_tool_or_limits_fail(program, square_job, tmp_path):
    src = _write(program, tmp_path)
    job = replace(square_job, cell=replace(square_job.cell, tool_number=9))
    report = verify_program(src, job)
    assert not report.check("setup").ok and "TOOL_DATA[4]" in report.check("setup").text
    robot = square_job.cell.robot
    q_max = np.array(robot.q_max, float)
    q_max[0] = np.max(program.q[:, 0]) - np.radians(1.0)
    narrow = replace(square_job, cell=replace(square_job.cell, robot=replace(robot, q_max=q_max)))
    limits = verify_program(src, narrow).check("joint limits")
    assert not limits.ok and limits.worst == pytest.approx(-1.0, abs=1e-3)


def test_cli_exit_codes(program, square_job, tmp_path, monkeypatch, capsys):
    import rmp.job
    from rmp.cli import main

    monkeypatch.setattr(rmp.job, "load_job", lambda path, cells_dir=None: square_job,
                        raising=False)  # fmt: skip
    src = _write(program, tmp_path)
    assert main(["verify", str(src), "--job", "square.aml"]) == 0
    out = capsys.readouterr().out
    assert f"verify: all {len(CHECKS)} checks passed" in out
    _edit_point(src.with_suffix(".dat"), _mid_edge_point(program),
                lambda c: c.update(Z=f"{float(c['Z']) + 0.05:.4f}"))  # fmt: skip
    assert main(["verify", str(src), "--job", "square.aml"]) == 3
    assert "✗ path position" in capsys.readouterr().out
    src.with_suffix(".dat").write_text("DEFDAT square\nDECL E6POS XP1={X 1,Y}\nENDDAT\n")
    assert main(["verify", str(src), "--job", "square.aml"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "square.dat" in err[0]


def test_unreadable_program_is_input_error(square_job, tmp_path):
    with pytest.raises(InputError):
        verify_program(tmp_path / "missing.src", square_job)


def test_select_turn_matches_a_brute_force_choice():

    rng = np.random.default_rng(3)
    q_min = np.radians([-185, -140, -120, -350, -122.5, -350.0])
    q_max = np.radians([185, -5, 155, 350, 122.5, 350.0])
    q = rng.uniform(-np.pi, np.pi, (200, 6))
    turn = rng.integers(0, 64, 200)
    q_sel, sign_ok, in_lim = select_turn(q, turn, q_min, q_max, np.zeros(6))
    ties = 0
    for i in range(200):
        for j in range(6):
            want_neg = bool(turn[i] >> j & 1)
            prev = 0.0 if i == 0 else q_sel[i - 1, j]
            best = None  # (rank, distance to the previous point, value)
            for c in q[i, j] + 2 * np.pi * np.array([-1.0, 0.0, 1.0]):
                sign = (c < 1e-5) if want_neg else (c > -1e-5)
                lim = q_min[j] - 1e-9 <= c <= q_max[j] + 1e-9
                rank = 0 if sign and lim else 1 if lim else 2 if sign else 3
                ties += best is not None and rank == best[0]
                if best is None or (rank, abs(c - prev)) < best[:2]:
                    best = (rank, abs(c - prev), c)
            assert q_sel[i, j] == pytest.approx(best[2])
            assert sign_ok[i, j] == (best[0] in (0, 2)) and in_lim[i, j] == (best[0] < 2)
    assert ties > 0  # the tie-break was exercised


def test_orientation_change_separates_swivel_and_rotation():
    from rmp.motion import orientation_change

    rng = np.random.default_rng(5)
    A = resource.matrix_from_abc(rng.uniform(-180, 180, (50, 3)))
    psi = rng.uniform(-170, 170, 50)
    spin = A @ np.array([_rz(p) for p in psi])  # about the tool's own z
    sw, rot = orientation_change(A, spin)
    np.testing.assert_allclose(sw, 0, atol=1e-9)
    np.testing.assert_allclose(np.degrees(rot), np.abs(psi), atol=1e-7)
    theta = rng.uniform(1, 80, 50)
    axis = np.cross(A[:, :, 2], rng.normal(size=(50, 3)))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    K = np.zeros((50, 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    K -= np.swapaxes(K, 1, 2)
    t = np.radians(theta)[:, None, None]
    R = np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K  # swivel about an axis ⟂ tool z
    sw, rot = orientation_change(A, R @ A)
    np.testing.assert_allclose(np.degrees(sw), theta, atol=1e-7)
    np.testing.assert_allclose(rot, 0, atol=1e-7)
