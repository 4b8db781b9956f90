"""The E6POS texts of a program, formatted row by row, against :func:`e6pos_aggregate` value by
value: the same text for every value, ``-0`` and the values that round to it included."""

from __future__ import annotations

import numpy as np

from rmp.krl.writer import _E6POS, _no_negative_zero, e6pos_aggregate


def test_row_format_is_the_aggregate_of_every_point():
    rng = np.random.default_rng(11)
    n = 4000
    xyz = rng.uniform(-3000.0, 3000.0, (n, 3))
    abc = rng.uniform(-180.0, 180.0, (n, 3))
    xyz[::7] = rng.normal(0.0, 1e-4, (len(xyz[::7]), 3))  # about the rounding to -0.0000
    abc[::5] = rng.normal(0.0, 1e-5, (len(abc[::5]), 3))
    xyz[1], abc[1] = [-0.0, -0.00005, 0.00005], [-0.0, -0.000005, -0.0000049999]
    s, t = rng.integers(0, 8, n), rng.integers(0, 64, n)
    x4, a5 = _no_negative_zero(xyz, 4), _no_negative_zero(abc, 5)
    rows = [_E6POS % (*x4[i], *a5[i], s[i], t[i]) for i in range(n)]
    expected = [e6pos_aggregate(xyz[i], abc[i], s[i], t[i]) for i in range(n)]
    assert rows == expected
    assert any("X 0.0000" in r for r in expected[::7])
