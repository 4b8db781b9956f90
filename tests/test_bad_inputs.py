"""Broken and hostile inputs through the ``rmp`` command line: one clear error line, nothing else.

The corpus is ``tests/bad_inputs/cases.toml`` (its header describes the format). Every case is
built in its own folder from a shipped job and a copy of the cells library, then run as a
subprocess; the runs go through a small thread pool (each is a separate interpreter), and each
test waits for its own case. A case must give its exit code (2 bad input, 3 infeasible task),
exactly one stderr line ``error: <the file that is wrong>: <problem>``, no traceback, nothing on
stdout, and must write nothing: no ``--out`` folder and no other new file.
"""

from __future__ import annotations

import gzip
import os
import random
import re
import shutil
import struct
import subprocess
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from conftest import JOBS, REPO, run_rmp

from rmp.errors import InputError

CORPUS = Path(__file__).resolve().parent / "bad_inputs"
CASES: list[dict] = tomllib.loads((CORPUS / "cases.toml").read_text(encoding="utf-8"))["case"]
KEYS = {"name", "base", "command", "target", "args", "exit", "file", "error", "edit", "op"}
KEYS |= {"secret", "xfail"}
COMMANDS = ("plan", "inspect", "edges")
#: a case still running after this is a hang (they take about a second)
TIMEOUT_S = 120
#: binary STL record: normal, three vertices, attribute
STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])


# --------------------------------------------------------------------------------------------
# building a case


def _apply_edit(root: Path, edit: dict) -> None:
    f = root / edit["file"]
    text = f.read_text(encoding="utf-8")
    count = text.count(edit["old"])
    assert count == 1, f"edit of {edit['file']}: {edit['old']!r} occurs {count} times"
    new = edit["new"]
    if "repeat" in edit:  # a long value: "{repeat}" in new stands for text * count
        new = new.replace("{repeat}", edit["repeat"]["text"] * edit["repeat"]["count"])
    f.write_text(text.replace(edit["old"], new), encoding="utf-8")


def _stl_records(f: Path) -> np.ndarray:
    data = f.read_bytes()
    n = struct.unpack_from("<I", data, 80)[0]
    assert len(data) == 84 + 50 * n, f"{f} is not a binary STL"
    return np.frombuffer(data, STL_RECORD, n, 84).copy()


def _write_stl(f: Path, header: bytes, records: np.ndarray) -> None:
    f.write_bytes(header[:80] + struct.pack("<I", len(records)) + records.tobytes())


def _apply_op(root: Path, op: dict) -> None:
    f = root / op["file"]
    kind = op["op"]
    if kind == "gzip":
        f.write_bytes(gzip.compress(f.read_bytes(), mtime=0))
    elif kind == "utf16":
        f.write_bytes(f.read_text(encoding="utf-8").encode("utf-16"))
    elif kind == "empty":
        f.write_bytes(b"")
    elif kind == "delete":
        f.unlink()
    elif kind == "truncate":
        f.write_bytes(f.read_bytes()[: op["size"]])
    elif kind == "sparse":  # a hole: the file has the size without using the disk space
        with f.open("r+b") as fh:
            fh.truncate(op["size"])
    elif kind == "pattern":  # head + body * count + tail: long runs, deep nesting
        f.write_bytes((op["head"] + op["body"] * op["count"] + op.get("tail", "")).encode())
    elif kind == "garbage":
        f.write_bytes(random.Random(op["seed"]).randbytes(op["size"]))
    elif kind == "copy":
        shutil.copyfile(root / op["from"], f)
    elif kind == "symlink":
        f.unlink(missing_ok=True)
        f.symlink_to(op["to"])
    elif kind == "mkfifo":
        f.unlink(missing_ok=True)
        os.mkfifo(f)
    elif kind == "stl_nan":
        rec = _stl_records(f)
        rec["v"][0, 0, 0] = np.nan
        _write_stl(f, f.read_bytes()[:80], rec)
    elif kind == "stl_zero_area":  # every triangle degenerate (v2 = v1), vertices still spread
        rec = _stl_records(f)
        rec["v"][:, 2] = rec["v"][:, 1]
        _write_stl(f, f.read_bytes()[:80], rec)
    elif kind == "stl_scale":  # the part drawn in another unit: every coordinate times factor
        rec = _stl_records(f)
        rec["v"] *= np.float32(op["factor"])
        _write_stl(f, f.read_bytes()[:80], rec)
    elif kind == "stl_count":
        head = bytearray(f.read_bytes()[:84])
        head[80:84] = struct.pack("<I", op["count"])
        f.write_bytes(bytes(head))
        with f.open("r+b") as fh:
            fh.truncate(84 + 50 * op["count"])
    else:
        raise AssertionError(f"unknown op {kind!r}")


