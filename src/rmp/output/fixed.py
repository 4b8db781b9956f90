"""Fixed-decimal CSV text of whole arrays at once: the bytes ``"%.{d}f" % (round(x, d) + 0.0)``
gives for every value (``-0`` written as ``0``, NaN as ``nan``), built with integer arithmetic.

A value rounds to ``m = rint(x · 10^d)`` (what ``np.round`` computes), and the decimal text of
the double nearest to ``m / 10^d`` is ``m`` with a point before its last ``d`` digits while
``|x| < 10^15 / 10^d`` (farther than that, or for ±inf, :func:`fixed_field` formats value by
value). A field is a row of bytes (n, w) padded with NUL bytes, which :func:`csv_lines` drops.
"""

from __future__ import annotations

import numpy as np

#: Largest |rint(x · 10^d)| formatted by integer arithmetic (exact in float64 and int64).
_MAX_SCALED = 1e15

_NUL, _MINUS, _POINT, _ZERO = 0, ord("-"), ord("."), ord("0")


def _field_by_value(x: np.ndarray, decimals: int) -> np.ndarray:
    """The slow path: ``x (n,)`` formatted one by one, as NUL-padded bytes (n, w)."""
    vals = (np.round(x, decimals) + 0.0).tolist()
    text = np.array([f"{v:.{decimals}f}".encode("ascii") for v in vals])
    return text.view(np.uint8).reshape(x.shape[0], -1)


def fixed_field(x, decimals: int) -> np.ndarray:
    """``x (n,)`` as fixed-decimal text, one NUL-padded row of bytes per value: (n, w) uint8."""
    x = np.asarray(x, float).ravel()
    n = x.shape[0]
    scaled = np.rint(x * 10.0**decimals)
    nan = np.isnan(x)
    finite = np.where(nan, 0.0, scaled)
    if n and not np.all(np.abs(finite) < _MAX_SCALED):
        return _field_by_value(x, decimals)
    m = np.abs(finite).astype(np.int64)
    unit = 10**decimals
    whole, frac = np.divmod(m, unit)
    n_int = max(1, len(str(int(whole.max())))) if n else 1
    out = np.zeros((n, 1 + n_int + (1 + decimals if decimals else 0)), np.uint8)
    out[:, 0] = np.where(finite < 0, _MINUS, _NUL)
    for i in range(n_int):  # integer digits, most significant first; leading zeros dropped
        p = 10 ** (n_int - 1 - i)
        digit = (whole // p) % 10
        keep = (whole >= p) | (i == n_int - 1)
        out[:, 1 + i] = np.where(keep, _ZERO + digit, _NUL)
    if decimals:
        out[:, 1 + n_int] = _POINT
        for i in range(decimals):
            out[:, 2 + n_int + i] = _ZERO + (frac // 10 ** (decimals - 1 - i)) % 10
    if nan.any():
        out[nan] = _NUL
        out[nan, :3] = np.frombuffer(b"nan", np.uint8)  # w >= 3 always
    return out


def text_field(values, n: int) -> np.ndarray:
    """``n`` copies of one short text, or the texts of ``values`` (n,), as NUL-padded (n, w)."""
    arr = np.asarray(values, dtype="S")
    arr = np.broadcast_to(arr, (n,)).copy()
    return arr.view(np.uint8).reshape(n, -1)


def csv_lines(fields) -> bytes:
    """Rows of CSV text from fields of equal row count ((n, w_i) uint8, NUL padded): the fields
    joined by commas, each row ended by a newline, the NUL bytes dropped."""
    n = fields[0].shape[0]
    comma = np.full((n, 1), ord(","), np.uint8)
    parts = []
    for i, f in enumerate(fields):
        if i:
            parts.append(comma)
        parts.append(f)
    parts.append(np.full((n, 1), ord("\n"), np.uint8))
    flat = np.concatenate(parts, axis=1).ravel()
    return flat[flat != _NUL].tobytes()
