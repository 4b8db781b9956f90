"""The process XML of Listing 1: structure, units, warnings and every kind of bad value."""

import numpy as np
import pytest

from rmp.errors import InputError
from rmp.process import read_process_xml

LISTING1 = """<Process name="Milling" type="Edge">
<Parameter name="SpindleSpeed" unit="1/min" min="5000" max="15000" default="10000"/>
<Parameter name="FeedRate" unit="mm/min" min="500" max="1500" default="1000"/>
<Parameter name="DeepCut" unit="mm/min" default="1"/>
<Parameter name="NrToolTeeth" unit="mm/min" default="4"/>
<ProcessFrameConstraints>
<GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="0"/>
<GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="0"/>
<GeoParameter name="Z_FrameConstraint" unit="mm" type="Fixed" min="0" max="0" value="0"/>
<GeoParameter name="A_FrameConstraint" unit="degree" type="Range" min="-180" max="180" value="0"/>
<GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="0"/>
<GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="0"/>
</ProcessFrameConstraints>
</Process>
"""


def _write(tmp_path, text):
    f = tmp_path / "process.xml"
    f.write_text(text, encoding="utf-8")
    return f


def test_listing1_verbatim(tmp_path):
    d = read_process_xml(_write(tmp_path, LISTING1))
    assert d.name == "Milling" and d.type == "Edge" and d.mode == "climb"
    assert d.value("SpindleSpeed") == 10000 and d.value("FeedRate") == 1000
    assert d.value("DeepCut") == 1 and d.value("NrToolTeeth") == 4
    assert d.parameters["SpindleSpeed"].min == 5000 and d.parameters["SpindleSpeed"].max == 15000
    assert d.frame["A"].type == "Range" and (d.frame["A"].min, d.frame["A"].max) == (-180, 180)
    assert all(d.frame[a].type == "Fixed" and d.frame[a].value == 0 for a in "XYZBC")
    assert len(d.warnings) == 2
    assert any("DeepCut" in w and "mm/min" in w for w in d.warnings)
    assert any("NrToolTeeth" in w for w in d.warnings)


def test_units_are_converted(tmp_path):
    text = LISTING1.replace(
        'unit="1/min" min="5000" max="15000" default="10000"', 'unit="1/s" default="50"'
    )
    text = text.replace(
        'unit="mm/min" min="500" max="1500" default="1000"', 'unit="m/s" default="0.005"'
    )
    text = text.replace(
        'name="DeepCut" unit="mm/min" default="1"', 'name="DeepCut" unit="m" default="0.002"'
    )
    text = text.replace(
        'unit="degree" type="Range" min="-180" max="180"',
        f'unit="rad" type="Range" min="{-np.pi / 2}" max="{np.pi / 2}"',
    )
    text = text.replace(
        '<GeoParameter name="Y_FrameConstraint" unit="mm" type="Fixed" value="0"/>',
        '<GeoParameter name="Y_FrameConstraint" unit="cm" type="Fixed" value="-0.4"/>',
    )
    d = read_process_xml(_write(tmp_path, text))
    assert d.value("SpindleSpeed") == pytest.approx(3000)
    assert d.value("FeedRate") == pytest.approx(300)
    assert d.value("DeepCut") == pytest.approx(2)
    assert (d.frame["A"].min, d.frame["A"].max) == pytest.approx((-90, 90))
    assert d.frame["Y"].value == pytest.approx(-4)


def test_optional_parameters_and_mode(tmp_path):
    extra = (
        '<Parameter name="ToolDiameter" unit="mm" default="10"/>'
        '<Parameter name="RadialEngagement" unit="mm" default="2"/>'
        '<Parameter name="EnteringFeedRate" unit="mm/s" default="1"/>'
        '<Parameter name="Coolant" unit="" default="1"/>'
    )
    text = LISTING1.replace('type="Edge">', 'type="Edge" mode="Conventional">' + extra)
    d = read_process_xml(_write(tmp_path, text))
    assert d.mode == "conventional"
    assert d.value("ToolDiameter") == 10 and d.value("RadialEngagement") == 2
    assert d.value("EnteringFeedRate") == 60
    assert any("Coolant" in w for w in d.warnings)


def _sub(old, new):
    assert old in LISTING1
    return LISTING1.replace(old, new)


SPEED = 'name="SpindleSpeed" unit="1/min" min="5000" max="15000" default="10000"'
A_RANGE = 'name="A_FrameConstraint" unit="degree" type="Range" min="-180" max="180" value="0"'
X_FIXED = 'name="X_FrameConstraint" unit="mm" type="Fixed" value="0"'


