"""Milling force: the paper's §6.2 numbers and the mean force vector with pinned signs."""

import numpy as np
import pytest

from rmp.process import (
    Material,
    build_process_model,
    engagement_angle_deg,
    engagement_arc_rad,
    feed_per_tooth,
    kienzle_kc,
    mean_chip_thickness,
    mean_force_vector,
    tangential_force,
    tooth_force,
)
from rmp.process.listing import GeoParameter, Parameter, ProcessDescription

ST44 = Material("St 44 / S275JR", 1780.0, 0.17, 0.35, 0.20, "table", True)


def _desc(n=1000, vf=300, ap=1, z=4, d=8, ae=None, mode="climb", y=0.0, a_nom=0.0):
    params = {
        "SpindleSpeed": Parameter("SpindleSpeed", n, "1/min"),
        "FeedRate": Parameter("FeedRate", vf, "mm/min"),
        "DeepCut": Parameter("DeepCut", ap, "mm"),
        "NrToolTeeth": Parameter("NrToolTeeth", z, ""),
        "ToolDiameter": Parameter("ToolDiameter", d, "mm"),
    }
    if ae is not None:
        params["RadialEngagement"] = Parameter("RadialEngagement", ae, "mm")
    frame = {a: GeoParameter(a, "Fixed", 0.0) for a in "XZBC"}
    frame["Y"] = GeoParameter("Y", "Fixed", y)
    frame["A"] = GeoParameter("A", "Range", a_nom, -180.0, 180.0)
    return ProcessDescription("Milling", "Edge", mode, params, frame)


def test_paper_section_6_2_numbers():
    # ST-37 block, D8 four-tooth slot drill, 1000 1/min, 0.005 m/s = 300 mm/min, 1 mm deep slot
    f_z = feed_per_tooth(300.0, 1000.0, 4)
    assert f_z == pytest.approx(0.075)
    assert engagement_angle_deg(8.0, 8.0) == pytest.approx(180.0)
    h_m = mean_chip_thickness(f_z, 8.0, 8.0)
    assert h_m == pytest.approx(0.0477, abs=5e-5)
    k_c = kienzle_kc(h_m, 1780.0, 0.17)
    assert k_c == pytest.approx(2985, rel=2e-3)
    F = tangential_force(1.0, h_m, k_c)
    print(f"paper 6.2: f_z {f_z:.4f} mm, h_m {h_m:.4f} mm, k_c {k_c:.1f} N/mm2, F {F:.2f} N")
    assert F == pytest.approx(142.5, abs=1.0)

    p = build_process_model(_desc(), ST44)
    assert p.force_N == pytest.approx(142.5, abs=1.0)
    assert p.engaged_teeth == pytest.approx(2.0)  # "2 edges engaged on average"
    assert p.cutting_power_W == pytest.approx(119, abs=1.0)
    assert p.mode == "slot" and p.radial_engagement_mm == 8.0


def test_mean_chip_thickness_is_the_mean_of_fz_sin_over_the_arc():
    # independent: h(φ) = f_z sin φ over the engagement, averaged numerically
    for ae in (0.5, 2.0, 4.0, 6.5, 8.0):
        dphi = np.radians(engagement_angle_deg(ae, 8.0))
        phi = np.linspace(0, dphi, 200001)
        assert mean_chip_thickness(0.1, ae, 8.0) == pytest.approx(
            np.mean(0.1 * np.sin(phi)), rel=1e-5
        )


def _numeric_mean(teeth, a_p, f_z, Kt, Kr, Ka, t1, t2, steps=20000):
    """Independent: rotate the cutter through one revolution and average the summed forces."""
    rot = np.linspace(0, 2 * np.pi, steps, endpoint=False)
    th = (rot[:, None] + 2 * np.pi * np.arange(teeth) / teeth + np.pi) % (2 * np.pi) - np.pi
    inside = (th >= t1) & (th <= t2)
    F = tooth_force(th, a_p, f_z, Kt, Kr, Ka) * inside[..., None]
    return F.sum(axis=1).mean(axis=0)


@pytest.mark.parametrize(
    "ae, mode",
    [(8.0, "slot"), (1.0, "climb"), (3.0, "climb"), (1.0, "conventional"), (6.0, "conventional")],
)
def test_closed_form_mean_equals_a_simulated_revolution(ae, mode):
    t1, t2 = (-np.pi / 2, np.pi / 2) if mode == "slot" else engagement_arc_rad(ae, 8.0, mode)
    args = (4, 2.0, 0.05, 2000.0, 700.0, 400.0)
    np.testing.assert_allclose(
        mean_force_vector(*args, t1, t2), _numeric_mean(*args, t1, t2), rtol=2e-3, atol=1e-2
    )


