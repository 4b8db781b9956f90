"""``rmp verify``: re-solve every target of a KRL program and check it against its job.

Joint limits, path accuracy (targets and LIN midpoints), tool axis, Status, joint speeds at the
programmed feeds (the LIN timing model of :mod:`rmp.motion.timing`) and the spindle.
"""

from rmp.verify.program import TOL_DEG, TOL_MM, Check, VerifyReport, verify_program

__all__ = ["TOL_DEG", "TOL_MM", "Check", "VerifyReport", "verify_program"]
