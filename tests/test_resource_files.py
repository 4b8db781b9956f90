"""Robot and end-effector files: values, one-line errors, and robots added by a file alone."""

import copy
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from conftest import ROBOT_FILE, TOOL_FILE

from rmp.errors import InputError
from rmp.resource import (
    forward_kinematics,
    inverse_kinematics,
    joint_torques,
    link_com_positions,
    load_end_effector,
    load_robot,
    matrix_from_abc,
    status_turn,
    tcp_deviation,
    tcp_pose,
    wrap_angle,
)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(type(v))


def dump_toml(doc: dict) -> str:
    """Minimal TOML writer for the robot/tool documents (tables, arrays of tables, values)."""
    lines, tables = [], []
    for key, value in doc.items():
        if isinstance(value, dict):
            tables.append((f"[{key}]", value))
        elif isinstance(value, list) and value and all(isinstance(x, dict) for x in value):
            tables.extend((f"[[{key}]]", item) for item in value)
        else:
            lines.append(f"{key} = {_toml_value(value)}")
    for header, table in tables:
        lines.append(header)
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in table.items())
    return "\n".join(lines) + "\n"


def kuka_doc() -> dict:
    return tomllib.loads(ROBOT_FILE.read_text(encoding="utf-8"))


def _write(tmp_path, doc, name="robot.toml") -> Path:
    path = tmp_path / name
    path.write_text(dump_toml(doc), encoding="utf-8")
    return path


def test_dump_toml_round_trips_the_robot_file():
    assert tomllib.loads(dump_toml(kuka_doc())) == kuka_doc()


def test_kuka_file_values():
    robot = load_robot(ROBOT_FILE)
    assert robot.name == "KUKA KR 270 R2700 ultra"
    assert robot.joint_names == ("A1", "A2", "A3", "A4", "A5", "A6")
    np.testing.assert_allclose(np.rad2deg(robot.q_min), [-185, -140, -120, -350, -122.5, -350])
    np.testing.assert_allclose(np.rad2deg(robot.q_max), [185, -5, 155, 350, 122.5, 350])
    np.testing.assert_allclose(np.rad2deg(robot.qdot_max), [105, 101, 107, 122, 113, 175])
    np.testing.assert_allclose(robot.link_mass_kg, [395.72, 239.75, 178.30, 17.60, 57.93, 3.29])
    assert robot.link_com_mm.shape == (6, 3)
    # Table A1 numbers are kept as published; the frame mapping puts link 2's centre 431.54 mm
    # along the upper arm at the zero pose and link 1's 175.3 mm below the A2 axis height.
    np.testing.assert_allclose(robot.link_com_mm[1], [431.54, -235.73, -2.8])
    np.testing.assert_allclose(robot.link_com_mm[0], [-4.24, 3.06, -175.3])
    with pytest.raises(ValueError):
        robot.home[0] = 1.0  # the model is read-only


def test_end_effector_file():
    ee = load_end_effector(TOOL_FILE)
    assert ee.mass_kg == 40.2
    np.testing.assert_allclose(ee.com_mm, [-8.86, 12.26, 104.41])
    expected = np.eye(4)
    expected[:3, :3] = matrix_from_abc([0, 90, 0])
    expected[:3, 3] = [320, 0, 180]
    np.testing.assert_allclose(ee.T_flange_tcp, expected, atol=1e-15)
    np.testing.assert_allclose(ee.tool_data, [320, 0, 180, 0, 90, 0], atol=1e-12)
    # Tool axis = flange +x; at HOME the cutter points straight down.
    np.testing.assert_allclose(ee.T_flange_tcp[:3, 2], [1, 0, 0], atol=1e-15)
    home_tcp = tcp_pose(load_robot(ROBOT_FILE), ee, np.deg2rad([0, -90, 90, 0, 0, 0]))
    np.testing.assert_allclose(home_tcp[:3, 2], [0, 0, -1], atol=1e-15)


def _delete(doc, path):
    *parents, last = path
    node = doc
    for key in parents:
        node = node[key]
    del node[last]


def _set(doc, path, value):
    *parents, last = path
    node = doc
    for key in parents:
        node = node[key]
    node[last] = value


@pytest.mark.parametrize(
    ("path", "field"),
    [
        (("name",), "name"),
        (("chain",), "chain"),
        (("chain", "joint_axes"), "chain.joint_axes"),
        (("joints", "home_deg"), "joints.home_deg"),
        (("links", 2, "mass_kg"), "links[2].mass_kg"),
        (("links", 4, "com_frame_z"), "links[4].com_frame_z"),
        (("compliance", "s_e"), "compliance.s_e"),
        (("compliance", "torque_unit"), "compliance.torque_unit"),
    ],
)
def test_missing_field_is_a_one_line_input_error(tmp_path, path, field):
    doc = kuka_doc()
    _delete(doc, path)
    bad = _write(tmp_path, doc)
    with pytest.raises(InputError) as info:
        load_robot(bad)
    err = info.value
    assert err.path == str(bad)
    assert err.message == f"{field}: missing"
    assert "\n" not in str(err) and str(err).startswith(str(bad))


