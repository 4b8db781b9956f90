"""Eq. 2 process frames and the materials table."""

import numpy as np
import pytest
from conftest import CELLS

from rmp.errors import InputError
from rmp.process import build_process_model, find_material, load_materials, read_process_xml
from rmp.resource import matrix_from_abc


def _model(tmp_path, a_nom=0.0, offset=(0.0, 0.0, 0.0), b=0.0, c=0.0, lo=-180, hi=180):
    x, y, z = offset
    text = f"""<Process name="Milling" type="Edge">
<Parameter name="SpindleSpeed" unit="1/min" default="1000"/>
<Parameter name="FeedRate" unit="mm/min" default="300"/>
<Parameter name="DeepCut" unit="mm" default="1"/>
<Parameter name="NrToolTeeth" unit="" default="4"/>
<Parameter name="ToolDiameter" unit="mm" default="8"/>
<ProcessFrameConstraints>
<GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="{x}"/>
<GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="{y}"/>
<GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" value="{z}"/>
<GeoParameter name="A_FrameConstraint" unit="degree" type="Range" min="{lo}" max="{hi}"
  value="{a_nom}"/>
<GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="{b}"/>
<GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="{c}"/>
</ProcessFrameConstraints></Process>"""
    f = tmp_path / "p.xml"
    f.write_text(text)
    mats = load_materials(CELLS / "materials.toml")
    return build_process_model(read_process_xml(f), find_material(mats, "st 44 / s275jr", None))


def test_listing1_frames_are_a_pure_rotation_about_the_tool_axis(tmp_path):
    p = _model(tmp_path)
    assert (p.dalpha_min_deg, p.dalpha_max_deg) == (-180, 180)
    da = np.array([-180.0, -90.0, 0.0, 30.0, 180.0])
    T = p.frames(da)
    assert T.shape == (5, 4, 4)
    np.testing.assert_allclose(T[:, :3, 3], 0.0)
    np.testing.assert_allclose(T[:, :3, 2], np.tile([0, 0, 1.0], (5, 1)), atol=1e-12)
    ang = np.degrees(np.arctan2(T[:, 1, 0], T[:, 0, 0]))
    np.testing.assert_allclose(np.cos(np.radians(ang - da)), 1.0, atol=1e-12)
    np.testing.assert_allclose(p.frames(0.0), np.eye(4), atol=1e-12)


def test_eq2_with_fixed_values_uses_kuka_euler(tmp_path):
    p = _model(tmp_path, a_nom=10.0, offset=(1.0, -4.0, 0.5), b=5.0, c=-3.0, lo=-90, hi=45)
    assert (p.dalpha_min_deg, p.dalpha_max_deg) == (-90, 45)
    np.testing.assert_allclose(p.offset_mm, [1, -4, 0.5])
    np.testing.assert_allclose(p.offset_abc_deg, [10, 5, -3])
    da = np.linspace(-90, 45, 4).reshape(2, 2)
    T = p.frames(da)
    assert T.shape == (2, 2, 4, 4)
    for i in range(2):
        for j in range(2):
            np.testing.assert_allclose(
                T[i, j, :3, :3], matrix_from_abc([10 + da[i, j], 5.0, -3.0]), atol=1e-12
            )
            np.testing.assert_allclose(T[i, j, :3, 3], [1, -4, 0.5])


def test_materials_table_is_complete_and_sourced():
    mats = load_materials(CELLS / "materials.toml")
    names = {m.name for m in mats.values()}
    assert {
        "St 44 / S275JR",
        "mild steel",
        "C45 annealed",
        "42CrMo4",
        "grey cast iron",
        "soft wrought aluminium",
        "6061-T6",
    } <= names
    expect = {
        "St 44 / S275JR": (1780, 0.17),
        "mild steel": (1800, 0.20),
        "C45 annealed": (1500, 0.22),
        "42CrMo4": (2500, 0.26),
        "grey cast iron": (1050, 0.23),
        "soft wrought aluminium": (470, 0.27),
        "6061-T6": (800, 0.25),
    }
    for name, (kc, mc) in expect.items():
        m = find_material(mats, name, None)
        assert (m.kc11_N_mm2, m.mc) == (kc, mc)
        assert m.source.strip() and isinstance(m.assumption, bool)
        assert 0 < m.kr_kt < 1 and 0 < m.ka_kt < 1
    assert find_material(mats, "  s275jr ", None).name == "St 44 / S275JR"
    with pytest.raises(InputError, match="unknown material 'unobtainium'"):
        find_material(mats, "unobtainium", "job.aml")


@pytest.mark.parametrize(
    "text, words",
    [
        ("[[material]]\nname = 'x'\nsource = 's'\n", "must be a number"),
        (
            "[[material]]\nname='a'\nkc11_N_mm2='hard'\nmc=0.2\nkr_kt=0.3\nka_kt=0.1\nsource='s'\n",
            "must be a number",
        ),
        ("[[material]\n", "malformed TOML"),
        ("title = 'no materials'\n", "no [[material]]"),
        ("[[material]]\nname='a'\nkc11_N_mm2=1\nmc=0.2\nkr_kt=0.3\nka_kt=0.1\n", "no source"),
        (
            "[[material]]\nname='a'\nkc11_N_mm2=-5\nmc=0.2\nkr_kt=0.3\nka_kt=0.1\nsource='s'\n",
            "outside",
        ),
        (
            "[[material]]\nname='a'\nkc11_N_mm2=1000\nmc=0.2\nkr_kt=0.3\nka_kt=0.1\nsource='s'\n"
            "colour='red'\n",
            "unknown key",
        ),
        (
            "[[material]]\nname='a'\nkc11_N_mm2=1000\nmc=0.2\nkr_kt=0.3\nka_kt=0.1\nsource='s'\n"
            "[[material]]\nname='A'\nkc11_N_mm2=1000\nmc=0.2\nkr_kt=0.3\nka_kt=0.1\nsource='s'\n",
            "used twice",
        ),
    ],
)
def test_bad_materials_files(tmp_path, text, words):
    f = tmp_path / "materials.toml"
    f.write_text(text)
    with pytest.raises(InputError) as exc:
        load_materials(f)
    assert words in exc.value.message and exc.value.path == str(f)
