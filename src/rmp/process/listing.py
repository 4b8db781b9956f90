"""The process XML of the paper's Listing 1 (section 4.2), read strictly.

Structure (exactly Listing 1, plus optional parameters in the same form)::

    <Process name="Milling" type="Edge" [mode="climb|conventional"]>
      <Parameter name="SpindleSpeed" unit="1/min" [min=".." max=".."] default="1000"/>
      <Parameter name="FeedRate" unit="mm/min" default="300"/>
      <Parameter name="DeepCut" unit="mm" default="1"/>            a_p, axial depth
      <Parameter name="NrToolTeeth" unit="" default="4"/>
      <Parameter name="ToolDiameter" unit="mm" default="8"/>        optional (cell cutter)
      <Parameter name="RadialEngagement" unit="mm" default="8"/>    optional a_e (slot: a_e = d)
      <Parameter name="EnteringFeedRate" unit="mm/min" default="60"/>  optional (FeedRate)
      <Parameter name="FeedPerTooth" unit="mm" default="0.05"/>     optional f_z (v_f = f_z·z·n)
      <Parameter name="TotalDepth" unit="mm" default="6"/>          optional (DeepCut = max step)
      <Parameter name="LeadIn" unit="" default="arc|ramp|none"/>    optional entry and exit:
      <Parameter name="LeadOut" unit="" default="arc|ramp|none"/>   (docs/job-format.md)
      <Parameter name="LeadRadius" unit="mm" default="4"/>          optional (tool radius)
      <Parameter name="RampAngle" unit="degree" default="3"/>       optional
      <Parameter name="Overlap" unit="mm" default="1"/>             optional (closed contours)
      <ProcessFrameConstraints>
        <GeoParameter name="X_FrameConstraint" unit="mm" type="Fixed" value="0"/>
        ... Y, Z (mm), A, B, C (degree); exactly one Range: A (δα bounds min, max)
      </ProcessFrameConstraints>
    </Process>

Each parameter's value is its ``default``; ``min``/``max`` bound it. Listing 1's wrong units for
``DeepCut`` and ``NrToolTeeth`` (``mm/min``) are read as mm and as a count with a warning. For a
``Range`` GeoParameter, ``value`` is the nominal angle α and ``min``/``max`` bound the variation
δα (Eq. 2: ``A = α + δα``); ``Fixed`` values are the process-frame offsets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path

from lxml import etree

from rmp.errors import InputError
from rmp.io.safexml import read_xml
from rmp.io.units import parse_number, unit_factor

#: name -> (kind of quantity, required)
PARAMETERS: dict[str, tuple[str, bool]] = {
    "SpindleSpeed": ("speed", True),
    "FeedRate": ("feed", False),  # FeedRate or FeedPerTooth
    "DeepCut": ("length", True),
    "NrToolTeeth": ("count", True),
    "ToolDiameter": ("length", False),
    "RadialEngagement": ("length", False),
    "EnteringFeedRate": ("feed", False),
    "FeedPerTooth": ("length", False),
    "TotalDepth": ("length", False),
    "LeadRadius": ("length", False),
    "RampAngle": ("angle", False),
    "Overlap": ("length", False),
}
#: Parameters whose ``default`` is a word: name -> accepted words.
CHOICES: dict[str, tuple[str, ...]] = {
    "LeadIn": ("arc", "ramp", "none"),
    "LeadOut": ("arc", "ramp", "none"),
}
#: Listing 1 gives these units; they are wrong, rmp warns and reads the value in the right unit
LISTING1_WRONG_UNITS = {("DeepCut", "mm/min"): "mm", ("NrToolTeeth", "mm/min"): ""}
AXES = ("X", "Y", "Z", "A", "B", "C")
#: accepted range of each parameter in rmp's internal unit (the value must also be > 0): beyond
#: these a number is a typo or a wrong unit, and the force model would over- or underflow;
#: documented in docs/limits.md
PARAMETER_RANGES: dict[str, tuple[float, float, str]] = {
    "SpindleSpeed": (1.0, 1e6, "1/min"),
    "FeedRate": (1e-3, 1e6, "mm/min"),
    "EnteringFeedRate": (1e-3, 1e6, "mm/min"),
    "DeepCut": (1e-3, 1e3, "mm"),
    "ToolDiameter": (1e-2, 1e3, "mm"),
    "RadialEngagement": (1e-3, 1e3, "mm"),
    "FeedPerTooth": (1e-5, 10.0, "mm"),
    "TotalDepth": (1e-3, 1e3, "mm"),
    "LeadRadius": (1e-2, 1e3, "mm"),
    "RampAngle": (0.1, 90.0, "deg"),
}
#: largest lead-in overlap on a closed contour (mm); 0 means none
MAX_OVERLAP_MM = 1e3
#: most depth passes a job may ask for (TotalDepth / DeepCut)
MAX_PASSES = 100
#: largest number of cutting teeth
MAX_TEETH = 1000
#: largest Fixed X, Y, Z offset of the process frame (mm) and largest |angle| of A, B, C (deg)
MAX_OFFSET_MM = 1e4
MAX_ANGLE_DEG = 360.0
MODES = ("climb", "conventional")


@dataclass(frozen=True)
class Parameter:
    """A ``Parameter``: value (= ``default``) and bounds in rmp's internal unit of its kind."""

    name: str
    value: float
    unit: str
    min: float | None = None
    max: float | None = None


