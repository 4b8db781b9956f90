"""Fuzzing every reader with hypothesis: broken or hostile input raises InputError, nothing else.

Each test mutates a shipped input (the job and cell AML, the process XML, the robot and tool
TOML, the STL, the edge selection) and calls the reader directly. A reader may accept the input
(then the result must be sane: finite numbers, the model's own invariants) or raise
:class:`rmp.errors.InputError` with a one-line message; any other exception, a numpy
``RuntimeWarning`` (overflow, invalid value: a number the reader should have refused) or a call
that runs longer than :data:`HANG_S` fails the test.

The runs are reproducible (``derandomize=True``: the examples depend only on the test). Set
``RMP_FUZZ_SCALE=20`` for a deeper search than the suite's default budget.
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import signal
import struct
import threading
import tomllib
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from conftest import CELLS, JOBS, ROBOT_FILE, TOOL_FILE
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

from rmp.errors import InputError
from rmp.job import load_cell, load_job
from rmp.process import build_process_model, find_material, load_materials, read_process_xml
from rmp.product import EdgeRequest, feature_edges, load_stl, select_edges
from rmp.product.selection import FACE_WORDS
from rmp.resource import load_end_effector, load_robot

SHIPPED = ("paper_square", "hex_boss", "inclined_pocket")
#: a reader call taking longer than this is a hang (generous: the calls take milliseconds)
HANG_S = 10.0

SCALE = float(os.environ.get("RMP_FUZZ_SCALE", "1"))


def fuzz_settings(n: int):
    return settings(
        max_examples=max(1, int(n * SCALE)),
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )


class Hang(Exception):
    """A reader call ran longer than :data:`HANG_S`."""


@contextmanager
def watchdog(seconds: float = HANG_S):
    """Raise :class:`Hang` in the block after ``seconds`` (main thread only, else no watchdog)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(
        signal, "setitimer"
    ):
        yield
        return

    def _alarm(signum, frame):
        raise Hang(f"reader call still running after {seconds:g} s")

    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


class Outcomes:
    """How many examples a reader accepted and refused: a fuzzer must reach both."""

    def __init__(self):
        self.accepted = self.refused = 0

    def check(self, least: int = 5) -> None:
        assert self.accepted >= least and self.refused >= least, vars(self)


