"""rmp: robotic milling post-processor that optimises robot stiffness with the free tool rotation.

The method is Diaz Posada et al., "Automatic Motion Generation for Robotic Milling Optimizing
Stiffness with Sample-Based Planning" (Machines 2017): product (Algorithm 1), process (Eq. 2,
section 4.2.1), resource (Eq. 3-6), RMP space (Eq. 7-15) and T-RRT planning (Algorithm 2).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("rmp")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

from rmp.errors import InfeasibleTaskError, InputError, RmpError

__all__ = ["__version__", "RmpError", "InputError", "InfeasibleTaskError"]