@dataclass(frozen=True)
class GeoParameter:
    """A ``GeoParameter`` of the process frame: mm for X, Y, Z, degrees for A, B, C."""

    axis: str
    type: str  # "Fixed" or "Range"
    value: float
    min: float | None = None
    max: float | None = None


@dataclass(frozen=True)
class ProcessDescription:
    """The process XML as read: parameters, frame constraints, milling mode, warnings."""

    name: str
    type: str
    mode: str
    parameters: dict[str, Parameter]
    frame: dict[str, GeoParameter]
    path: Path | None = None
    warnings: tuple[str, ...] = field(default=())
    choices: dict[str, str] = field(default_factory=dict)

    def choice(self, name: str, default: str | None = None) -> str | None:
        """The word of a :data:`CHOICES` parameter (``LeadIn``/``LeadOut``), or ``default``."""
        return self.choices.get(name, default)

    def value(self, name: str, default: float | None = None) -> float | None:
        p = self.parameters.get(name)
        return default if p is None else p.value


def _local(el) -> str:
    return etree.QName(el).localname if isinstance(el.tag, str) else ""


def _num(el, attr: str, what: str, path) -> float | None:
    text = el.get(attr)
    if text is None:
        return None
    return parse_number(text, f"{what} {attr}", path)


def _scaled(v: float | None, factor: float) -> float | None:
    return None if v is None else v * factor


def _parameter(el, path, warnings: list[str]) -> Parameter:
    name = el.get("name")
    if not name:
        raise InputError("a Parameter has no name", path)
    what = f"Parameter {name}"
    unit = el.get("unit")
    kind, _required = PARAMETERS[name]
    if (name, (unit or "").strip().lower()) in LISTING1_WRONG_UNITS:
        read_as = LISTING1_WRONG_UNITS[(name, unit.strip().lower())]
        warnings.append(
            f"{what}: unit '{unit}' is wrong (as in the paper's Listing 1); read as "
            f"{read_as or 'a count'}"
        )
        unit = read_as
    if kind == "count":
        if unit not in (None, "", "1", "-"):
            raise InputError(f"{what}: unit '{unit}' for a count (leave unit empty)", path)
        factor = 1.0
    else:
        if unit is None or not unit.strip():
            raise InputError(f"{what} has no unit", path)
        factor = unit_factor(unit, kind, what, path)
    value = _num(el, "default", what, path)
    if value is None:
        raise InputError(f"{what} has no default (its value)", path)
    lo, hi = _num(el, "min", what, path), _num(el, "max", what, path)
    if lo is not None and hi is not None and lo > hi:
        raise InputError(f"{what}: min {lo:g} > max {hi:g}", path)
    if lo is not None and value < lo:
        raise InputError(f"{what}: default {value:g} below min {lo:g}", path)
    if hi is not None and value > hi:
        raise InputError(f"{what}: default {value:g} above max {hi:g}", path)
    return Parameter(name, value * factor, unit or "", _scaled(lo, factor), _scaled(hi, factor))


