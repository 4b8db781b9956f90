"""``rmp edges`` and ``rmp inspect`` as a user runs them: output, warnings, and bad input.

Bad input anywhere in a job must give exactly one stderr line ``error: <file>: <what>``, exit
code 2 and no traceback.
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import CELLS, JOBS


def test_edges_json_lists_merged_edges_with_normals(cli):
    r = cli("edges", "--json", JOBS / "paper_square" / "block.stl")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["feature_angle_deg"] == 30 and doc["unit"] == "mm"
    edges = doc["edges"]
    assert len(edges) == 24 and [e["id"] for e in edges] == [f"E{i}" for i in range(1, 25)]
    for e in edges:
        assert set(e) >= {"id", "start", "end", "length_mm", "normals", "kind"}
        d = np.subtract(e["end"], e["start"])
        assert np.linalg.norm(d) == pytest.approx(e["length_mm"])
        assert len(e["normals"]) == 2
        np.testing.assert_allclose(np.array(e["normals"]) @ d, 0.0, atol=1e-9)
    floor = [e for e in edges if e["start"][2] == 59 and e["end"][2] == 59]
    assert len(floor) == 4 and all(e["length_mm"] == 86 for e in floor)


def test_edges_table_and_a_bad_stl(cli, tmp_path):
    r = cli("edges", JOBS / "hex_boss" / "plate.stl")
    assert r.returncode == 0 and "E30" in r.stdout and "concave" in r.stdout
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"solid x\nfacet normal 0 0 1\nendsolid\n")
    r = cli("edges", bad)
    assert r.returncode == 2
    assert r.stderr.splitlines() == [r.stderr.strip()]
    assert r.stderr.startswith(f"error: {bad}: ")


@pytest.mark.parametrize("name", ["paper_square", "hex_boss", "inclined_pocket"])
def test_inspect_json(cli, name):
    r = cli("inspect", "--json", JOBS / name / "job.aml")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    prod, proc, res = doc["product"], doc["process"], doc["resource"]
    assert prod["l"] == 100 and prod["k_max"] == prod["segments"][-1]["k_end"]
    assert [s["k_start"] for s in prod["segments"][1:]] == [
        s["k_end"] for s in prod["segments"][:-1]
    ]
    assert sum(len(s["edges"]) for s in prod["segments"]) >= len(prod["edges"])
    for e in prod["edges"]:
        assert set(e) >= {"id", "start", "end", "direction", "tool_axis", "length_mm"}
        d = np.subtract(e["end"], e["start"])
        np.testing.assert_allclose(d / np.linalg.norm(d), e["direction"], atol=1e-6)
        assert abs(np.dot(e["direction"], e["tool_axis"])) < 1e-6
    assert (proc["dalpha_min_deg"], proc["dalpha_max_deg"]) == (-180, 180)
    assert proc["force_N"] > 0 and len(proc["force_vector_N"]) == 3
    assert res["robot"] == "KUKA KR 270 R2700 ultra" and res["tool"]
    assert doc["job"]["name"] == name
    if name == "paper_square":
        assert proc["force_N"] == pytest.approx(142.5, abs=1.0)
        assert r.stderr == ""
    if name == "inclined_pocket":  # Listing 1's wrong units: warnings on stderr, not errors
        lines = r.stderr.splitlines()
        assert len(lines) == 2 and all(ln.startswith("warning: ") for ln in lines)
        assert abs(prod["edges"][0]["tool_axis"][2]) < 0.95


def test_inspect_tables(cli):
    r = cli("inspect", JOBS / "paper_square" / "job.aml")
    assert r.returncode == 0, r.stderr
    assert "142.54 N" in r.stdout and "KUKA KR 270 R2700 ultra" in r.stdout


def _job_copy(tmp_path):
    dst = tmp_path / "paper_square"
    shutil.copytree(JOBS / "paper_square", dst)
    return dst


def _edit(path: Path, old: str, new: str):
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))


LAUGHS = (
    '<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
    + "".join(
        f'<!ENTITY lol{i} "{("&lol" + (str(i - 1) if i > 1 else "") + ";") * 10}">'
        for i in range(1, 10)
    )
    + ']><Process name="Milling" type="Edge">&lol9;</Process>'
)


def _malformed(d):
    _edit(d / "job.aml", "</InstanceHierarchy>", "</InstanceHierarchie>")
    return "job.aml", "malformed XML"


def _xxe(d):
    (d / "secret.txt").write_text("TOPSECRET")
    _edit(
        d / "job.aml",
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<?xml version="1.0" encoding="UTF-8"?><!DOCTYPE CAEXFile [<!ENTITY x SYSTEM '
        f'"file://{d / "secret.txt"}">]>',
    )
    _edit(d / "job.aml", "<Value>St 44 / S275JR</Value>", "<Value>&x;</Value>")
    return "job.aml", "DOCTYPE"


def _laughs(d):
    (d / "process.xml").write_text(LAUGHS)
    return "process.xml", "DOCTYPE"


def _outside(d):
    _edit(d / "job.aml", "<Value>block.stl</Value>", "<Value>../../block.stl</Value>")
    return "job.aml", "outside"


def _absolute(d):
    _edit(d / "job.aml", "<Value>process.xml</Value>", f"<Value>{d / 'process.xml'}</Value>")
    return "job.aml", "absolute"


def _url(d):
    _edit(d / "job.aml", "<Value>block.stl</Value>", "<Value>http://example.com/b.stl</Value>")
    return "job.aml", "URL"


def _missing_stl(d):
    (d / "block.stl").unlink()
    return "job.aml", "file not found"


def _broken_stl(d):
    data = bytearray((d / "block.stl").read_bytes())
    (d / "block.stl").write_bytes(bytes(data[:-7]))  # truncated binary
    return "block.stl", "not an STL"


def _off_mesh(d):
    _edit(d / "job.aml", "<Value>59</Value>", "<Value>58</Value>")
    return "job.aml", "no feature edge"


def _zero_length(d):
    _edit(
        d / "job.aml",
        '<Attribute Name="x" Unit="mm" AttributeDataType="xs:double"><Value>43</Value>',
        '<Attribute Name="x" Unit="mm" AttributeDataType="xs:double"><Value>-43</Value>',
    )
    return "job.aml", "zero length"


def _non_numeric(d):
    _edit(d / "process.xml", 'default="1000"', 'default="1000rpm"')
    return "process.xml", "not a number"


def _out_of_range(d):
    _edit(d / "process.xml", 'max="15000" default="1000"', 'max="15000" default="20000"')
    return "process.xml", "above max"


@pytest.mark.parametrize(
    "breaker",
    [
        _malformed,
        _xxe,
        _laughs,
        _outside,
        _absolute,
        _url,
        _missing_stl,
        _broken_stl,
        _off_mesh,
        _zero_length,
        _non_numeric,
        _out_of_range,
    ],
)
def test_bad_input_gives_one_error_line_and_exit_2(cli, tmp_path, breaker):
    d = _job_copy(tmp_path)
    file, words = breaker(d)
    r = cli("inspect", d / "job.aml", "--cells", CELLS)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"error: {d / file}: "), lines[0]
    assert words in lines[0]
    assert "Traceback" not in r.stderr and "TOPSECRET" not in r.stderr + r.stdout
    assert r.stdout == ""


PIPE_HEAD = """
import json, subprocess, sys
cmd = [sys.executable, "-c", "from rmp.cli import main; main()", *sys.argv[1:]]
p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
first = p.stdout.readline()
p.stdout.close()  # the reader goes away, as `| head -1` does
err = p.stderr.read()
print(json.dumps([p.wait(), first.decode(), err.decode()]))
"""


@pytest.mark.parametrize(
    "args",
    [
        ("inspect", JOBS / "paper_square" / "job.aml"),
        ("inspect", "--json", JOBS / "paper_square" / "job.aml"),
        ("edges", JOBS / "hex_boss" / "plate.stl"),
        ("edges", "--json", JOBS / "hex_boss" / "plate.stl"),
    ],
)
def test_a_closed_pipe_ends_quietly_with_exit_0(args):
    r = subprocess.run(
        [sys.executable, "-c", PIPE_HEAD, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    code, first, err = json.loads(r.stdout)
    assert (code, err) == (0, "") and first.strip(), r.stdout + r.stderr


def test_inspect_tables_print_full_values(cli):
    """Every coordinate of ``--json`` appears whole in the tables (nothing cut to fit)."""
    job = JOBS / "inclined_pocket" / "job.aml"
    doc = json.loads(cli("inspect", "--json", job).stdout)
    r = cli("inspect", job)
    assert r.returncode == 0 and "…" not in r.stdout
    tokens = set(r.stdout.replace("(", " ").replace(")", " ").replace(",", " ").split())
    for e in doc["product"]["edges"]:
        for x in (*e["start"], *e["end"], *e["tool_axis"]):
            text = f"{x:.3f}"
            assert (text[1:] if text == "-0.000" else text) in tokens
    td = doc["resource"]["T_world_part"]
    assert f"{td[0][3]:.3f}" in tokens and f"{td[1][3]:.3f}" in tokens
    assert "BASE_DATA[1]" in r.stdout and "LOAD_DATA[1]" in r.stdout and "$ANOUT[1]" in r.stdout
