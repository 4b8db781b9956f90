"""Cell and job settings for the controller: the job's own tool, load data, the spindle speed
interface, the workpiece base; bad settings are one-line input errors."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from rmp.errors import InputError
from rmp.job import load_job
from rmp.job.cells import load_tool
from rmp.resource import tcp_pose

ROOT = Path(__file__).resolve().parents[1]
JOBS = ROOT / "jobs"
CELLS = ROOT / "cells"
D12 = "tools/milling_spindle_offaxis_d12.toml"

EDR = (
    "AutomationMLInterfaceClassLib/AutomationMLBaseInterface/ExternalDataConnector/"
    "ExternalDataReference"
)
RESOURCE_ROLE = (
    '        <RoleRequirements RefBaseRoleClassPath="AutomationMLBaseRoleClassLib/'
    'AutomationMLBaseRole/Resource"/>'
)
TOOL_ELEMENT = (
    '        <InternalElement ID="job_tool" Name="Tool">\n'
    f'          <ExternalInterface Name="ToolModel" ID="job_tool_ref" RefBaseClassPath="{EDR}">\n'
    '            <Attribute Name="refURI" AttributeDataType="xs:anyURI"><Value>{ref}</Value>'
    "</Attribute>\n"
    '            <Attribute Name="MIMEType" AttributeDataType="xs:string">'
    "<Value>application/toml</Value></Attribute>\n"
    "          </ExternalInterface>\n"
    '          <RoleRequirements RefBaseRoleClassPath="AutomationMLDMIRoleClassLib/'
    'DiscManufacturingEquipment/Tool"/>\n'
    "        </InternalElement>\n" + RESOURCE_ROLE
)


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))


def d12_job(tmp_path, ref: str = D12, cells: Path | None = None) -> Path:
    """The paper square with a D12 three-flute cutter, selecting the tool ``ref``."""
    dst = tmp_path / "job"
    shutil.copytree(JOBS / "paper_square", dst)
    edit(dst / "process.xml", 'name="ToolDiameter" unit="mm" default="8"',
         'name="ToolDiameter" unit="mm" default="12"')  # fmt: skip
    edit(dst / "process.xml", 'name="NrToolTeeth" unit="" default="4"',
         'name="NrToolTeeth" unit="" default="3"')  # fmt: skip
    if ref is not None:
        edit(dst / "job.aml", RESOURCE_ROLE, TOOL_ELEMENT.replace("{ref}", ref))
    return dst / "job.aml"


def cell_copy(tmp_path) -> Path:
    lib = tmp_path / "cells"
    shutil.copytree(CELLS, lib)
    return lib


def test_a_job_selects_its_tool_and_the_cutter_warning_goes_away(tmp_path):
    without = load_job(d12_job(tmp_path / "a", ref=None))
    assert any("differs from the tool's cutter (8 mm)" in w for w in without.all_warnings())
    job = load_job(d12_job(tmp_path / "b"))
    assert not any("cutter" in w for w in job.all_warnings()), job.all_warnings()
    cell, default = job.cell, without.cell
    assert job.tool_path == (CELLS / D12).resolve()
    assert cell.cutter.diameter_mm == 12 and cell.cutter.teeth == 3
    assert (cell.tool_number, cell.load_number) == (2, 2)
    assert (default.tool_number, default.load_number) == (1, 1)
    assert job.process.tool_diameter_mm == 12
    # the tool's own TCP: 12 mm further along the flange x axis (the cutter axis) at any pose
    q = np.radians([10.0, -80.0, 95.0, 5.0, 30.0, -20.0])
    d = tcp_pose(cell.robot, cell.end_effector, q)[:3, 3]
    d0 = tcp_pose(default.robot, default.end_effector, q)[:3, 3]
    axis = tcp_pose(cell.robot, cell.end_effector, q)[:3, 2]
    np.testing.assert_allclose(d - d0, 12.0 * axis, atol=1e-9)


@pytest.mark.parametrize(
    "ref, words",
    [
        ("tools/no_such_tool.toml", "not found"),
        ("../jobs/paper_square/job.aml", "outside"),
        ("/etc/passwd", "absolute"),
        ("kr270_milling/cell.aml", "not valid TOML"),
    ],
)
def test_bad_tool_references_are_input_errors(tmp_path, ref, words, rmp):
    job = d12_job(tmp_path, ref=ref)
    with pytest.raises(InputError) as exc:
        load_job(job)
    assert words in exc.value.one_line()
    r = rmp("inspect", job)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert r.stderr.startswith("error: ") and "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "old, new, words",
    [
        ("diameter_mm = 12.0", "diameter_mm = -12.0", "cutter.diameter_mm"),
        ("teeth = 3", "teeth = 0", "teeth"),
        ("tool_data_index = 2", "tool_data_index = 17", "tool_data_index"),
        ("load_data_index = 2", 'load_data_index = "2"', "load_data_index"),
        ("inertia_kg_m2 = [0.113, 0.400, 0.400]", "inertia_kg_m2 = [0.1, -0.4, 0.4]", "inertia"),
        ("length_mm = 38.0", "length_mm = 38.0\ncolour = 1", "cutter.colour"),
    ],
)
def test_bad_tool_files(tmp_path, old, new, words):
    lib = cell_copy(tmp_path)
    edit(lib / D12, old, new)
    with pytest.raises(InputError) as exc:
        load_tool(lib / D12)
    assert words in exc.value.message and exc.value.path.endswith("d12.toml")


def test_load_data_come_from_the_tool_file():
    job = load_job(JOBS / "paper_square" / "job.aml")
    ee = job.cell.end_effector
    assert ee.mass_kg == 40.2  # paper Table A1
    np.testing.assert_allclose(ee.com_mm, [-8.86, 12.26, 104.41])
    # the documented estimate: a solid cylinder 40.2 kg, D 150 mm, L 320 mm, axis flange x
    m, r, length = 40.2, 0.075, 0.32
    np.testing.assert_allclose(
        ee.inertia_kg_m2, [m * r**2 / 2, *(2 * [m * (3 * r**2 + length**2) / 12])], atol=5e-4
    )
    assert job.cell.load_number == 1


CTRL_SPINDLE = (
    '<Attribute Name="SpindleSpeedOutput" AttributeDataType="xs:int"><Value>1</Value></Attribute>'
)
CTRL_MAX = (
    '<Attribute Name="SpindleMaxSpeed" Unit="1/min" AttributeDataType="xs:double">'
    "<Value>24000</Value></Attribute>"
)


def _cell_job(tmp_path, old, new, count=1):
    lib = cell_copy(tmp_path)
    aml = lib / "kr270_milling" / "cell.aml"
    text = aml.read_text()
    assert old in text, old
    aml.write_text(text.replace(old, new, count))
    return JOBS / "paper_square" / "job.aml", lib


def test_spindle_speed_interfaces(tmp_path):
    job = load_job(JOBS / "paper_square" / "job.aml")
    sp = job.cell.spindle_speed
    assert (sp.kind, sp.output, sp.max_rpm) == ("anout", 1, 24000.0)
    assert sp.anout_value(job.process.spindle_speed_rpm) == pytest.approx(1000 / 24000)
    call = '<Attribute Name="SpindleSpeedCall" AttributeDataType="xs:string"><Value>SPINDLE_RPM</Value></Attribute>'  # noqa: E501
    path, lib = _cell_job(tmp_path, CTRL_SPINDLE + "\n        " + CTRL_MAX, call)
    sp = load_job(path, cells_dir=lib).cell.spindle_speed
    assert (sp.kind, sp.subprogram, sp.output) == ("call", "SPINDLE_RPM", None)


@pytest.mark.parametrize(
    "old, new, words",
    [
        ("<Value>24000</Value>", "<Value>900</Value>", "exceeds the spindle's maximum 900"),
        (CTRL_SPINDLE, CTRL_SPINDLE.replace("<Value>1<", "<Value>33<"), "SpindleSpeedOutput"),
        (CTRL_MAX, "", "needs SpindleMaxSpeed"),
        (CTRL_SPINDLE, "", "SpindleMaxSpeed needs SpindleSpeedOutput"),
        (
            CTRL_SPINDLE,
            CTRL_SPINDLE.replace("SpindleSpeedOutput", "SpindleSpeedCall")
            .replace("xs:int", "xs:string")
            .replace("<Value>1<", "<Value>S(1);$OUT[9]=TRUE<"),
            "not a KRL name",
        ),
        (
            CTRL_SPINDLE,
            CTRL_SPINDLE.replace("SpindleSpeedOutput", "SpindleSpeedCall")
            .replace("xs:int", "xs:string")
            .replace("<Value>1<", "<Value>WAIT<"),
            "not a KRL name",
        ),
        (
            CTRL_SPINDLE,
            CTRL_SPINDLE.replace("SpindleSpeedOutput", "SpindleSpeedCall")
            .replace("xs:int", "xs:string")
            .replace("<Value>1<", "<Value>" + "S" * 25 + "<"),
            "at most 24",
        ),
        (
            CTRL_SPINDLE,
            CTRL_SPINDLE
            + CTRL_SPINDLE.replace("SpindleSpeedOutput", "SpindleSpeedCall")
            .replace("xs:int", "xs:string")
            .replace("<Value>1<", "<Value>SPINDLE<"),
            "not both",
        ),
        (
            '<Attribute Name="BaseDataIndex" AttributeDataType="xs:int"><Value>1</Value>',
            '<Attribute Name="BaseDataIndex" AttributeDataType="xs:int"><Value>0</Value>',
            "BaseDataIndex",
        ),
        (
            '<Attribute Name="LoadDataIndex" AttributeDataType="xs:int"><Value>1</Value>',
            '<Attribute Name="LoadDataIndex" AttributeDataType="xs:int"><Value>17</Value>',
            "LoadDataIndex",
        ),
        (
            '<Attribute Name="SpindleOutput"',
            '<Attribute Name="BaseFrame"><Attribute Name="x" Unit="mm"><Value>0</Value>'
            '</Attribute></Attribute><Attribute Name="SpindleOutput"',
            "BaseFrame is no longer read",
        ),
    ],
)
def test_bad_controller_settings(tmp_path, old, new, words):
    path, lib = _cell_job(tmp_path, old, new)
    with pytest.raises(InputError) as exc:
        load_job(path, cells_dir=lib)
    assert words in exc.value.message, exc.value.message
    assert "\n" not in exc.value.one_line()


def test_the_process_speed_is_checked_against_the_spindle(tmp_path):
    """Listing 1's 10000 1/min passes with 24000 max; above the maximum is an error naming the
    process XML."""
    path, lib = _cell_job(tmp_path, "<Value>24000</Value>", "<Value>9999</Value>")
    with pytest.raises(InputError) as exc:
        load_job(JOBS / "inclined_pocket" / "job.aml", cells_dir=lib)
    assert exc.value.path.endswith("process.xml") and "10000" in exc.value.message
    load_job(JOBS / "paper_square" / "job.aml", cells_dir=lib)  # 1000 1/min fits


def test_a_job_with_its_own_tool_plans_and_verifies(tmp_path, rmp):
    """The program selects the tool's TOOL_DATA[2]/LOAD_DATA[2] and states its TCP and load;
    rmp verify passes against the job (and fails against the job without the tool)."""
    job = d12_job(tmp_path)
    out = tmp_path / "out"
    r = rmp("plan", job, "--out", out, "--planner", "grid", "--quiet", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert "cutter" not in r.stderr  # no cutter warning
    text = (out / "paper_square.src").read_text()
    assert "$TOOL=TOOL_DATA[2]" in text and "$LOAD=LOAD_DATA[2]" in text
    assert "; TOOL_DATA[2]={X 332.0000,Y 0.0000,Z 180.0000," in text
    r = rmp("verify", out / "paper_square.src", "--job", job)
    assert r.returncode == 0, r.stdout + r.stderr
    r = rmp("verify", out / "paper_square.src", "--job", d12_job(tmp_path / "c", ref=None))
    assert r.returncode == 3 and "TOOL_DATA[1]" in r.stdout
