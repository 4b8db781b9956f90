"""The result of ``rmp verify``: one :class:`Check` per property, in a :class:`VerifyReport`."""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from rmp.krl.reader import KrlMotion


@dataclass(frozen=True)
class Check:
    """Result of one check: pass/fail, the worst value found and a one-line description."""

    name: str
    ok: bool
    text: str
    worst: float | None = None
    unit: str = ""


@dataclass
class VerifyReport:
    """All checks of one program; ``ok`` when every check passed.

    Attributes
    ----------
    program : str
        Main module name.
    files : list of str
        Files read.
    motions : list of KrlMotion
        The motions in execution order.
    q_rad : ndarray, shape (N, 6)
        Joint values of every motion target (NaN where unsolved).
    path_distance_mm : ndarray, shape (N,)
        Distance of the TCP from the milling path (NaN for exempt motions).
    checks : list of Check
    """

    program: str
    files: list[str]
    motions: list[KrlMotion]
    q_rad: np.ndarray
    path_distance_mm: np.ndarray
    checks: list[Check] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def check(self, name: str) -> Check:
        """The check called ``name``."""
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    def lines(self, unicode: bool = True) -> list[str]:
        """The report, one line per check, with a title and a verdict line."""
        good, bad = ("✓", "✗") if unicode else ("ok  ", "FAIL")
        width = max(len(c.name) for c in self.checks) if self.checks else 0
        out = [f"rmp verify {self.program}: {len(self.motions)} motions in {len(self.files)} files"]
        out += [f"{good if c.ok else bad} {c.name:<{width}}  {c.text}" for c in self.checks]
        failed = sum(not c.ok for c in self.checks)
        out.append(
            f"verify: all {len(self.checks)} checks passed"
            if not failed
            else f"verify: {failed} of {len(self.checks)} checks failed"
        )
        return out

    def print(self, stream=None) -> None:
        """Print :meth:`lines` (ASCII marks when the stream cannot encode ✓/✗)."""
        stream = stream or sys.stdout
        enc = getattr(stream, "encoding", None) or "ascii"
        try:
            "✓✗".encode(enc)
            uni = True
        except (UnicodeEncodeError, LookupError):
            uni = False
        stream.write("\n".join(self.lines(unicode=uni)) + "\n")

    def to_dict(self) -> dict:
        """The report as plain JSON data (a non-finite worst value becomes None)."""
        return {
            "program": self.program,
            "ok": self.ok,
            "motions": len(self.motions),
            "checks": [
                {
                    "name": c.name,
                    "ok": c.ok,
                    "text": c.text,
                    "worst": None
                    if c.worst is None or not np.isfinite(c.worst)
                    else float(c.worst),
                    "unit": c.unit,
                }
                for c in self.checks
            ],
        }
