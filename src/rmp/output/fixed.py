"""Fixed-decimal CSV text of whole arrays at once: the bytes ``"%.{d}f" % (round(x, d) + 0.0)``
gives for every value (``-0`` written as ``0``, NaN as ``nan``), built with integer arithmetic.

A value rounds to ``m = rint(x · 10^d)`` (what ``np.round`` computes), and the decimal text of
the double nearest to ``m / 10^d`` is ``m`` with a point before its last ``d`` digits while
``|x| < 10^15 / 10^d`` (farther than that, or for ±inf, the values are formatted one by one).

The text is laid out in *slots* of four bytes (little-endian ``uint32``), NUL where a byte is
unused, so that whole slots are written at once from tables of three-digit groups: the sign and
the leading group of the integer part, the other integer groups, the point and the first
decimal group, the other decimal groups. A field separator goes into the free last byte of a
field's last slot. :func:`csv_lines` joins fields into rows and drops the NUL bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Largest |rint(x · 10^d)| formatted by integer arithmetic (exact in float64 and int64).
_MAX_SCALED = 1e15
#: Slots are little-endian on every machine: byte 0 is the first character.
SLOT = np.dtype("<u4")

_NUL = 0


def _group_table(width: int, lead: str) -> np.ndarray:
    """``10^width`` groups of ``width`` digits packed into slots, ``lead`` = ``"zero"`` (zero
    padded, ``007``), ``"one"`` (leading zeros NUL, 0 as ``0``) or ``"none"`` (0 as nothing)."""
    out = np.zeros(10**width, np.uint32)
    for i in range(10**width):
        text = f"{i:0{width}d}"
        if lead != "zero":
            text = text.lstrip("0").rjust(width, "\0")
            if i == 0 and lead == "one":
                text = "\0" * (width - 1) + "0"
        for j, ch in enumerate(text):
            out[i] |= ord(ch) << (8 * j)
    return out


_ZERO3 = _group_table(3, "zero")
_LEAD3 = _group_table(3, "one")
_NONE3 = _group_table(3, "none")
_ZERO = {1: _group_table(1, "zero"), 2: _group_table(2, "zero"), 3: _ZERO3}
_NAN = ord("n") | ord("a") << 8 | ord("n") << 16


@dataclass(frozen=True)
class Fixed:
    """One column of numbers ``(n,)`` rounded to ``decimals``, ready to be written as slots.

    ``whole`` and ``frac`` are the integer and decimal digits of ``|rint(x·10^d)|`` (int64),
    ``neg`` the values written with a minus, ``nan`` those written as ``nan``; ``groups`` the
    three-digit groups of the integer part (the most digits any value has, at least one).
    ``text`` holds the NUL-padded bytes (n, w) instead where the values are formatted one by one.
    """

    decimals: int
    whole: np.ndarray | None = None
    frac: np.ndarray | None = None
    neg: np.ndarray | None = None
    nan: np.ndarray | None = None
    groups: int = 1
    text: np.ndarray | None = None

    @classmethod
    def of(cls, x, decimals: int) -> Fixed:
        """The column ``x (n,)`` at ``decimals``."""
        x = np.asarray(x, float).ravel()
        scaled = x * 10.0**decimals
        np.rint(scaled, out=scaled)
        nan = np.isnan(scaled)
        if nan.any():
            scaled[nan] = 0.0
        neg = scaled < 0
        np.abs(scaled, out=scaled)
        if x.size and not scaled.max() < _MAX_SCALED:  # also catches ±inf
            return cls(decimals, text=_text_by_value(x, decimals))
        m = scaled.astype(np.int64)
        unit = 10**decimals
        whole = m // unit
        m -= whole * unit
        digits = len(str(int(whole.max()))) if x.size else 1
        return cls(decimals, whole, m, neg, nan, -(-digits // 3))

    @property
    def n_slots(self) -> int:
        """Slots of the field, its separator included."""
        if self.text is not None:
            return -(-self.text.shape[1] // 4) + 1
        d = self.decimals
        n = self.groups + (1 + max(0, -(-(d - 3) // 3)) if d else 0)
        return n + (0 if self._tail_free else 1)

    @property
    def _tail_free(self) -> bool:
        """The last slot of the digits has a free byte (for the separator)."""
        d = self.decimals
        if d == 0:
            return self.groups > 1  # the sign shares the leading group's slot
        return d != 3  # '.' and three digits fill a slot

    def write(self, out: np.ndarray, sep: int) -> None:
        """Write the field into the slots ``out (n, n_slots)``, ``sep`` (a byte) after it."""
        if self.text is not None:
            _write_text(out, self.text, sep)
            return
        values = list(self._slot_values())
        if self._tail_free:
            values[-1] |= np.uint32(sep << 24)
        else:
            values.append(np.uint32(sep))
        for j, v in enumerate(values):
            out[:, j] = v
        nan = self.nan
        if nan.any():
            n_digits = len(values) - (0 if self._tail_free else 1)
            out[nan, :n_digits] = 0
            out[nan, 0] = _NAN
            if self._tail_free:
                out[nan, n_digits - 1] |= np.uint32(sep << 24)

    def _slot_values(self):
        """The digit slots, (n,) uint32 each: sign and leading group, the other integer groups,
        the point and the first decimal group, the other decimal groups."""
        whole, g = self.whole, self.groups
        top = whole if g == 1 else (whole // 1000 ** (g - 1)) % 1000
        first = (_LEAD3 if g == 1 else _NONE3).take(top) << 8
        first |= self.neg * np.uint32(ord("-"))
        yield first
        for j in range(1, g):
            scale = 1000 ** (g - 1 - j)
            group = (whole // scale) % 1000 if scale > 1 else whole % 1000
            low = _LEAD3 if j == g - 1 else _NONE3
            yield np.where(whole >= scale * 1000, _ZERO3.take(group), low.take(group))
        d = self.decimals
        if not d:
            return
        rest = d - min(d, 3)
        frac = self.frac
        head = frac // 10**rest if rest else frac
        yield _ZERO[min(d, 3)].take(head) << 8 | np.uint32(ord("."))
        if rest:
            frac = frac - head * 10**rest
        while rest > 0:
            c = min(rest, 3)
            rest -= c
            group = frac // 10**rest if rest else frac
            yield _ZERO[c].take(group)
            if rest:
                frac = frac - group * 10**rest


def _text_by_value(x: np.ndarray, decimals: int) -> np.ndarray:
    """The slow path: ``x (n,)`` formatted one by one, as NUL-padded bytes (n, w)."""
    vals = (np.round(x, decimals) + 0.0).tolist()
    text = np.array([f"{v:.{decimals}f}".encode("ascii") for v in vals])
    return text.view(np.uint8).reshape(x.shape[0], -1)


def _write_text(out: np.ndarray, text: np.ndarray, sep: int) -> None:
    """NUL-padded bytes ``text (n, w)`` into the slots ``out (n, ceil(w/4) + 1)``, then ``sep``."""
    n, w = text.shape
    padded = np.zeros((n, 4 * (out.shape[1] - 1)), np.uint8)
    padded[:, :w] = text
    out[:, :-1] = padded.view(SLOT)
    out[:, -1] = sep


def fixed_field(x, decimals: int) -> np.ndarray:
    """``x (n,)`` as fixed-decimal text, one NUL-padded row of bytes per value: (n, w) uint8."""
    f = Fixed.of(x, decimals)
    n = np.asarray(x).size
    out = np.zeros((n, f.n_slots), SLOT)
    f.write(out, _NUL)
    return out.view(np.uint8).reshape(n, 4 * f.n_slots)


def text_field(values, n: int) -> np.ndarray:
    """``n`` copies of one short text, or the texts of ``values`` (n,), as NUL-padded (n, w)."""
    arr = np.asarray(values, dtype="S")
    arr = np.broadcast_to(arr, (n,)).copy()
    return arr.view(np.uint8).reshape(n, -1)


def compact(slots: np.ndarray) -> bytes:
    """The bytes of ``slots`` (any shape, C order) without their NUL bytes."""
    return np.ascontiguousarray(slots).tobytes().translate(None, b"\0")


def slots(field: Fixed, sep: str) -> np.ndarray:
    """The slots (n, field.n_slots) of ``field`` followed by the separator ``sep``."""
    out = np.empty((_rows(field), field.n_slots), SLOT)
    field.write(out, ord(sep))
    return out


def csv_lines(fields) -> bytes:
    """Rows of CSV text from fields of equal row count: :class:`Fixed` columns, or NUL-padded
    bytes ``(n, w)`` uint8 (:func:`text_field`); the fields joined by commas, each row ended by a
    newline, the NUL bytes dropped."""
    fields = [f if isinstance(f, Fixed) else Fixed(0, text=np.asarray(f, np.uint8)) for f in fields]
    n = _rows(fields[0])
    widths = [f.n_slots for f in fields]
    out = np.zeros((n, sum(widths)), SLOT)
    col = 0
    for i, (f, w) in enumerate(zip(fields, widths, strict=True)):
        f.write(out[:, col : col + w], ord("\n") if i == len(fields) - 1 else ord(","))
        col += w
    return compact(out)


def _rows(f: Fixed) -> int:
    return f.text.shape[0] if f.text is not None else f.whole.shape[0]
