"""Joint compliance, Eq. 6 (Tables 1, 2): published piecewise model, breakpoints and units."""

import math
import tomllib

import numpy as np
import pytest
from conftest import ROBOT_FILE

from rmp.resource import breakpoint_jumps_deg, deflection_deg, joint_deflection, load_robot

# Tables 1 and 2 of the paper, typed in again here (independent of the robot file).
TABLE_1 = {
    # joint: S_a, S_b, S_c, S_d, S_e, S_f, S_g, S_h
    1: (5.88e-09, 1.31e-03, 5.71e-09, -1.41e-03, -1.33e-18, 5.03e-16, 3.13e-08, -4.68e-05),
    2: (1.06e-08, -1.55e-03, 1.23e-08, 1.00e-03, 6.82e-21, -1.10e-14, 1.23e-08, 1e-03),
    3: (1.37e-08, 9.47e-04, 1.70e-08, -4.04e-03, -2.59e-20, -4.09e-14, 6.32e-09, 5.89e-04),
    4: (6.77e-08, -6.13e-03, 7.14e-08, -2.10e-03, 8.04e-18, -1.84e-14, 9.19e-09, -4.16e-03),
    5: (4.27e-08, 5.01e-04, 5.92e-08, 2.01e-03, 1.40e-19, -2.24e-14, 4.29e-08, 5.58e-04),
    6: (1.74e-07, -2.64e-03, 1.23e-07, 7.74e-06, 6.28e-17, 5.22e-12, 1.74e-07, -2.64e-03),
}
TABLE_2 = {
    1: (-0.8e5, 0.8e5),
    2: (0.0, 1e6),
    3: (-9e5, -1e5),
    4: (-5e4, 5e4),
    5: (-1.5e5, 1e5),
    6: (-0.5e5, 0.0),
}


def reference_deflection_deg(joint: int, tau: float) -> float:
    """Eq. 6 for one joint and one torque (N·mm -> deg), written as printed in the paper."""
    s_a, s_b, s_c, s_d, s_e, s_f, s_g, s_h = TABLE_1[joint]
    s_min, s_max = TABLE_2[joint]
    if tau < s_min:
        return s_c * tau + s_d
    if tau <= s_max:
        return s_e * tau**3 + s_f * tau**2 + s_g * tau + s_h
    return s_a * tau + s_b


@pytest.fixture(scope="module")
def compliance():
    return load_robot(ROBOT_FILE).compliance


def test_file_holds_the_published_tables(compliance):
    for j in range(1, 7):
        got = [
            getattr(compliance, k)[j - 1]
            for k in ("s_a", "s_b", "s_c", "s_d", "s_e", "s_f", "s_g", "s_h")
        ]
        assert got == list(TABLE_1[j])
        assert (compliance.s_min[j - 1], compliance.s_max[j - 1]) == TABLE_2[j]


def test_vectorised_model_equals_scalar_reference(compliance):
    rng = np.random.default_rng(30)
    # Torques across all three pieces of every joint, plus the breakpoints themselves.
    tau = rng.uniform(-3e6, 3e6, size=(400, 6))
    tau[:200] = rng.uniform(-2e5, 2e5, size=(200, 6))
    tau[0] = compliance.s_min
    tau[1] = compliance.s_max
    tau[2] = np.nextafter(compliance.s_min, -np.inf)
    tau[3] = np.nextafter(compliance.s_max, np.inf)
    tau[4] = 0.0
    got = deflection_deg(compliance, tau)
    ref = np.array([[reference_deflection_deg(j + 1, t) for j, t in enumerate(row)] for row in tau])
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(
        joint_deflection(compliance, tau), np.deg2rad(ref), rtol=1e-12, atol=1e-20
    )