def test_slot_formula_of_the_mechanistic_model():
    N, a, fz, Kt, Kr, Ka = 4, 1.0, 0.075, 2985.0, 0.35 * 2985, 0.2 * 2985
    F = mean_force_vector(N, a, fz, Kt, Kr, Ka, -np.pi / 2, np.pi / 2)
    np.testing.assert_allclose(
        F, [-N * a * fz * Kr / 4, -N * a * fz * Kt / 4, N * a * fz * Ka / np.pi]
    )


def test_signs_against_a_spinning_cutter_in_the_world():
    """Pin the conventions with an explicit world picture (paper square, edge A-B).

    Feed +X, tool axis (process z) pointing down (-Z), spindle clockwise seen from above: the
    angular velocity points down, so the front tooth (at +X) moves towards -Y and the workpiece
    pushes it (and the tool) towards +Y; the feed is resisted (-X); a right-hand helix pulls the
    cutter down into the work (-Z).
    """
    p = build_process_model(_desc(), ST44)
    R = np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1]])  # x feed, y = z × x, z tool axis
    F_world = R @ p.force_vector_N
    assert F_world[0] < 0 and F_world[1] > 0 and F_world[2] < 0
    omega = np.array([0, 0, -1.0])
    v_front = np.cross(omega, [1, 0, 0])
    np.testing.assert_allclose(v_front, [0, -1, 0])
    # the y (side) force is the tangential resistance at the front of the cutter
    assert F_world[1] == pytest.approx(4 * 1.0 * 0.075 * p.kc_N_mm2 / 4)


def test_light_cuts_push_the_tool_away_from_the_wall_and_climb_pulls_along():
    # climb: material on +y, tool pushed to -y and pulled along the feed (+x)
    climb = build_process_model(_desc(ae=0.5, mode="climb", y=-4.0), ST44)
    assert climb.force_vector_N[1] < 0 and climb.force_vector_N[0] > 0
    # conventional: material on -y, tool pushed to +y and held back (-x)
    conv = build_process_model(_desc(ae=0.5, mode="conventional", y=4.0), ST44)
    assert conv.force_vector_N[1] > 0 and conv.force_vector_N[0] < 0
    assert climb.force_N == pytest.approx(conv.force_N)  # the paper's scalar does not care
    assert not climb.warnings and not conv.warnings
    # the Y offset on the wrong side for the stated mode is reported
    wrong = build_process_model(_desc(ae=0.5, mode="climb", y=4.0), ST44)
    assert any("conventional milling" in w for w in wrong.warnings)


def test_cutter_defaults_and_bad_engagement():
    d = _desc()
    del d.parameters["ToolDiameter"]
    p = build_process_model(d, ST44, cutter_diameter_mm=8.0)
    assert p.tool_diameter_mm == 8.0 and any("tool's cutter" in w for w in p.warnings)
    from rmp.errors import InputError

    with pytest.raises(InputError, match="ToolDiameter is missing"):
        build_process_model(d, ST44)
    with pytest.raises(InputError, match="exceeds the tool diameter"):
        build_process_model(_desc(ae=9.0), ST44)
    p = build_process_model(_desc(d=10), ST44, cutter_diameter_mm=8.0)
    assert any("differs from the tool's cutter" in w for w in p.warnings)


def test_tooth_force_from_the_spindle_rotation():
    """Per tooth, built from vectors: ω = +z (clockwise seen from the spindle, z into the work),
    v = ω × r, h = f_z·(x·r̂) in the cut, force = a·h·(−K_t·v̂ − K_r·r̂ + K_a·z)."""
    rng = np.random.default_rng(5)
    th = rng.uniform(-np.pi, np.pi, 50)
    a, fz, Kt, Kr, Ka = 1.5, 0.08, 1900.0, 600.0, 300.0
    got = tooth_force(th, a, fz, Kt, Kr, Ka)
    z = np.array([0.0, 0.0, 1.0])
    for t, F in zip(th, got, strict=True):
        r = np.array([np.cos(t), np.sin(t), 0.0])
        v = np.cross(z, r)
        h = max(fz * r[0], 0.0)
        np.testing.assert_allclose(F, a * h * (-Kt * v - Kr * r + Ka * z), atol=1e-9)