def _geo_parameter(el, path, warnings: list[str]) -> GeoParameter:
    name = el.get("name") or ""
    axis = name[:1]
    if name not in {f"{a}_FrameConstraint" for a in AXES}:
        raise InputError(f"unknown GeoParameter '{name}' (use X|Y|Z|A|B|C_FrameConstraint)", path)
    what = f"GeoParameter {name}"
    kind = "length" if axis in "XYZ" else "angle"
    unit = el.get("unit")
    if unit is None or not unit.strip():
        raise InputError(f"{what} has no unit", path)
    factor = unit_factor(unit, kind, what, path)
    typ = (el.get("type") or "").strip().capitalize()
    if typ not in ("Fixed", "Range"):
        raise InputError(f"{what}: type '{el.get('type')}' must be Fixed or Range", path)
    value, lo, hi = (_num(el, a, what, path) for a in ("value", "min", "max"))
    if lo is not None and hi is not None and lo > hi:
        raise InputError(f"{what}: min {lo:g} > max {hi:g}", path)
    if typ == "Fixed":
        if value is None:
            raise InputError(f"{what} is Fixed but has no value", path)
        if (lo is not None and lo != 0) or (hi is not None and hi != 0):
            warnings.append(f"{what}: min/max of a Fixed constraint are ignored")
        lo = hi = None
    else:
        if lo is None or hi is None:
            raise InputError(f"{what} is a Range but lacks min or max", path)
        if axis != "A":
            raise InputError(
                f"{what} is a Range: rmp supports δα (A) only as free degree of freedom", path
            )
        if lo == hi:
            raise InputError(f"{what}: Range min = max = {lo:g} leaves no rotation freedom", path)
        if (hi - lo) * factor > 360.0 + 1e-9:
            raise InputError(f"{what}: Range spans more than 360 degrees", path)
        value = 0.0 if value is None else value
    limit, unit_name = (MAX_OFFSET_MM, "mm") if kind == "length" else (MAX_ANGLE_DEG, "deg")
    for label, v in (("value", value), ("min", lo), ("max", hi)):
        if v is not None and not abs(v * factor) <= limit:
            raise InputError(
                f"{what}: {label} {v * factor:g} {unit_name} is beyond ±{limit:g} {unit_name}", path
            )
    return GeoParameter(axis, typ, value * factor, _scaled(lo, factor), _scaled(hi, factor))


def read_process_xml(path: str | PathLike) -> ProcessDescription:
    """Read a process XML file (Listing 1 form) safely and check it.

    Raises
    ------
    InputError
        Malformed or hostile XML, wrong root, unknown unit, non-numeric value, min > max,
        default outside [min, max], a parameter given twice, a physically impossible value, a
        Range on anything but A, or no Range at all.
    """
    p = Path(path)
    root = read_xml(p, what="process XML")
    if _local(root) != "Process":
        raise InputError(f"process XML root must be <Process>, not <{_local(root)}>", p)
    typ = root.get("type") or ""
    if typ != "Edge":
        raise InputError(f"process type '{typ}' not supported (rmp mills edges: type=\"Edge\")", p)
    mode = (root.get("mode") or "climb").strip().lower()
    if mode not in MODES:
        raise InputError(f"process mode '{root.get('mode')}' must be climb or conventional", p)
    warnings: list[str] = []
    params: dict[str, Parameter] = {}
    choices: dict[str, str] = {}
    frame: dict[str, GeoParameter] = {}
    n_constraints = 0
    for el in root:
        tag = _local(el)
        if tag == "":
            continue
        if tag == "Parameter":
            name = el.get("name") or ""
            if name in CHOICES:
                if name in choices:
                    raise InputError(f"Parameter {name} is given twice", p)
                choices[name] = _choice(el, name, p)
                continue
            if name not in PARAMETERS:
                warnings.append(f"unknown Parameter '{name}' ignored")
                continue
            if name in params:
                raise InputError(f"Parameter {name} is given twice", p)
            params[name] = _parameter(el, p, warnings)
        elif tag == "ProcessFrameConstraints":
            n_constraints += 1
            if n_constraints > 1:
                raise InputError("ProcessFrameConstraints is given twice", p)
            for g in el:
                if _local(g) == "":
                    continue
                if _local(g) != "GeoParameter":
                    raise InputError(f"unexpected <{_local(g)}> in ProcessFrameConstraints", p)
                gp = _geo_parameter(g, p, warnings)
                if gp.axis in frame:
                    raise InputError(f"GeoParameter {gp.axis}_FrameConstraint is given twice", p)
                frame[gp.axis] = gp
        else:
            warnings.append(f"unknown element <{tag}> ignored")
    for name, (_kind, required) in PARAMETERS.items():
        if required and name not in params:
            raise InputError(f"Parameter {name} is missing", p)
    if "FeedRate" not in params and "FeedPerTooth" not in params:
        raise InputError("Parameter FeedRate is missing (or give FeedPerTooth)", p)
    if n_constraints == 0:
        raise InputError("ProcessFrameConstraints is missing", p)
    for axis in AXES:
        frame.setdefault(axis, GeoParameter(axis, "Fixed", 0.0))
    if frame["A"].type != "Range":
        raise InputError(
            "no free degree of freedom: A_FrameConstraint must be type Range (δα bounds)", p
        )
    _check_physics(params, p)
    return ProcessDescription(
        root.get("name") or "Milling", typ, mode, params, frame, p, tuple(warnings), choices
    )


