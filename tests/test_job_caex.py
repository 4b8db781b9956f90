"""CAEX attribute reading: units, the Frame rotation order, numbers, booleans."""

import numpy as np
import pytest

from rmp.errors import InputError
from rmp.io import caex
from rmp.io.safexml import parse_xml_bytes
from rmp.job import frame_pose
from rmp.resource import invert_pose, matrix_from_abc, pose_from_xyzabc

NS = 'xmlns="http://www.dke.de/CAEX"'


def _ie(body: str):
    return parse_xml_bytes(f'<InternalElement {NS} Name="W">{body}</InternalElement>'.encode())


def _frame(**kw):
    units = {"x": "mm", "y": "mm", "z": "mm", "rx": "deg", "ry": "deg", "rz": "deg"}
    subs = "".join(
        f'<Attribute Name="{k}" Unit="{kw.get(k + "_unit", units[k])}"><Value>{v}</Value>'
        "</Attribute>"
        for k, v in kw.items()
        if not k.endswith("_unit")
    )
    return frame_pose(_ie(f'<Attribute Name="Frame">{subs}</Attribute>'), "j.aml")


def test_frame_rotation_order_is_rz_ry_rx_extrinsic_xyz():
    # rx = 90 alone maps y -> z
    R = _frame(rx=90)[:3, :3]
    np.testing.assert_allclose(R @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    # rx = 90 then rz = 90 (fixed axes): x -> x -> y; y -> z -> z; z -> -y -> x
    R = _frame(rx=90, rz=90)[:3, :3]
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(R @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(R @ [0, 0, 1], [1, 0, 0], atol=1e-12)
    # ry = 90: z -> x
    np.testing.assert_allclose(_frame(ry=90)[:3, :3] @ [0, 0, 1], [1, 0, 0], atol=1e-12)


def test_frame_rotation_matches_kuka_abc_of_the_resource_model():
    rng = np.random.default_rng(3)
    for rx, ry, rz in rng.uniform(-180, 180, (20, 3)):
        T = _frame(rx=rx, ry=ry, rz=rz)
        np.testing.assert_allclose(T[:3, :3], matrix_from_abc([rz, ry, rx]), atol=1e-12)
        # product of elementary rotations, applied x first
        cx, sx = np.cos(np.radians(rx)), np.sin(np.radians(rx))
        cy, sy = np.cos(np.radians(ry)), np.sin(np.radians(ry))
        cz, sz = np.cos(np.radians(rz)), np.sin(np.radians(rz))
        Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        np.testing.assert_allclose(T[:3, :3], Rz @ Ry @ Rx, atol=1e-12)


def test_frame_values_and_inverse():
    assert caex.frame_values(_ie(""), "j.aml") is None
    T = _frame(x=10, y=-20, z=30, rx=5, ry=6, rz=7)
    np.testing.assert_allclose(T, pose_from_xyzabc([10, -20, 30, 7, 6, 5]), atol=1e-12)
    np.testing.assert_allclose(invert_pose(T) @ T, np.eye(4), atol=1e-12)


def test_frame_units_are_read_from_each_attribute():
    T = _frame(x=1.5, x_unit="m", y=25, y_unit="cm", z=2, z_unit="in", rz=np.pi / 2, rz_unit="rad")
    np.testing.assert_allclose(T[:3, 3], [1500, 250, 50.8])
    np.testing.assert_allclose(T[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    T2 = _frame(rz=90, rz_unit="degree")
    np.testing.assert_allclose(T2[:3, :3], T[:3, :3], atol=1e-12)
    np.testing.assert_allclose(T2[:3, 3], 0.0)


@pytest.mark.parametrize(
    "body, words",
    [
        ('<Attribute Name="x"><Value>1</Value></Attribute>', "no Unit"),
        ('<Attribute Name="x" Unit="furlong"><Value>1</Value></Attribute>', "unknown length unit"),
        ('<Attribute Name="rz" Unit="mm"><Value>1</Value></Attribute>', "unknown angle unit"),
        ('<Attribute Name="x" Unit="mm"><Value>1,5</Value></Attribute>', "not a number"),
        ('<Attribute Name="x" Unit="mm"><Value>nan</Value></Attribute>', "not a number"),
        ('<Attribute Name="x" Unit="mm"><Value>1e999</Value></Attribute>', "not a finite"),
        ('<Attribute Name="x" Unit="mm"></Attribute>', "no Value"),
        ('<Attribute Name="w" Unit="mm"><Value>1</Value></Attribute>', "unknown component"),
    ],
)
def test_bad_frame_components(body, words):
    with pytest.raises(InputError) as exc:
        caex.frame_values(_ie(f'<Attribute Name="Frame">{body}</Attribute>'), "j.aml")
    assert words in exc.value.message and exc.value.path == "j.aml"


def test_duplicate_attribute_and_booleans():
    el = _ie(
        '<Attribute Name="a"><Value>1</Value></Attribute>'
        '<Attribute Name="a"><Value>2</Value></Attribute>'
    )
    with pytest.raises(InputError, match="2 times"):
        caex.attr_str(el, "a", "j.aml")
    el = _ie(
        '<Attribute Name="r"><Value>true</Value></Attribute>'
        '<Attribute Name="s"><Value>0</Value></Attribute>'
        '<Attribute Name="t"><Value>yes</Value></Attribute>'
    )
    assert caex.attr_bool(el, "r", None) is True
    assert caex.attr_bool(el, "s", None) is False
    assert caex.attr_bool(el, "missing", None) is False
    with pytest.raises(InputError, match="not a boolean"):
        caex.attr_bool(el, "t", None)


def test_roles_use_the_last_path_segment():
    el = _ie(
        '<RoleRequirements RefBaseRoleClassPath="AutomationMLBaseRoleClassLib/'
        'AutomationMLBaseRole/Product"/>'
    )
    assert caex.role_names(el) == {"Product"}
