"""Edge selection: by id / by snapped coordinates, direction, machined face, path checks."""

import numpy as np
import pytest
from conftest import JOBS

from rmp.errors import InputError
from rmp.product import EdgeRequest, feature_edges, load_stl, parse_face, select_edges

A, B, C, D = (
    np.array(p, float) for p in ([-43, -43, 59], [43, -43, 59], [43, 43, 59], [-43, 43, 59])
)


@pytest.fixture(scope="module")
def edges():
    return feature_edges(load_stl(JOBS / "paper_square" / "block.stl"))


def _id(edges, p, q):
    for e in edges:
        if {tuple(e.start), tuple(e.end)} == {tuple(p), tuple(q)}:
            return e.id
    raise AssertionError("no such edge")


def _req(label, p=None, q=None, **kw):
    return EdgeRequest(
        label,
        start=None if p is None else np.asarray(p, float),
        end=None if q is None else np.asarray(q, float),
        **kw,
    )


def test_square_by_coordinates_snaps_and_orients(edges):
    noisy = [A + [0.04, -0.03, 0.02], B, C + [0, 0.05, 0], D]
    reqs = [_req(n, noisy[i], noisy[(i + 1) % 4], face="+z") for i, n in enumerate("ABCD")]
    sel = select_edges(edges, reqs, 0.1)
    np.testing.assert_allclose([s.start for s in sel], [A, B, C, D])
    np.testing.assert_allclose([s.end for s in sel], [B, C, D, A])
    for s in sel:
        np.testing.assert_allclose(s.tool_axis, [0, 0, -1])  # into the pocket floor
        assert s.length_mm == pytest.approx(86.0)
    assert [s.edge_id for s in sel] == [
        _id(edges, A, B),
        _id(edges, B, C),
        _id(edges, C, D),
        _id(edges, D, A),
    ]


def test_by_id_direction_and_reverse(edges):
    eid = _id(edges, D, C)  # stored start is the smaller endpoint: D (-43, 43) < C (43, 43)
    fwd = select_edges(edges, [EdgeRequest("x", edge_id=eid, face="top")])[0]
    rev = select_edges(edges, [EdgeRequest("x", edge_id=eid.lower(), reverse=True, face="+z")])[0]
    np.testing.assert_allclose([fwd.start, fwd.end], [D, C])
    np.testing.assert_allclose([rev.start, rev.end], [C, D])
    np.testing.assert_allclose(rev.direction, [-1, 0, 0])


def test_machined_face_choice_by_word_and_vector(edges):
    eid = _id(edges, A, B)  # floor (+z) and pocket wall (normal +y, facing the pocket)
    wall = select_edges(edges, [EdgeRequest("w", edge_id=eid, face="0 1 0.2")])[0]
    floor = select_edges(edges, [EdgeRequest("f", edge_id=eid, face="+z")])[0]
    np.testing.assert_allclose(wall.tool_axis, [0, -1, 0])
    np.testing.assert_allclose(floor.tool_axis, [0, 0, -1])
    with pytest.raises(InputError, match="no adjacent face faces"):
        select_edges(edges, [EdgeRequest("f", edge_id=eid, face="-z")])
    with pytest.raises(InputError, match="ambiguous"):
        select_edges(edges, [EdgeRequest("f", edge_id=eid, face="0 1 1")])
    with pytest.raises(InputError, match="name the machined face"):
        select_edges(edges, [EdgeRequest("f", edge_id=eid)])


def test_part_of_an_edge_by_coordinates(edges):
    s = select_edges(edges, [_req("half", A, [0, -43, 59], face="+z")])[0]
    np.testing.assert_allclose([s.start, s.end], [A, [0, -43, 59]])


def test_parse_face():
    np.testing.assert_allclose(parse_face(" -X ", "e", None), [-1, 0, 0])
    np.testing.assert_allclose(parse_face("0, 3, 4", "e", None), [0, 0.6, 0.8])
    for bad in ("up", "0 0 0", "1 2", "a b c"):
        with pytest.raises(InputError):
            parse_face(bad, "e", None)


@pytest.mark.parametrize(
    "reqs, words",
    [
        ([EdgeRequest("x", edge_id="E99", face="+z")], "not a feature edge"),
        ([_req("x", [0, 0, 59], [10, 0, 59], face="+z")], "no feature edge"),
        ([_req("x", A + [0, 0.5, 0], B, face="+z")], "no feature edge"),
        ([_req("x", A, A + [0.05, 0, 0], face="+z")], "zero length"),
        ([_req("x", A, B, face="+z"), _req("y", B, A, face="+z")], "same edge"),
        ([_req("x", A, B, face="+z"), _req("y", D, C, face="+z")], "do not join"),
        ([_req("x", A, B, face="+z"), _req("y", C, B, face="+z")], "reverse 'y'"),
        (
            [_req("x", A, B, face="+z"), _req("y", B, B + [0, 0, 1], face="-x")],
            "different tool axes",
        ),
        ([_req("x", A)], "both Start and End"),
        ([], "selects no edges"),
    ],
)
def test_bad_selections(edges, reqs, words):
    with pytest.raises(InputError) as exc:
        select_edges(edges, reqs, 0.1, "job.aml")
    assert words in exc.value.message and exc.value.path == "job.aml"


def test_junctions_are_exact(edges):
    sel = select_edges(
        edges,
        [_req("x", A, B + [0.05, 0, 0], face="+z"), _req("y", B + [0, 0.05, 0], C, face="+z")],
        0.1,
    )
    np.testing.assert_array_equal(sel[0].end, sel[1].start)
