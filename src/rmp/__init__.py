"""rmp: robotic milling post-processor that optimises robot stiffness with the free tool rotation.

The method is Diaz Posada et al., "Automatic Motion Generation for Robotic Milling Optimizing
Stiffness with Sample-Based Planning" (Machines 2017): product (Algorithm 1), process (Eq. 2,
section 4.2.1), resource (Eq. 3-6), RMP space (Eq. 7-15) and T-RRT planning (Algorithm 2).
"""

from rmp.errors import InfeasibleTaskError, InputError, RmpError

#: rmp's version, the one place it is set (``pyproject.toml`` reads it from here at build time,
#: so a run need not look it up in the installed package's metadata).
__version__ = "0.1.0"

__all__ = ["__version__", "RmpError", "InputError", "InfeasibleTaskError"]
