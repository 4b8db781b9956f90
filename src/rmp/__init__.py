"""rmp: robotic milling post-processor that optimises robot stiffness with the free tool rotation.

The method is Diaz Posada et al., "Automatic Motion Generation for Robotic Milling Optimizing
Stiffness with Sample-Based Planning" (Machines 2017): product (Algorithm 1), process (Eq. 2,
section 4.2.1), resource (Eq. 3-6), RMP space (Eq. 7-15) and T-RRT planning (Algorithm 2).
"""

from rmp.errors import InfeasibleTaskError, InputError, RmpError


def __getattr__(name: str):
    """``rmp.__version__``, looked up when first asked for (``importlib.metadata`` is slow to
    import, and ``rmp --help`` does not need it)."""
    if name != "__version__":
        raise AttributeError(f"module 'rmp' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        value = version("rmp")
    except PackageNotFoundError:  # running from a source tree without installation
        value = "0.0.0+unknown"
    globals()["__version__"] = value
    return value


__all__ = ["__version__", "RmpError", "InputError", "InfeasibleTaskError"]