def _choice(el, name: str, path) -> str:
    """The word of a LeadIn/LeadOut parameter, checked against :data:`CHOICES`."""
    word = (el.get("default") or "").strip().lower()
    if word not in CHOICES[name]:
        raise InputError(
            f"Parameter {name}: '{el.get('default')}' must be one of {', '.join(CHOICES[name])}",
            path,
        )
    return word


def _check_physics(params: dict[str, Parameter], path) -> None:
    def positive(name: str, what: str) -> None:
        if name in params and not params[name].value > 0:
            raise InputError(
                f"Parameter {name}: {what} must be > 0 (got {params[name].value:g})", path
            )

    positive("SpindleSpeed", "spindle speed")
    positive("FeedRate", "feed rate")
    positive("DeepCut", "depth of cut")
    positive("ToolDiameter", "tool diameter")
    positive("RadialEngagement", "radial engagement")
    positive("EnteringFeedRate", "entering feed rate")
    positive("FeedPerTooth", "feed per tooth")
    positive("TotalDepth", "total depth")
    positive("LeadRadius", "lead radius")
    positive("RampAngle", "ramp angle")
    for name, (lo, hi, unit) in PARAMETER_RANGES.items():
        if name in params and not lo <= params[name].value <= hi:
            raise InputError(
                f"Parameter {name}: {params[name].value:g} {unit} outside the accepted range "
                f"[{lo:g}, {hi:g}] {unit}",
                path,
            )
    if "Overlap" in params and not 0.0 <= params["Overlap"].value <= MAX_OVERLAP_MM:
        raise InputError(
            f"Parameter Overlap: {params['Overlap'].value:g} mm outside [0, {MAX_OVERLAP_MM:g}] mm",
            path,
        )
    _check_depths(params, path)
    teeth = params["NrToolTeeth"].value
    if teeth < 1 or not math.isclose(teeth, round(teeth)):
        raise InputError(f"Parameter NrToolTeeth: {teeth:g} is not a whole number >= 1", path)
    if teeth > MAX_TEETH:
        raise InputError(f"Parameter NrToolTeeth: {teeth:g} teeth, more than {MAX_TEETH}", path)


def _check_depths(params: dict[str, Parameter], path) -> None:
    """TotalDepth at least one DeepCut step and at most :data:`MAX_PASSES` of them."""
    if "TotalDepth" not in params:
        return
    total, step = params["TotalDepth"].value, params["DeepCut"].value
    n = math.ceil(total / step - 1e-9)
    if n > MAX_PASSES:
        raise InputError(
            f"Parameter TotalDepth: {total:g} mm in steps of at most DeepCut = {step:g} mm needs "
            f"{n} passes, more than {MAX_PASSES}",
            path,
        )