def read_or_refuse(call, outcomes: Outcomes | None = None):
    """``call()``'s result, or None when it raised InputError (checked to be one line)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with watchdog():
            try:
                result = call()
            except InputError as exc:
                line = exc.one_line()
                assert line and "\n" not in line
                if outcomes is not None:
                    outcomes.refused += 1
                return None
    if outcomes is not None:
        outcomes.accepted += 1
    return result


def _finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(a, float))) for a in arrays)


# --------------------------------------------------------------------------------------------
# values and byte-level damage

NASTY = [
    "",
    " ",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e999",
    "1e-320",
    "0",
    "-0",
    "-1",
    "1,5",
    "12 mm",
    "0x10",
    "9" * 40,
    "1" * 5000,
    "E1",
    "E999",
    "e3",
    "+z",
    "top",
    "1 0",
    "0 0 0",
    "1e300 1e300 0",
    "true",
    "maybe",
    "mm",
    "m",
    "furlong",
    "deg",
    "rad",
    "robot_base",
    "../block.stl",
    "/etc/passwd",
    "file:///etc/passwd",
    "http://example.com/x",
    "%2e%2e/x",
    "~/x",
    "C:/x",
    "a\\b",
    "block.stl",
    "process.xml",
    "kr270_milling/cell.aml",
    "3.0",
    "2.15",
    "Range",
    "Fixed",
    "μm",
    "°",
]

xml_text = st.text(
    alphabet=st.characters(blacklist_categories=("Cs", "Cc"), max_codepoint=0x2FFF), max_size=24
)
#: numbers at the edges of floating point and of physics
EXTREMES = ["1e308", "-1e308", "1e300", "-1e300", "1e30", "1e-30", "1e-320", "4e-324", "0", "-1"]
numbers = st.one_of(
    st.sampled_from(EXTREMES),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(-1e4, 1e4).map(lambda x: f"{x:g}"),
    st.integers(min_value=-(10**30), max_value=10**30).map(str),
)
values = st.one_of(st.sampled_from(NASTY), xml_text, numbers, numbers)


@st.composite
def damaged_bytes(draw, data: bytes) -> bytes:
    """``data`` with a few random insertions, deletions, overwrites or a truncation."""
    out = bytearray(data)
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["insert", "delete", "overwrite", "truncate"]))
        at = draw(st.integers(0, len(out)))
        if op == "insert":
            out[at:at] = draw(st.binary(min_size=1, max_size=16))
        elif op == "delete":
            del out[at : at + draw(st.integers(1, 64))]
        elif op == "overwrite":
            chunk = draw(st.binary(min_size=1, max_size=8))
            out[at : at + len(chunk)] = chunk
        else:
            del out[at:]
    return bytes(out)


# --------------------------------------------------------------------------------------------
# XML trees: random attribute values, dropped and duplicated elements, damaged bytes


def _elements(root) -> list:
    return [e for e in root.iter() if isinstance(e.tag, str)]


@st.composite
def mutated_xml(draw, data: bytes, attr_names: tuple[str, ...]) -> bytes:
    """A mutated version of the XML document ``data`` (bytes of the written file)."""
    root = etree.fromstring(data)
    for _ in range(draw(st.integers(1, 4))):
        elements = _elements(root)
        op = draw(st.sampled_from(["text", "attribute", "attribute", "drop", "duplicate"]))
        if op == "text":  # mostly the values (elements with text), sometimes any element
            texts = [e for e in elements if (e.text or "").strip()] or elements
            el = draw(st.sampled_from(texts if draw(st.integers(0, 3)) else elements))
        else:
            el = draw(st.sampled_from(elements))
        if op == "text":
            el.text = draw(values)
        elif op == "attribute":  # mostly one the element has
            names = sorted(el.attrib) if el.attrib and draw(st.integers(0, 3)) else attr_names
            el.set(draw(st.sampled_from(sorted(names))), draw(values))
        elif op == "drop" and el.getparent() is not None:
            el.getparent().remove(el)
        elif op == "duplicate" and el.getparent() is not None:
            el.addnext(copy.deepcopy(el))
    out = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
    if draw(st.booleans()):
        out = draw(damaged_bytes(out))
    return out


# --------------------------------------------------------------------------------------------
# workspaces: copies of the shipped jobs and the cells library (the fuzzers overwrite files)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    ws = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(CELLS, ws / "cells")
    for job in SHIPPED:
        shutil.copytree(JOBS / job, ws / "jobs" / job)
    return ws


AML_ATTRS = (
    "Name",
    "Unit",
    "SchemaVersion",
    "FileName",
    "RefBaseClassPath",
    "RefBaseRoleClassPath",
)


def _check_job(job) -> None:
    prod, proc = job.product, job.process
    assert prod.n_edges >= 1 and prod.k_max == prod.segment_k[-1]
    assert prod.k_max % prod.l == 0 and prod.k_max >= prod.n_edges * prod.l
    assert _finite(prod.starts_mm, prod.ends_mm, prod.rotations, job.T_base_part)
    assert np.all(prod.lengths_mm > 0)
    np.testing.assert_allclose(prod.ends_mm[:-1], prod.starts_mm[1:])  # a continuous path
    frames = prod.frames(np.linspace(0, prod.k_max, 7))
    assert _finite(frames, proc.frames(np.array([proc.dalpha_min_deg, proc.dalpha_max_deg])))
    assert proc.dalpha_min_deg < proc.dalpha_max_deg
    assert _finite(proc.force_vector_N, proc.force_N, proc.cutting_power_W)
    assert _finite(job.cell.T_world_base, job.cell.gravity_base_mm_s2, job.cell.home_rad)


@pytest.mark.parametrize("job", SHIPPED)
def test_fuzz_job_aml(job, workspace):
    folder, lib = workspace / "jobs" / job, workspace / "cells"
    original = (JOBS / job / "job.aml").read_bytes()

    @fuzz_settings(120)
    @given(mutated_xml(original, AML_ATTRS))
    def run(data):
        (folder / "job.aml").write_bytes(data)
        loaded = read_or_refuse(lambda: load_job(folder / "job.aml", cells_dir=lib), seen)
        if loaded is not None:
            _check_job(loaded)

    seen = Outcomes()
    run()
    seen.check()


#: Every PlanningSettings attribute, so the fuzzer mutates each of them (the shipped jobs set only
#: a few).
ALL_SETTINGS = (
    '<Attribute Name="PlanningSettings">'
    '<Attribute Name="Status" AttributeDataType="xs:int"><Value>2</Value></Attribute>'
    '<Attribute Name="WristMargin" Unit="deg" AttributeDataType="xs:double"><Value>5</Value>'
    "</Attribute>"
    '<Attribute Name="CornerSpeed" Unit="deg/s" AttributeDataType="xs:double"><Value>30</Value>'
    "</Attribute>"
    '<Attribute Name="BlendDistance" Unit="mm" AttributeDataType="xs:double"><Value>0.5</Value>'
    "</Attribute>"
    '<Attribute Name="Compensate" AttributeDataType="xs:boolean"><Value>true</Value></Attribute>'
)


#: A job's own tool (docs/job-format.md), so the fuzzer mutates that reference too.
JOB_TOOL = (
    '<InternalElement ID="job_tool" Name="Tool"><ExternalInterface Name="ToolModel" '
    'ID="job_tool_ref" RefBaseClassPath="AutomationMLInterfaceClassLib/AutomationMLBaseInterface/'
    'ExternalDataConnector/ExternalDataReference"><Attribute Name="refURI" '
    'AttributeDataType="xs:anyURI"><Value>tools/milling_spindle_offaxis_d12.toml</Value>'
    '</Attribute><Attribute Name="MIMEType" AttributeDataType="xs:string">'
    "<Value>application/toml</Value></Attribute></ExternalInterface><RoleRequirements "
    'RefBaseRoleClassPath="AutomationMLDMIRoleClassLib/DiscManufacturingEquipment/Tool"/>'
    "</InternalElement>"
)


def test_fuzz_planning_settings(workspace):
    from rmp.settings import PlanOptions, resolve_settings

    folder, lib = workspace / "jobs" / "paper_square", workspace / "cells"
    text = (JOBS / "paper_square" / "job.aml").read_text(encoding="utf-8")
    text = text.replace('<Attribute Name="PlanningSettings">', ALL_SETTINGS, 1)
    ppr = '<ExternalInterface Name="PPR" ID="cell_ppr"'
    original = text.replace(ppr, JOB_TOOL + ppr, 1).encode()
    assert b"BlendDistance" in original and b"job_tool" in original

    @fuzz_settings(120)
    @given(mutated_xml(original, AML_ATTRS))
    def run(data):
        (folder / "job.aml").write_bytes(data)
        loaded = read_or_refuse(lambda: load_job(folder / "job.aml", cells_dir=lib), seen)
        if loaded is not None:
            s = resolve_settings(loaded, PlanOptions(planner="grid"))
            assert 0.1 <= s.corner_speed_deg_s <= 500 and 0 <= s.blend_mm <= 10
            assert s.status is None or 0 <= s.status <= 7
            assert 0 <= s.wrist_margin_deg <= 45 and s.dk > 0 and s.dalpha_step_deg > 0
            assert isinstance(s.compensate, bool)
            assert 1 <= loaded.cell.tool_number <= 16 and 1 <= loaded.cell.load_number <= 16

    seen = Outcomes()
    try:
        run()
    finally:
        (folder / "job.aml").write_bytes((JOBS / "paper_square" / "job.aml").read_bytes())
    seen.check()


def test_fuzz_cell_aml(workspace):
    lib = workspace / "cells"
    cell_file = lib / "kr270_milling" / "cell.aml"
    original = (CELLS / "kr270_milling" / "cell.aml").read_bytes()
    try:

        @fuzz_settings(250)
        @given(mutated_xml(original, AML_ATTRS))
        def run(data):
            cell_file.write_bytes(data)
            cell = read_or_refuse(lambda: load_cell(cell_file, lib), seen)
            if cell is not None:
                assert _finite(cell.T_world_base, cell.home_rad)
                assert 9000 <= np.linalg.norm(cell.gravity_base_mm_s2) <= 10500
                assert cell.approach_mm > 0 and cell.spindle_dwell_s >= 0
                assert cell.deflection_compensation in ("none", "gravity")

        seen = Outcomes()
        run()
        seen.check()
    finally:
        cell_file.write_bytes(original)


# --------------------------------------------------------------------------------------------
# process XML

PROCESS_ATTRS = ("name", "unit", "min", "max", "default", "value", "type", "mode")


@pytest.fixture(scope="module")
def material():
    return find_material(load_materials(CELLS / "materials.toml"), "St 44", None)


def test_fuzz_process_xml(workspace, material):
    target = workspace / "process.xml"
    sources = [(JOBS / job / "process.xml").read_bytes() for job in SHIPPED]

    @fuzz_settings(600)
    @given(st.sampled_from(sources).flatmap(lambda s: mutated_xml(s, PROCESS_ATTRS)))
    def run(data):
        target.write_bytes(data)

        def read():
            return build_process_model(read_process_xml(target), material, 8.0)

        proc = read_or_refuse(read, seen)
        if proc is not None:
            assert proc.dalpha_min_deg < proc.dalpha_max_deg
            assert proc.dalpha_max_deg - proc.dalpha_min_deg <= 360 + 1e-9
            assert 0 < proc.radial_engagement_mm <= proc.tool_diameter_mm
            assert proc.teeth >= 1
            assert _finite(proc.force_vector_N, proc.force_N, proc.offset_mm, proc.offset_abc_deg)
            assert _finite(proc.frames(np.linspace(proc.dalpha_min_deg, proc.dalpha_max_deg, 5)))

    seen = Outcomes()
    run()
    seen.check()


# --------------------------------------------------------------------------------------------
# robot and tool TOML


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def dump_toml(doc: dict) -> str:
    """A TOML writer for the robot and tool documents: top-level tables and arrays of tables
    become sections, everything else inline."""
    lines, sections = [], []
    for key, value in doc.items():
        if isinstance(value, dict):
            sections.append((f"[{json.dumps(key)}]", value))
        elif isinstance(value, list) and value and all(isinstance(x, dict) for x in value):
            sections.extend((f"[[{json.dumps(key)}]]", item) for item in value)
        else:
            lines.append(f"{json.dumps(key)} = {_toml_value(value)}")
    for header, table in sections:
        lines.append(header)
        lines.extend(f"{json.dumps(k)} = {_toml_value(v)}" for k, v in table.items())
    return "\n".join(lines) + "\n"


def _leaves(node, path=()):
    """Every (path, value) in a parsed TOML document, containers included."""
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _leaves(v, (*path, i))


toml_values = st.recursive(
    st.one_of(
        st.booleans(),
        st.integers(min_value=-(10**400), max_value=10**400),
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([0.0, -0.0, 1e308, -1e308, 1e-320, 1.0, -1.0, 1e9, 1e10]),
        st.text(max_size=12),
        st.sampled_from(["N*mm", "N*m", "deg", "rad", "A1"]),
    ),
    lambda inner: st.lists(inner, max_size=7),
    max_leaves=12,
)


@st.composite
def mutated_toml(draw, doc: dict) -> bytes:
    """The document with a few leaves deleted, replaced by random values or nudged (a number
    changed by up to 1 % or 2: often still a valid file)."""
    doc = copy.deepcopy(doc)
    for _ in range(draw(st.integers(0, 3))):
        leaves = [p for p, _v in _leaves(doc) if p]
        path = draw(st.sampled_from(leaves))
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        old = parent[path[-1]]
        op = draw(st.sampled_from(["delete", "replace", "nudge"]))
        if op == "delete" and isinstance(parent, dict):
            del parent[path[-1]]
        elif op == "nudge" and isinstance(old, float) and math.isfinite(old):
            parent[path[-1]] = old * (1 + draw(st.floats(-0.01, 0.01)))
        elif op == "nudge" and isinstance(old, int) and not isinstance(old, bool):
            parent[path[-1]] = old + draw(st.integers(-2, 2))
        else:
            parent[path[-1]] = draw(toml_values)
    text = dump_toml(doc).encode("utf-8")
    if draw(st.integers(0, 4)) == 0:
        text = draw(damaged_bytes(text))
    return text


def test_dump_toml_round_trips_the_shipped_files():
    for f in (ROBOT_FILE, TOOL_FILE):
        doc = tomllib.loads(f.read_text(encoding="utf-8"))
        assert tomllib.loads(dump_toml(doc)) == doc


def test_fuzz_robot_toml(tmp_path):
    target = tmp_path / "robot.toml"
    doc = tomllib.loads(ROBOT_FILE.read_text(encoding="utf-8"))

    @fuzz_settings(300)
    @given(mutated_toml(doc))
    def run(data):
        target.write_bytes(data)
        robot = read_or_refuse(lambda: load_robot(target), seen)
        if robot is not None:
            assert np.all(robot.q_min < robot.q_max) and np.all(robot.qdot_max > 0)
            assert _finite(robot.joint_origins_mm, robot.joint_axes, robot.link_com_mm)
            assert _finite(robot.link_mass_kg, robot.compliance.s_a, robot.compliance.s_max)

    seen = Outcomes()
    run()
    seen.check()


def test_fuzz_end_effector_toml(tmp_path):
    target = tmp_path / "tool.toml"
    doc = tomllib.loads(TOOL_FILE.read_text(encoding="utf-8"))

    @fuzz_settings(200)
    @given(mutated_toml(doc))
    def run(data):
        target.write_bytes(data)
        ee = read_or_refuse(lambda: load_end_effector(target), seen)
        if ee is not None:
            assert ee.mass_kg >= 0 and _finite(ee.com_mm, ee.T_flange_tcp)
            R = ee.T_flange_tcp[:3, :3]
            np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)

    seen = Outcomes()
    run()
    seen.check()


# --------------------------------------------------------------------------------------------
# edge selection against a shipped STL


@pytest.fixture(scope="module")
def square_edges():
    return feature_edges(load_stl(JOBS / "paper_square" / "block.stl"))


coordinates = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-200, 200),
    st.sampled_from([0.0, 43.0, -43.0, 59.0, 60.0, 80.0, -80.0, 1e300, -1e300, 1e6, 2e6]),
)


@st.composite
def edge_requests(draw, edges):
    """Up to five requests: genuine ones (a real edge by id or by its endpoints, with one of its
    faces) mixed with random ids, points and face names."""

    def point():
        if draw(st.booleans()):  # near a real edge endpoint
            e = draw(st.sampled_from(edges))
            base = e.start if draw(st.booleans()) else e.end
            noise = draw(st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3))
            return np.asarray(base) + noise
        return np.array(draw(st.lists(coordinates, min_size=3, max_size=3)))

    def face_of(e):
        n = draw(st.sampled_from(list(e.normals)))
        words = [w for w, v in FACE_WORDS.items() if np.allclose(v, n)]
        return draw(st.sampled_from(words)) if words else "{:.6f} {:.6f} {:.6f}".format(*n)

    ids = st.one_of(st.sampled_from([e.id for e in edges]), st.sampled_from(NASTY), xml_text)
    faces = st.one_of(st.none(), st.sampled_from(NASTY), xml_text)
    requests = []
    for i in range(draw(st.integers(0, 5))):
        label = draw(st.one_of(st.just(f"e{i}"), xml_text))
        if draw(st.booleans()):  # genuine
            e = draw(st.sampled_from(edges))
            by_id = draw(st.booleans())
            tiny = st.lists(st.floats(-0.01, 0.01), min_size=3, max_size=3)
            requests.append(
                EdgeRequest(
                    label=label,
                    edge_id=e.id if by_id else None,
                    start=None if by_id else e.start + draw(tiny),
                    end=None if by_id else e.end + draw(tiny),
                    reverse=draw(st.booleans()),
                    face=face_of(e),
                )
            )
            continue
        by_id = draw(st.booleans())
        requests.append(
            EdgeRequest(
                label=label,
                edge_id=draw(ids) if by_id else None,
                start=None if by_id and draw(st.booleans()) else point(),
                end=None if by_id and draw(st.booleans()) else point(),
                reverse=draw(st.booleans()),
                face=draw(faces),
            )
        )
    return requests


#: the paper square's floor corners A, B, C, D (STL frame, mm)
SQUARE = np.array([[-43, -43, 59], [43, -43, 59], [43, 43, 59], [-43, 43, 59]], float)


@st.composite
def square_paths(draw):
    """1-4 consecutive sides of the paper square in machining order by noisy coordinates: paths
    that join, so the accepted branch and its checks are reached whatever else is drawn."""
    first, n = draw(st.integers(0, 3)), draw(st.integers(1, 4))
    noise = st.lists(st.floats(-0.04, 0.04), min_size=3, max_size=3)
    return [
        EdgeRequest(
            f"s{i}",
            start=SQUARE[i % 4] + draw(noise),
            end=SQUARE[(i + 1) % 4] + draw(noise),
            face="+z",
        )
        for i in range(first, first + n)
    ]


tolerances = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.1, 1e-6, 10.0, 0.0, -1.0, 1e300]),
    st.just(0.1),
)


def test_fuzz_edge_selection(square_edges):
    edges = square_edges

    @fuzz_settings(600)
    @given(st.one_of(edge_requests(edges), square_paths()), tolerances)
    def run(requests, tol):
        selected = read_or_refuse(lambda: select_edges(edges, requests, tol, "job.aml"), seen)
        if selected is None:
            return
        assert 1 <= len(selected) <= len(requests)  # slivers are merged away
        for prev, cur in zip(selected[:-1], selected[1:], strict=True):
            assert np.array_equal(prev.end, cur.start)  # junctions made exact
        by_id = {e.id: e for e in edges}
        for s in selected:
            assert s.length_mm > 0 and _finite(s.start, s.end, s.face_normal)
            assert abs(np.linalg.norm(s.face_normal) - 1) < 1e-12
            e = by_id[s.edge_id]
            assert any(np.allclose(s.face_normal, n) for n in e.normals)
            for p in (s.start, s.end):  # on the feature edge (within the tolerance)
                d = e.end - e.start
                t = np.clip((p - e.start) @ d / (d @ d), 0, 1)
                assert np.linalg.norm(p - (e.start + t * d)) <= tol + 1e-9

    seen = Outcomes()
    run()
    seen.check()


# --------------------------------------------------------------------------------------------
# STL loader (and the feature edges of whatever it accepts)


def _ascii_stl(binary: bytes) -> bytes:
    n = struct.unpack_from("<I", binary, 80)[0]
    record = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec = np.frombuffer(binary, record, n, 84)
    lines = ["solid part"]
    for r in rec:
        lines.append("facet normal {:.7g} {:.7g} {:.7g}".format(*r["n"]))
        lines.append("outer loop")
        lines.extend("vertex {:.7g} {:.7g} {:.7g}".format(*v) for v in r["v"])
        lines.append("endloop")
        lines.append("endfacet")
    lines.append("endsolid part")
    return ("\n".join(lines) + "\n").encode()


@st.composite
def stl_bytes(draw):
    shipped = [
        (JOBS / j / f).read_bytes()
        for j, f in (
            ("paper_square", "block.stl"),
            ("hex_boss", "plate.stl"),
            ("inclined_pocket", "wedge.stl"),
        )
    ]
    base = draw(st.sampled_from(shipped))
    kind = draw(st.sampled_from(["random", "truncated", "flipped", "ascii", "count"]))
    if kind == "random":
        head = draw(st.sampled_from([b"", b"solid ", b"solid x\nfacet normal 0 0 1\n"]))
        return head + draw(st.binary(max_size=600))
    if kind == "truncated":
        return base[: draw(st.integers(0, len(base)))]
    if kind == "flipped":  # overwrite a few bytes of the triangle records: odd geometry
        out = bytearray(base)
        for _ in range(draw(st.integers(1, 6))):
            at = draw(st.integers(84, len(out) - 4))
            out[at : at + 4] = draw(st.binary(min_size=4, max_size=4))
        return bytes(out)
    if kind == "count":  # a binary header whose triangle count disagrees with the file
        out = bytearray(base)
        out[80:84] = struct.pack("<I", draw(st.integers(0, 2**32 - 1)))
        return bytes(out)
    return draw(damaged_bytes(_ascii_stl(base)))


def test_ascii_version_of_a_shipped_stl_reads_like_the_binary(tmp_path):
    binary = (JOBS / "hex_boss" / "plate.stl").read_bytes()
    (tmp_path / "a.stl").write_bytes(_ascii_stl(binary))
    (tmp_path / "b.stl").write_bytes(binary)
    ids_a = [(e.id, e.kind) for e in feature_edges(load_stl(tmp_path / "a.stl"))]
    ids_b = [(e.id, e.kind) for e in feature_edges(load_stl(tmp_path / "b.stl"))]
    assert ids_a == ids_b and len(ids_a) > 10


def test_fuzz_stl_loader(tmp_path):
    target = tmp_path / "part.stl"

    @fuzz_settings(600)
    @given(stl_bytes(), st.sampled_from(["mm", "m", "in", "furlong"]))
    def run(data, unit):
        target.write_bytes(data)

        def read():
            mesh = load_stl(target, unit)
            return mesh, feature_edges(mesh)

        got = read_or_refuse(read, seen)
        if got is not None:
            mesh, edges = got
            assert len(mesh.faces) > 0 and _finite(mesh.vertices, mesh.face_normals)
            for e in edges:
                assert e.length_mm > 0 and _finite(e.start, e.end, e.normals)

    seen = Outcomes()
    run()
    seen.check()
