"""The array formatter of costmap.csv against Python's own fixed-decimal formatting."""

from __future__ import annotations

import numpy as np
import pytest

from rmp.output.fixed import csv_lines, fixed_field, text_field


def _reference(x, decimals: int) -> list[str]:
    """``"%.{d}f" % (round(x, d) + 0.0)`` value by value (the formatting of path.csv)."""
    return [f"{v:.{decimals}f}" for v in (np.round(x, decimals) + 0.0).tolist()]


def _texts(field: np.ndarray) -> list[str]:
    return [bytes(row).rstrip(b"\0").replace(b"\0", b"").decode() for row in field]


@pytest.mark.parametrize("decimals", [1, 4, 5, 6, 7])
def test_fixed_field_matches_python_formatting(decimals):
    rng = np.random.default_rng(decimals)
    x = np.concatenate(
        [
            rng.normal(0.0, 1.0, 3000),
            rng.normal(0.0, 1e-6, 1000),  # tiny values: -0 must print as 0
            rng.uniform(-2e4, 2e4, 1000),
            np.round(rng.uniform(-5, 5, 500), decimals) + 0.5 * 10.0**-decimals,  # halfway cases
            [0.0, -0.0, np.nan, 1.0, -1.0, 9.99999999, -9.99999999, 123456.0],
        ]
    )
    assert _texts(fixed_field(x, decimals)) == _reference(x, decimals)


def test_fixed_field_falls_back_beyond_exact_range():
    x = np.array([1e12, -3e14, np.inf, -np.inf, np.nan, 0.25])
    assert _texts(fixed_field(x, 6)) == _reference(x, 6)


def test_csv_lines_joins_fields_and_drops_padding():
    x = np.array([1.5, -0.25, np.nan])
    lines = csv_lines([fixed_field(x, 2), text_field([b"1", b"0", b"1"], 3), fixed_field(-x, 1)])
    expected = "".join(
        f"{a},{b},{c}\n" for a, b, c in zip(_reference(x, 2), "101", _reference(-x, 1), strict=True)
    )
    assert lines.decode() == expected


def test_empty_field():
    assert fixed_field(np.empty(0), 4).shape[0] == 0