@pytest.mark.parametrize(
    "text, words",
    [
        (_sub(SPEED, SPEED.replace('default="10000"', 'default="fast"')), "not a number"),
        (_sub(SPEED, SPEED.replace('default="10000"', 'default="20000"')), "above max"),
        (_sub(SPEED, SPEED.replace('default="10000"', 'default="100"')), "below min"),
        (_sub(SPEED, SPEED.replace('min="5000"', 'min="16000"')), "min 16000 > max"),
        (_sub(SPEED, SPEED.replace('unit="1/min"', 'unit="furlong/s"')), "unknown speed unit"),
        (_sub(SPEED, SPEED.replace(' unit="1/min"', "")), "has no unit"),
        (
            _sub(SPEED, SPEED.replace('min="5000" max="15000" default="10000"', 'default="-5"')),
            "must be > 0",
        ),
        (
            _sub(
                '<Parameter name="DeepCut" unit="mm/min" default="1"/>',
                '<Parameter name="DeepCut" unit="mm" default="0"/>',
            ),
            "depth of cut must be > 0",
        ),
        (
            _sub('name="NrToolTeeth" unit="mm/min" default="4"', 'name="NrToolTeeth" default="0"'),
            "whole number >= 1",
        ),
        (
            _sub(
                'name="NrToolTeeth" unit="mm/min" default="4"', 'name="NrToolTeeth" default="2.5"'
            ),
            "whole number >= 1",
        ),
        (
            _sub(
                "<ProcessFrameConstraints>",
                '<Parameter name="ToolDiameter" unit="mm" default="0"/><ProcessFrameConstraints>',
            ),
            "tool diameter must be > 0",
        ),
        (
            _sub(
                "<ProcessFrameConstraints>",
                '<Parameter name="FeedRate" unit="mm/min" default="900"/><ProcessFrameConstraints>',
            ),
            "given twice",
        ),
        (_sub('<Parameter name="DeepCut" unit="mm/min" default="1"/>', ""), "DeepCut is missing"),
        (
            _sub(X_FIXED, 'name="X_FrameConstraint" unit="mm" type="Range" min="-1" max="1"'),
            "rmp supports δα (A) only",
        ),
        (
            _sub(A_RANGE, 'name="A_FrameConstraint" unit="degree" type="Fixed" value="0"'),
            "no free degree of freedom",
        ),
        (_sub(A_RANGE, A_RANGE.replace('min="-180"', 'min="200"')), "min 200 > max"),
        (_sub(A_RANGE, A_RANGE.replace('min="-180"', 'min="180"')), "min = max"),
        (_sub(A_RANGE, A_RANGE.replace('max="180"', 'max="270"')), "more than 360"),
        (_sub(A_RANGE, A_RANGE.replace('unit="degree"', 'unit="mm"')), "unknown angle unit"),
        (_sub(A_RANGE, A_RANGE.replace(' min="-180"', "")), "lacks min or max"),
        (_sub(X_FIXED, X_FIXED.replace(' value="0"', "")), "Fixed but has no value"),
        (_sub(X_FIXED, X_FIXED.replace('type="Fixed"', 'type="Free"')), "Fixed or Range"),
        (
            _sub(X_FIXED, 'name="W_FrameConstraint" unit="mm" type="Fixed" value="0"'),
            "unknown GeoParameter",
        ),
        (
            _sub(
                '<GeoParameter name="C_FrameConstraint" unit="degree" type="Fixed" value="0"/>',
                '<GeoParameter name="B_FrameConstraint" unit="degree" type="Fixed" value="0"/>',
            ),
            "given twice",
        ),
        (_sub('type="Edge"', 'type="Surface"'), "not supported"),
        (_sub('type="Edge"', 'type="Edge" mode="sideways"'), "climb or conventional"),
        (LISTING1.replace("Process", "Job"), "root must be <Process>"),
        (
            LISTING1.replace("<ProcessFrameConstraints>", "")
            .replace("</ProcessFrameConstraints>", "")
            .replace("GeoParameter", "Foo"),
            "ProcessFrameConstraints is missing",
        ),
        ("<?xml version='1.0'?><!DOCTYPE Process [<!ENTITY a 'b'>]>" + LISTING1, "DOCTYPE"),
        (LISTING1[:-20], "malformed XML"),
    ],
)
def test_bad_process_files(tmp_path, text, words):
    f = _write(tmp_path, text)
    with pytest.raises(InputError) as exc:
        read_process_xml(f)
    assert words in exc.value.message
    assert exc.value.path == str(f) and "\n" not in exc.value.one_line()