@pytest.mark.parametrize(
    ("path", "value", "field", "what"),
    [
        (
            ("chain", "joint_origins_mm", 1, 0),
            "350",
            "chain.joint_origins_mm[1][0]",
            "expected a number",
        ),
        (("joints", "max_speed_deg_s", 2), True, "joints.max_speed_deg_s[2]", "expected a number"),
        (("links", 0, "mass_kg"), "heavy", "links[0].mass_kg", "expected a number"),
        (("compliance", "s_min"), [0.0, 1.0], "compliance.s_min", "expected 6 numbers, got 2"),
        (
            ("chain", "joint_axes", 0),
            [0.0, 0.0],
            "chain.joint_axes[0]",
            "expected 3 numbers, got 2",
        ),
        (("chain", "joint_axes", 0), [0.0, 0.0, -2.0], "chain.joint_axes[0]", "not a unit vector"),
        (
            ("chain", "flange_rotation"),
            [[1.0, 0.0, 0.0]] * 3,
            "chain.flange_rotation",
            "not a proper rotation",
        ),
        (("joints", "home_deg", 1), 0.0, "joints.home_deg[1]", "outside the joint limits"),
        (("joints", "min_deg", 0), 200.0, "joints.min_deg[0]", "must be below"),
        (
            ("compliance", "deflection_unit"),
            "arcsec",
            "compliance.deflection_unit",
            "expected one of",
        ),
        (("links",), [], "links", "expected 6 [[links]] tables"),
        (("joints", "names"), ["A1"], "joints.names", "expected a list of 6 strings"),
    ],
)
def test_bad_field_is_a_one_line_input_error(tmp_path, path, value, field, what):
    doc = kuka_doc()
    _set(doc, path, value)
    bad = _write(tmp_path, doc)
    with pytest.raises(InputError) as info:
        load_robot(bad)
    assert info.value.path == str(bad)
    assert info.value.message.startswith(f"{field}: {what}")
    assert "\n" not in str(info.value)


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(InputError, match="cannot read the file") as info:
        load_robot(tmp_path / "nope.toml")
    assert info.value.path == str(tmp_path / "nope.toml")
    broken = tmp_path / "broken.toml"
    broken.write_text("name = [1, 2\n", encoding="utf-8")
    with pytest.raises(InputError, match="not valid TOML") as info:
        load_robot(broken)
    assert "\n" not in str(info.value)
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00name")
    with pytest.raises(InputError, match="not UTF-8"):
        load_end_effector(binary)


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("mass_kg",), "40", "mass_kg: expected a number"),
        (("com_mm",), [1.0, 2.0], "com_mm: expected 3 numbers, got 2"),
        (("tcp", "b"), None, "tcp.b: missing"),
        (("mass_kg",), -1.0, "mass_kg: must not be negative"),
    ],
)
def test_bad_end_effector_file(tmp_path, path, value, field):
    doc = tomllib.loads(TOOL_FILE.read_text(encoding="utf-8"))
    if value is None:
        _delete(doc, path)
    else:
        _set(doc, path, value)
    bad = _write(tmp_path, doc, "tool.toml")
    with pytest.raises(InputError) as info:
        load_end_effector(bad)
    assert info.value.message.startswith(field)
    assert info.value.path == str(bad)


