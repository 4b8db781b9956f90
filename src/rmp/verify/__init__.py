"""``rmp verify``: re-solve every target of a KRL program and check it against its job.

Joint limits, path accuracy (targets and LIN midpoints), tool axis, Status, joint speeds at the
programmed feeds (the LIN timing model of :mod:`rmp.motion.timing`) and the spindle.
:mod:`~rmp.verify.targets` solves the targets, :mod:`~rmp.verify.path` measures them against
the milling path, :mod:`~rmp.verify.checks` holds one function per check and
:mod:`~rmp.verify.report` the result.
"""

from rmp.verify.checks import CHECKS, VerifyContext
from rmp.verify.program import TOL_DEG, TOL_MM, verify_context, verify_program
from rmp.verify.report import Check, VerifyReport
from rmp.verify.targets import Targets, select_turn, solve_targets

__all__ = [
    "CHECKS",
    "TOL_DEG",
    "TOL_MM",
    "Check",
    "Targets",
    "VerifyContext",
    "VerifyReport",
    "select_turn",
    "solve_targets",
    "verify_context",
    "verify_program",
]