def test_breakpoint_jumps_are_printed_and_small(compliance):
    jumps = breakpoint_jumps_deg(compliance)
    print("\nEq. 6 jumps at the breakpoints (deg):  joint  at S_min      at S_max")
    for j in range(6):
        print(f"{'':38s}{j + 1:5d}  {jumps[j, 0]:+.3e}  {jumps[j, 1]:+.3e}")
    # Independent evaluation from the tables.
    for j in range(1, 7):
        s_min, s_max = TABLE_2[j]
        low = reference_deflection_deg(j, np.nextafter(s_min, -np.inf))
        mid_lo, mid_hi = reference_deflection_deg(j, s_min), reference_deflection_deg(j, s_max)
        high = reference_deflection_deg(j, np.nextafter(s_max, np.inf))
        assert jumps[j - 1, 0] == pytest.approx(mid_lo - low, abs=1e-12)
        assert jumps[j - 1, 1] == pytest.approx(high - mid_hi, abs=1e-12)
    # As published the pieces meet to within 1e-4 deg: below 5 µm at 2.5 m reach, so the
    # model is used without a continuity correction (docs/robot-model.md).
    assert np.abs(jumps).max() < 1e-4
    # Joint 2 has the largest one (7e-5 deg at S_max = 1e6 N·mm).
    assert np.unravel_index(np.abs(jumps).argmax(), jumps.shape) == (1, 1)


def test_units_make_plausible_joint_stiffnesses(compliance):
    # deg per N·mm -> N·m per rad: stiffness = 1 / slope, 1 N·m = 1000 N·mm, 1 rad = 57.3°.
    # Read as N·mm and degrees the slopes give 4.7e5..1.0e7 N·m/rad (order 1e5..1e7, typical of
    # a 270 kg robot); read as N·m or as radians they would be 1000× or 57× softer.
    for slope in ("s_a", "s_c"):
        k = 1.0 / (getattr(compliance, slope) * 1000.0 / (180.0 / math.pi))
        print(f"joint stiffness from {slope} (N·m/rad): " + ", ".join(f"{v:.2e}" for v in k))
        assert np.all((k > 1e5) & (k < 2e7)), k


def test_file_in_newton_metres_and_radians_gives_the_same_model(tmp_path, compliance):
    text = ROBOT_FILE.read_text(encoding="utf-8")
    doc = tomllib.loads(text)
    c = doc["compliance"]
    kd = math.pi / 180.0  # deg -> rad
    converted = {
        "s_a": [v * 1e3 * kd for v in c["s_a"]],
        "s_b": [v * kd for v in c["s_b"]],
        "s_c": [v * 1e3 * kd for v in c["s_c"]],
        "s_d": [v * kd for v in c["s_d"]],
        "s_e": [v * 1e9 * kd for v in c["s_e"]],
        "s_f": [v * 1e6 * kd for v in c["s_f"]],
        "s_g": [v * 1e3 * kd for v in c["s_g"]],
        "s_h": [v * kd for v in c["s_h"]],
        "s_min": [v * 1e-3 for v in c["s_min"]],
        "s_max": [v * 1e-3 for v in c["s_max"]],
    }
    head, _, _ = text.partition("[compliance]")
    lines = ["[compliance]", 'torque_unit = "N*m"', 'deflection_unit = "rad"']
    lines += [f"{k} = [{', '.join(repr(float(x)) for x in v)}]" for k, v in converted.items()]
    path = tmp_path / "si.toml"
    path.write_text(head + "\n".join(lines) + "\n", encoding="utf-8")
    other = load_robot(path).compliance
    tau = np.random.default_rng(31).uniform(-2e6, 2e6, size=(300, 6))
    tau[:5] = [
        compliance.s_min * 0.5,
        compliance.s_max * 1.5,
        np.zeros(6),
        compliance.s_min * 2,
        compliance.s_max * 0.9,
    ]
    np.testing.assert_allclose(
        deflection_deg(other, tau), deflection_deg(compliance, tau), rtol=1e-12, atol=1e-18
    )