def test_error_line_and_exit_code_in_a_subprocess(tmp_path):
    doc = kuka_doc()
    _set(doc, ("links", 3, "com_mm", 1), "zero")
    bad = _write(tmp_path, doc)
    code = (
        "import sys\n"
        "from rmp.console import print_error\n"
        "from rmp.errors import RmpError\n"
        "from rmp.resource import load_robot\n"
        "try:\n"
        "    load_robot(sys.argv[1])\n"
        "except RmpError as exc:\n"
        "    print_error(exc.one_line())\n"
        "    sys.exit(exc.exit_code)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code, str(bad)], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2
    assert (
        proc.stderr
        == f"error: {bad}: links[3].com_mm[1]: expected a number, got the string 'zero'\n"
    )


# --------------------------------------------------------------------------------------------
# A second robot needs a file only: the IK is derived from the chain.


def other_robot_doc(variant: str) -> dict:
    """An ABB-like arm (zero pose: upper arm up, forearm forward), axes z, y, y, x, y, x."""
    doc = kuka_doc()
    doc["name"] = f"test arm ({variant})"
    origins = [
        [0.0, 0.0, 400.0],
        [320.0, 0.0, 380.0],
        [0.0, 0.0, 1125.0],
        [600.0, 0.0, 200.0],
        [542.5, 0.0, 0.0],
        [200.0, 0.0, 0.0],
    ]
    axes = [
        [0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
    ]
    if variant == "lateral offset":
        origins[1][1] = 60.0  # the arm plane is 60 mm beside axis 1
        origins[3][1] = -25.0
    elif variant == "anti-parallel wrist":
        axes[5] = [-1.0, 0.0, 0.0]
        axes[3] = [1.0, 0.0, 0.0]
    elif variant == "bent wrist":
        origins[5] = [0.0, 0.0, 200.0]  # axis 6 points up at the zero pose
        axes[5] = [0.0, 0.0, 1.0]
    doc["chain"]["joint_origins_mm"] = origins
    doc["chain"]["joint_axes"] = axes
    doc["joints"]["min_deg"] = [-180.0] * 6
    doc["joints"]["max_deg"] = [180.0] * 6
    doc["joints"]["home_deg"] = [0.0] * 6
    return doc


@pytest.mark.parametrize(
    "variant", ["plain", "lateral offset", "anti-parallel wrist", "bent wrist"]
)
def test_second_robot_added_by_a_file_alone(tmp_path, variant):
    robot = load_robot(_write(tmp_path, other_robot_doc(variant)))
    rng = np.random.default_rng(50)
    q = rng.uniform(-np.pi, np.pi, size=(2000, 6))
    poses = forward_kinematics(robot, q)
    s, _ = status_turn(robot, q)
    q_all, ok = inverse_kinematics(robot, poses)
    own = q_all[np.arange(len(q)), s]
    assert ok[np.arange(len(q)), s].all()
    # Away from the wrist and elbow singularities the own branch reproduces q exactly.
    regular = (np.abs(np.sin(q[:, 4] + robot.arm.phi_wrist)) > 0.02) & (
        np.abs(np.sin(q[:, 2] - robot.arm.q3_stretched)) > 0.02
    )
    assert np.abs(wrap_angle(own - q))[regular].max() < 1e-8
    fk = forward_kinematics(robot, np.where(ok[..., None], q_all, 0.0))
    assert np.abs(fk - poses[:, None])[ok].max() < 1e-8
    s_all, _ = status_turn(robot, np.where(ok[..., None], q_all, 0.0))
    same = s_all == np.broadcast_to(np.arange(8), ok.shape)
    assert same[ok & regular[:, None]].all()


@pytest.mark.parametrize("variant", ["lateral offset", "anti-parallel wrist", "bent wrist"])
def test_second_robot_statics_and_deviation_use_its_own_chain(tmp_path, variant):
    robot = load_robot(_write(tmp_path, other_robot_doc(variant)))
    q = np.random.default_rng(51).uniform(-np.pi, np.pi, size=(30, 6))
    dq = np.random.default_rng(52).normal(scale=1e-3, size=q.shape)
    expected = forward_kinematics(robot, q + dq)[:, :3, 3] - forward_kinematics(robot, q)[:, :3, 3]
    np.testing.assert_allclose(tcp_deviation(robot, None, q, dq), expected, atol=1e-9)
    g = np.array([0.0, 0.0, -9810.0])
    tau = joint_torques(robot, None, q, g, np.zeros(3))
    h = 1e-5

    def potential(qq):
        return -np.einsum("nlk,k,l->n", link_com_positions(robot, qq), g, robot.link_mass_kg) * 1e-3

    grad = np.stack(
        [
            (potential(q + h * np.eye(6)[i]) - potential(q - h * np.eye(6)[i])) / (2 * h)
            for i in range(6)
        ],
        axis=1,
    )
    np.testing.assert_allclose(tau, -grad, atol=1e-7 * np.abs(tau).max())


@pytest.mark.parametrize(
    ("change", "reason"),
    [
        (
            lambda d: d["chain"]["joint_axes"].__setitem__(2, [0.0, 0.0, 1.0]),
            "axis 3 is not parallel to axis 2",
        ),
        (
            lambda d: d["chain"]["joint_axes"].__setitem__(1, [0.0, 0.0, -1.0]),
            "axis 2 is not perpendicular to axis 1",
        ),
        (
            lambda d: d["chain"]["joint_origins_mm"].__setitem__(4, [0.0, 0.0, 30.0]),
            "axes 4 and 5 do not intersect",
        ),
        (
            lambda d: d["chain"]["joint_origins_mm"].__setitem__(5, [240.0, 20.0, 0.0]),
            "axis 6 does not pass",
        ),
        (
            lambda d: d["chain"]["joint_axes"].__setitem__(4, [-1.0, 0.0, 0.0]),
            "axis 5 is not perpendicular to axis 4",
        ),
    ],
)
def test_chain_that_is_not_opw_type_is_rejected(tmp_path, change, reason):
    doc = copy.deepcopy(kuka_doc())
    change(doc)
    bad = _write(tmp_path, doc)
    with pytest.raises(InputError) as info:
        load_robot(bad)
    assert info.value.path == str(bad)
    assert info.value.message.startswith(f"chain: {reason}")
