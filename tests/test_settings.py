"""Settings resolved once: command-line option, else the job's PlanningSettings, else the default;
and the two program settings a job can give, CornerSpeed and BlendDistance, reach the KRL."""

from __future__ import annotations

import shutil

import pytest
from conftest import JOBS

from rmp.errors import InputError
from rmp.job import load_job
from rmp.krl import read_krl
from rmp.settings import (
    DEFAULT_BLEND_MM,
    DEFAULT_CORNER_SPEED_DEG_S,
    DEFAULT_DALPHA_STEP_DEG,
    DEFAULT_DK,
    DEFAULT_RATE_DEG_PER_MM,
    DEFAULT_WRIST_MARGIN_DEG,
    Planner,
    PlanOptions,
    resolve_settings,
)

SETTING = (
    '<Attribute Name="{name}" Unit="{unit}" AttributeDataType="xs:double">'
    "<Value>{value}</Value></Attribute>"
)


def _job_with(tmp_path, **settings) -> object:
    """A copy of paper_square with extra PlanningSettings attributes (name=(value, unit))."""
    dst = tmp_path / "paper_square"
    shutil.copytree(JOBS / "paper_square", dst)
    aml = dst / "job.aml"
    text = aml.read_text()
    anchor = '<Attribute Name="PlanningSettings">'
    assert anchor in text
    extra = "".join(SETTING.format(name=k, value=v, unit=u) for k, (v, u) in settings.items())
    aml.write_text(text.replace(anchor, anchor + extra, 1))
    return aml


def test_defaults_when_neither_option_nor_job_sets_a_value():
    job = load_job(JOBS / "hex_boss" / "job.aml")  # sets DalphaStep and MaxRotationRate only
    s = resolve_settings(job, PlanOptions(planner="grid"))
    assert s.planner is Planner.grid
    assert (s.dk, s.wrist_margin_deg, s.status) == (DEFAULT_DK, DEFAULT_WRIST_MARGIN_DEG, None)
    assert s.dalpha_step_deg == job.settings["dalpha_step_deg"] == DEFAULT_DALPHA_STEP_DEG
    assert s.rate_deg_per_mm == job.settings["max_rotation_rate_deg_per_mm"]
    assert (s.corner_speed_deg_s, s.blend_mm) == (DEFAULT_CORNER_SPEED_DEG_S, DEFAULT_BLEND_MM)
    assert s.grid_source is None


def test_option_beats_job_beats_default(tmp_path):
    aml = _job_with(tmp_path, WristMargin=(7, "deg"))
    aml.write_text(
        aml.read_text().replace(
            'deg/mm" AttributeDataType="xs:double"><Value>2<',
            'deg/mm" AttributeDataType="xs:double"><Value>1.5<',
        )
    )
    job = load_job(aml)
    s = resolve_settings(job, PlanOptions(planner="grid", rate_deg_per_mm=3.0, dk=2.0))
    assert s.rate_deg_per_mm == 3.0  # option over the job's 1.5
    assert s.wrist_margin_deg == 7.0  # the job's, no option
    assert s.dk == 2.0 and s.grid_source == "--dk"
    assert resolve_settings(job, PlanOptions(planner="grid")).rate_deg_per_mm == 1.5
    assert DEFAULT_RATE_DEG_PER_MM != 1.5


def test_corner_speed_and_blend_distance_are_read_in_their_units(tmp_path):
    aml = _job_with(tmp_path, CornerSpeed=(0.25, "rad/s"), BlendDistance=(0.0002, "m"))
    s = resolve_settings(load_job(aml), PlanOptions(planner="grid"))
    assert s.corner_speed_deg_s == pytest.approx(0.25 * 180 / 3.141592653589793)
    assert s.blend_mm == pytest.approx(0.2)


@pytest.mark.parametrize(
    "name, value, unit, words",
    [
        ("CornerSpeed", 0, "deg/s", "outside"),
        ("CornerSpeed", 20, "deg/mm", "unit"),
        ("BlendDistance", 11, "mm", "outside"),
        ("BlendDistance", -1, "mm", "outside"),
    ],
)
def test_bad_program_settings_are_bad_input(tmp_path, name, value, unit, words):
    aml = _job_with(tmp_path, **{name: (value, unit)})
    with pytest.raises(InputError) as exc:
        load_job(aml)
    assert words in exc.value.message and name in exc.value.message
    assert exc.value.path == str(aml)


def test_corner_speed_and_blend_distance_reach_the_program(tmp_path, cli):
    aml = _job_with(tmp_path, CornerSpeed=(12.5, "deg/s"), BlendDistance=(0.2, "mm"))
    out = tmp_path / "out"
    res = cli("plan", aml, "--out", out, "--planner", "grid", "--quiet", "--no-plots",
              "--dk", "5", "--dalpha-step", "5")  # fmt: skip
    assert res.returncode == 0, res.stderr
    src = (out / "paper_square.src").read_text()
    assert "$VEL.ORI1=12.5" in src and "$VEL.ORI2=12.5" in src
    assert "$APO.CDIS=0.2" in src
    krl = read_krl(out / "paper_square.src")
    blended = [m for m in krl.motions if m.blended]
    assert blended and all(m.cdis_mm == pytest.approx(0.2) for m in blended)
    assert cli("verify", out / "paper_square.src", "--job", aml).returncode == 0