def build_case(case: dict, root: Path) -> None:
    """The case folder: the base job in ``job/``, the cells library, overlay, edits, ops."""
    root.mkdir(parents=True)
    shutil.copytree(JOBS / case.get("base", "paper_square"), root / "job")
    shutil.copytree(REPO / "cells", root / "cells")
    overlay = CORPUS / case["name"]
    if overlay.is_dir():
        shutil.copytree(overlay, root, dirs_exist_ok=True)
    for edit in case.get("edit", []):
        _apply_edit(root, edit)
    for op in case.get("op", []):
        _apply_op(root, op)


def command_line(case: dict, root: Path) -> list[str]:
    command = case.get("command", "plan")
    target = str(root / case.get("target", "job/job.aml"))
    args = [str(a) for a in case.get("args", [])]
    if command == "plan":
        return ["plan", target, "--out", str(root / "out"), "--planner", "grid", *args]
    return [command, target, *args]


# --------------------------------------------------------------------------------------------
# running the corpus


@dataclass
class Run:
    root: Path
    returncode: int
    stdout: str
    stderr: str
    before: set[str] = field(default_factory=set)
    after: set[str] = field(default_factory=set)


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def run_case(case: dict, root: Path) -> Run:
    build_case(case, root)
    before = _tree(root)
    try:
        proc = run_rmp(*command_line(case, root), cwd=root, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:  # a hang: reported by the test, not raised in the pool
        return Run(root, -1, "", f"rmp did not finish within {TIMEOUT_S} s\n", before, before)
    return Run(root, proc.returncode, proc.stdout, proc.stderr, before, _tree(root))


@pytest.fixture(scope="module")
def corpus(request, tmp_path_factory):
    """Futures of the runs of the cases selected in this session, keyed by case name."""
    wanted = set()
    for item in request.session.items:
        spec = getattr(item, "callspec", None)
        if getattr(item, "module", None) is request.module and spec and "case" in spec.params:
            wanted.add(spec.params["case"]["name"])
    base = tmp_path_factory.mktemp("bad_inputs")
    workers = max(2, min(6, (os.cpu_count() or 2) + 1))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {
            c["name"]: pool.submit(run_case, c, base / c["name"])
            for c in CASES
            if c["name"] in wanted
        }
        yield futures
        for f in futures.values():
            f.cancel()


def _expected_paths(root: Path, name: str) -> set[str]:
    if name.startswith("--"):  # a command-line option
        return {name}
    return {str(root / name), str(root.resolve() / name), os.path.realpath(root / name)}


def _params():
    out = []
    for c in CASES:
        marks = [pytest.mark.xfail(reason=c["xfail"], strict=True)] if "xfail" in c else []
        out.append(pytest.param(c, id=c["name"], marks=marks))
    return out


@pytest.mark.parametrize("case", _params())
def test_bad_input_gives_one_clear_error_and_writes_nothing(case, corpus):
    run = corpus[case["name"]].result()
    where = f"{case['name']}: exit {run.returncode}, stderr {run.stderr!r}"
    assert "Traceback" not in run.stderr + run.stdout, where
    assert run.returncode == case["exit"], where
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and run.stderr.endswith("\n"), where
    line = lines[0]
    prefixes = [f"error: {p}: " for p in _expected_paths(run.root, case["file"])]
    prefix = next((p for p in prefixes if line.startswith(p)), None)
    assert prefix is not None, f"{where}: the error does not name {case['file']}"
    problem = line[len(prefix) :]
    assert re.search(case["error"], problem), f"{where}: {problem!r} !~ {case['error']!r}"
    assert run.stdout == "", where
    assert not (run.root / "out").exists(), f"{where}: --out was created"
    assert run.after == run.before, f"{where}: wrote {sorted(run.after - run.before)}"
    if "secret" in case:
        assert case["secret"] not in run.stderr + run.stdout, where


# --------------------------------------------------------------------------------------------
# the manifest itself


def test_corpus_manifest_is_complete_and_consistent():
    names = [c["name"] for c in CASES]
    assert len(names) == len(set(names)) and len(names) >= 30
    for c in CASES:
        assert set(c) <= KEYS and {"name", "exit", "file", "error"} <= set(c), c["name"]
        assert c.get("command", "plan") in COMMANDS and c["exit"] in (2, 3), c["name"]
        re.compile(c["error"])
    folders = {p.name for p in CORPUS.iterdir() if p.is_dir()}
    assert folders <= set(names), f"folders without a case: {sorted(folders - set(names))}"
    # every case is either a folder of files or edits/ops of a shipped job, or CLI options
    for c in CASES:
        assert (
            c["name"] in folders or c.get("edit") or c.get("op") or c.get("args") or c.get("target")
        ), c["name"]


def test_corpus_covers_the_required_kinds_of_bad_input():
    required = {
        "job_not_xml",
        "job_xml_not_caex",
        "job_wrong_schema_version",
        "job_xxe_external_entity",
        "job_billion_laughs",
        "stl_ref_absolute",
        "stl_ref_url",
        "stl_ref_dotdot",
        "stl_missing",
        "stl_empty",
        "stl_binary_garbage",
        "stl_nan_coordinate",
        "stl_zero_area",
        "edge_not_on_mesh",
        "edge_zero_length",
        "edge_sliver_cannot_be_merged",
        "stl_in_metres_read_as_mm",
        "edge_duplicate",
        "process_missing_parameter",
        "process_negative_parameter",
        "process_non_numeric_parameter",
        "process_unknown_unit",
        "process_range_min_above_max",
        "process_tool_diameter_zero",
        "workpiece_out_of_reach",
        "time_limit_zero",
    }
    assert required <= {c["name"] for c in CASES}


def test_a_built_case_differs_from_its_base_only_as_described(tmp_path):
    """The builder itself: an edit changes exactly its text, ops do what they say."""
    case = next(c for c in CASES if c["name"] == "stl_zero_area")
    build_case(case, tmp_path / "a")
    rec = _stl_records(tmp_path / "a" / "job" / "block.stl")
    good = _stl_records(JOBS / "paper_square" / "block.stl")
    assert len(rec) == len(good) and np.array_equal(rec["v"][:, :2], good["v"][:, :2])
    area = np.linalg.norm(
        np.cross(rec["v"][:, 1] - rec["v"][:, 0], rec["v"][:, 2] - rec["v"][:, 0])
    )
    assert area == 0
    case = next(c for c in CASES if c["name"] == "process_tool_diameter_zero")
    build_case(case, tmp_path / "b")
    a = (tmp_path / "b" / "job" / "process.xml").read_text().splitlines()
    b = (JOBS / "paper_square" / "process.xml").read_text().splitlines()
    assert [x for x, y in zip(a, b, strict=True) if x != y] == [
        '  <Parameter name="ToolDiameter" unit="mm" default="0"/>'
    ]
    case = next(c for c in CASES if c["name"] == "stl_too_many_triangles")
    build_case(case, tmp_path / "c")
    stl = tmp_path / "c" / "job" / "block.stl"
    assert stl.stat().st_size == 84 + 50 * 2_000_001
    assert struct.unpack_from("<I", stl.read_bytes()[:84], 80)[0] == 2_000_001


# --------------------------------------------------------------------------------------------
# the limits (docs/limits.md): each exists, gives one clear line, and the page matches the code


def _doc_line(text: str, needle: str) -> str:
    lines = [line for line in text.splitlines() if needle in line]
    assert lines, f"docs/limits.md does not mention {needle}"
    return lines[0]


def test_limits_page_states_the_values_of_the_code():
    from rmp.io.safexml import MAX_XML_BYTES, format_size
    from rmp.io.units import MAX_INTEGER_DIGITS, MAX_MAGNITUDE
    from rmp.process.listing import MAX_ANGLE_DEG, MAX_OFFSET_MM, MAX_TEETH, PARAMETER_RANGES
    from rmp.process.materials import MAX_MATERIALS_BYTES
    from rmp.product import MAX_PATH_EDGES, MAX_STL_BYTES, MAX_TRIANGLES
    from rmp.product.stl import MAX_COORD_MM
    from rmp.resource.files import MAX_ABS_VALUE
    from rmp.resource.files import MAX_FILE_BYTES as MAX_TOML_BYTES
    from rmp.rmpspace.build import MAX_GRID_STATES

    doc = (REPO / "docs" / "limits.md").read_text(encoding="utf-8")
    sizes = {
        "rmp.io.safexml.MAX_XML_BYTES": MAX_XML_BYTES,
        "rmp.product.stl.MAX_STL_BYTES": MAX_STL_BYTES,
        "rmp.process.materials.MAX_MATERIALS_BYTES": MAX_MATERIALS_BYTES,
        "rmp.resource.files.MAX_FILE_BYTES": MAX_TOML_BYTES,
    }
    for name, value in sizes.items():
        assert f"| {format_size(value)} |" in _doc_line(doc, f"`{name}`"), name
    assert f"| {MAX_TRIANGLES:,} |" in _doc_line(doc, "`rmp.product.stl.MAX_TRIANGLES`")
    assert f"At most {MAX_PATH_EDGES:,} edges" in doc
    assert f"At most {MAX_GRID_STATES:,} states" in doc
    assert f"the limit of {MAX_GRID_STATES} states" in doc
    for kind, value in MAX_MAGNITUDE.items():
        label = {
            "speed": "spindle speed",
            "rotation_rate": "rotation rate",
            "angular_speed": "angular speed",
        }.get(kind, kind)
        assert f"| {label} | {value:g} |" in doc, kind
    assert f"at most {MAX_INTEGER_DIGITS} digits" in doc
    assert f"limited to {MAX_COORD_MM:g} mm" in doc
    for name, (lo, hi, unit) in PARAMETER_RANGES.items():
        assert f"{lo:g} … {hi:g} {unit}" in _doc_line(doc, f"`{name}`"), name
    assert f"1 … {MAX_TEETH}" in doc and f"±{MAX_OFFSET_MM:g} mm" in doc
    assert f"±{MAX_ANGLE_DEG:g} deg" in doc and f"±{MAX_ABS_VALUE:g}" in doc


def test_machining_path_edge_limit_gives_one_line():
    from rmp.product import MAX_PATH_EDGES, EdgeRequest, feature_edges, load_stl, select_edges

    edges = feature_edges(load_stl(JOBS / "paper_square" / "block.stl"))
    requests = [EdgeRequest(f"e{i}", edge_id="E1") for i in range(MAX_PATH_EDGES + 1)]
    with pytest.raises(InputError) as info:
        select_edges(edges, requests, 0.1, "job.aml")
    assert info.value.one_line() == (
        f"job.aml: the machining path has {MAX_PATH_EDGES + 1} edges, more than the limit of "
        f"{MAX_PATH_EDGES}"
    )


def test_stl_triangle_limit_from_the_header_and_from_ascii(tmp_path):
    from rmp.product import load_stl

    binary = tmp_path / "b.stl"
    shutil.copyfile(JOBS / "paper_square" / "block.stl", binary)
    n = len(_stl_records(binary))
    for f in (binary, _ascii_copy(binary, tmp_path / "a.stl")):
        with pytest.raises(InputError) as info:
            load_stl(f, max_triangles=n - 1)
        assert info.value.message == f"STL has {n} triangles, more than the limit of {n - 1}"
        assert len(load_stl(f, max_triangles=n).faces) > 0


def _ascii_copy(binary: Path, out: Path) -> Path:
    rec = _stl_records(binary)
    lines = ["solid part"]
    for r in rec:
        lines += ["facet normal {:.7g} {:.7g} {:.7g}".format(*r["normal"]), "outer loop"]
        lines += ["vertex {:.7g} {:.7g} {:.7g}".format(*v) for v in r["v"]]
        lines += ["endloop", "endfacet"]
    out.write_text("\n".join([*lines, "endsolid part", ""]), encoding="ascii")
    return out


def test_size_caps_are_checked_before_reading(tmp_path):
    from rmp.io.safexml import format_size, read_capped

    big = tmp_path / "big.xml"
    big.write_bytes(b"<r/>")
    with big.open("r+b") as fh:
        fh.truncate(100 << 20)  # a 100 MiB hole: refused from its size
    with pytest.raises(InputError) as info:
        read_capped(big, 1 << 20, "job file")
    assert info.value.message == "job file is larger than the 1 MiB limit"
    assert [format_size(n) for n in (100, 1536, 16 << 20, 3 << 30)] == [
        "100 bytes",
        "1.5 KiB",
        "16 MiB",
        "3 GiB",
    ]


def test_grid_limit_gives_one_line():
    from rmp.job import load_job
    from rmp.rmpspace import GridSpec, RmpSpace
    from rmp.rmpspace.build import MAX_GRID_STATES, grid_axes

    space = RmpSpace.from_job(load_job(JOBS / "paper_square" / "job.aml"))
    k, a = grid_axes(space, GridSpec(dk=1.0, dalpha_step_deg=1.0))
    assert (len(k), len(a)) == (401, 361)
    with pytest.raises(InputError) as info:
        grid_axes(space, GridSpec(dk=0.001, dalpha_step_deg=1.0))
    assert "\n" not in info.value.one_line()
    assert info.value.message == (
        f"cost map of 400001 x 361 = {400001 * 361} states exceeds the limit of {MAX_GRID_STATES} "
        "states; use a coarser grid (--dk, --dalpha-step or the job's PlanningSettings)"
    )
    with pytest.raises(InputError) as info:
        grid_axes(space, GridSpec(dk=1.0, dalpha_step_deg=0.2), "--dalpha-step")
    assert info.value.one_line() == (
        "--dalpha-step: cost map of 1801 tool rotations exceeds the limit of 1441 (0.25 deg over "
        "a full turn); use a coarser --dalpha-step or DalphaStep"
    )
