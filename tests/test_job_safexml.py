"""Safe XML reading and refURI resolution (FACTS §4): hostile input fails closed, one line."""

import os

import pytest

from rmp.errors import InputError
from rmp.io.safexml import parse_xml_bytes, read_xml, resolve_ref

OK = b'<?xml version="1.0" encoding="UTF-8"?>\n<Process name="x"><a>1</a></Process>\n'


def _err(data: bytes) -> str:
    with pytest.raises(InputError) as exc:
        parse_xml_bytes(data, "f.xml")
    msg = exc.value.one_line()
    assert "\n" not in msg and msg.startswith("f.xml: ")
    return msg


def test_plain_xml_parses_with_and_without_bom():
    assert parse_xml_bytes(OK).tag == "Process"
    assert parse_xml_bytes(b"\xef\xbb\xbf" + OK).get("name") == "x"


def test_xxe_external_entity_is_rejected_and_never_read(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOPSECRET")
    data = (
        f'<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file://{secret}">]><r>&x;</r>'
    ).encode()
    msg = _err(data)
    assert "DOCTYPE" in msg and "TOPSECRET" not in msg


def test_billion_laughs_is_rejected():
    lol = '<!ENTITY a0 "lol">' + "".join(
        f'<!ENTITY a{i} "{("&a" + str(i - 1) + ";") * 10}">' for i in range(1, 10)
    )
    assert "DOCTYPE" in _err(f"<!DOCTYPE r [{lol}]><r>&a9;</r>".encode())


@pytest.mark.parametrize(
    "data, words",
    [
        (b"", "empty"),
        (b"  \n\t ", "empty"),
        (b"<!doctype r><r/>", "DOCTYPE"),  # lower case too
        (b"<r>\xff\xfe bad</r>", "UTF-8"),
        (b'<?xml version="1.0" encoding="ISO-8859-1"?><r/>', "UTF-8"),
        ("<r/>".encode("utf-16"), "UTF-8"),
        (b"<r><unclosed></r>", "malformed"),
        (b"<r>&undefined;</r>", "malformed"),
        (b"\x1f\x8b\x08\x00garbage", "compressed"),
        (b"<r>\x00</r>", "NUL"),
        (b"just text", "malformed"),
    ],
)
def test_bad_bytes_give_one_line_input_error(data, words):
    assert words in _err(data)


def test_size_cap(tmp_path):
    f = tmp_path / "big.xml"
    f.write_bytes(b"<r>" + b" " * 2000 + b"</r>")
    assert read_xml(f, max_bytes=4096).tag == "r"
    with pytest.raises(InputError, match="larger than"):
        read_xml(f, max_bytes=1024)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(InputError, match="not found"):
        read_xml(tmp_path / "nope.xml")
    with pytest.raises(InputError, match="not a regular file"):
        read_xml(tmp_path)


@pytest.fixture
def tree(tmp_path):
    root = tmp_path / "job"
    (root / "sub").mkdir(parents=True)
    (root / "part.stl").write_text("x")
    (root / "sub" / "p q.xml").write_text("x")
    (tmp_path / "outside.stl").write_text("x")
    return root


def _resolve(ref, root):
    return resolve_ref(ref, base_dir=root, root=root, source=root / "job.aml", what="STL")


def test_relative_references_resolve_inside_the_root(tree):
    assert _resolve("part.stl", tree) == (tree / "part.stl").resolve()
    assert _resolve("sub/../part.stl", tree) == (tree / "part.stl").resolve()
    assert _resolve("sub/p%20q.xml", tree) == (tree / "sub" / "p q.xml").resolve()


@pytest.mark.parametrize(
    "ref, words",
    [
        ("../outside.stl", "outside"),
        ("sub/../../outside.stl", "outside"),
        ("%2e%2e/outside.stl", "outside"),
        ("/etc/passwd", "absolute"),
        ("%2Fetc/passwd", "absolute"),
        ("~/part.stl", "absolute"),
        ("http://example.com/part.stl", "URL"),
        ("file:///etc/passwd", "URL"),
        ("C:/part.stl", "URL or a drive"),
        ("C:part.stl", "URL or a drive"),
        ("sub\\..\\part.stl", "backslash"),
        ("part.stl%00.xml", "control"),
        ("", "empty"),
        ("missing.stl", "not found"),
        ("sub", "not a regular file"),
    ],
)
def test_bad_references_are_rejected(tree, ref, words):
    with pytest.raises(InputError) as exc:
        _resolve(ref, tree)
    assert words in exc.value.message
    assert exc.value.path == str(tree / "job.aml")


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="no symlinks on this platform")
def test_symlink_out_of_the_root_is_rejected(tree):
    link = tree / "link.stl"
    link.symlink_to(tree.parent / "outside.stl")
    with pytest.raises(InputError, match="outside"):
        _resolve("link.stl", tree)
