"""The fold and section grammar: titles and header fields the writer renders parse back."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_krl_writer_reader import square_program

from rmp.krl import grammar, render_krl
from rmp.krl.grammar import (
    corner_title,
    data_field,
    edge_title,
    fold_open,
    parse_data_fields,
    parse_data_ref,
    parse_fold,
    parse_section,
)

_edge = st.integers(0, 10_000)


@given(edge=_edge, edge_id=st.none() | st.text(max_size=30))
def test_edge_titles_parse_to_their_edge(edge, edge_id):
    title = edge_title(edge, edge_id)
    assert title.isascii() and "\n" not in title and ";" not in title
    assert parse_section(title) == (grammar.KIND_EDGE, (edge,))
    assert parse_section(title.lower()) == (grammar.KIND_EDGE, (edge,))


@given(a=_edge, b=_edge)
def test_corner_titles_parse_to_both_edges(a, b):
    assert parse_section(corner_title(a, b)) == (grammar.KIND_CORNER, (a, b))


@pytest.mark.parametrize("title", [grammar.APPROACH, grammar.PLUNGE, grammar.RETRACT, grammar.HOME])
def test_plain_sections_are_their_own_kind(title):
    assert parse_section(title) == (title.lower(), ())
    assert parse_section(f"  {title.lower()} extra") == (title.lower(), ())


@pytest.mark.parametrize(
    "title",
    [grammar.HEADER, grammar.INI, grammar.SPINDLE_ON, grammar.SPINDLE_OFF, grammar.PATH,
     grammar.POINTS, "EDGES", "EDGE x", "CORNER 1", "", None],
)  # fmt: skip
def test_other_titles_are_no_section(title):
    assert parse_section(title) == (None, ())


@given(title=st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126,
                                            blacklist_characters=";"), max_size=30))  # fmt: skip
def test_fold_lines_parse_back(title):
    assert parse_fold(fold_open(title)[1:]) == (True, title.strip())
    assert parse_fold(f"  {fold_open(title)[1:].lower()} ;comment") == (True, title.strip().lower())
    assert parse_fold(grammar.ENDFOLD[1:]) == (False, None)
    assert parse_fold(" not a fold") is None


@given(table=st.sampled_from([grammar.TOOL_DATA, grammar.BASE_DATA]), n=st.integers(0, 64))
def test_header_fields_parse_back(table, n):
    agg = "{X 1.0000,Y -2.0000,Z 250.0000,A 0.00000,B 90.00000,C 0.00000}"
    comment = f" {data_field(table, n, agg)} (flange to TCP)"
    assert parse_data_fields(comment) == [(table, n, agg)]
    assert parse_data_ref(grammar.data_ref(table, n).lower()) == (table, n)


def test_written_folds_balance_and_name_the_program_sections():
    """Every fold the writer opens is closed; the section titles list the program's kinds."""
    prog = square_program(n_per_edge=30)
    for max_lines in (100, 10_000):
        for name, text in render_krl(prog, max_lines=max_lines).items():
            depth, kinds = 0, []
            for line in text.split("\r\n"):
                fold = parse_fold(line[1:]) if line.startswith(";") else None
                if fold is None:
                    continue
                depth += 1 if fold[0] else -1
                assert 0 <= depth <= 1, (name, line)
                if fold[0] and parse_section(fold[1])[0] is not None:
                    kinds.append(parse_section(fold[1])[0])
            assert depth == 0, name
            if name == "paper_square.src" and max_lines > 1000:
                # one fold per run of points of one kind on one edge (corners: at one junction)
                runs = list(zip(prog.kind.tolist(), prog.edge.tolist(), strict=True))
                expected = [r[0] for i, r in enumerate(runs) if i == 0 or r != runs[i - 1]]
                assert kinds == ["home", *expected, "home"]
