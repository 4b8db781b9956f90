"""The only module that imports OMPL, and the one place that decides whether T-RRT is available.

``ompl`` 1.7.0 has wheels only for Linux (x86_64, aarch64) and CPython 3.10-3.12, so rmp installs
it only there (the markers in ``pyproject.toml``). This module tries the import once; whatever
happens, it sets :data:`AVAILABLE` and :data:`UNAVAILABLE_REASON`, and everything but T-RRT works
without OMPL. ``RMP_NO_OMPL=1`` in the environment makes the import fail as on a platform without
wheels (for tests of that path on Linux).

``ompl/__init__.py`` (1.7.0) loads a second copy of libompl with ctypes; both copies free the same
global at interpreter exit, which kills the process with a segfault. Disabling that loader before
the extension modules are imported makes them use only the bundled copy, and the process exits
cleanly. Everything else in rmp imports ``base``, ``geometric`` and ``util`` from here; without
OMPL that import raises ``ImportError`` naming the reason.
"""

from __future__ import annotations

import os
import platform
import sys

#: Where T-RRT runs: where ``ompl==1.7.0`` has wheels and rmp installs (CPython 3.11 or newer);
#: keep in step with the marker in ``pyproject.toml``.
TRRT_PLATFORMS = "Linux x86_64/aarch64 with CPython 3.11-3.12 (on Windows: WSL)"
#: Set to ``1`` to make the OMPL import fail as on a platform without OMPL wheels.
DISABLE_ENV = "RMP_NO_OMPL"


def _import_ompl():
    """``(base, geometric, util)`` of OMPL with T-RRT; raises ImportError otherwise."""
    if os.environ.get(DISABLE_ENV) == "1":
        raise ImportError(f"disabled by {DISABLE_ENV}=1")
    import ompl

    ompl.dll_loader = lambda *args, **kwargs: None
    from ompl import base, geometric, util

    if not (hasattr(geometric, "TRRT") and hasattr(base, "MechanicalWorkOptimizationObjective")):
        version = getattr(ompl, "__version__", "?")
        raise ImportError(f"ompl {version} has no T-RRT bindings (rmp needs ompl==1.7.0)")
    util.setLogLevel(util.LogLevel.LOG_NONE)
    return base, geometric, util


def _this_system() -> str:
    return (
        f"{platform.system() or sys.platform} {platform.machine() or '?'}, "
        f"{platform.python_implementation()} {sys.version_info.major}.{sys.version_info.minor}"
    )


def _reason(exc: BaseException) -> str:
    if os.environ.get(DISABLE_ENV) == "1":
        return f"the OMPL import is disabled by {DISABLE_ENV}=1 ({_this_system()})"
    if isinstance(exc, ModuleNotFoundError) and (exc.name or "").split(".")[0] == "ompl":
        return f"OMPL is not installed ({_this_system()})"
    return f"OMPL cannot be imported ({_this_system()}): {' '.join(str(exc).split())}"


try:
    base, geometric, util = _import_ompl()
except (ImportError, OSError, AttributeError) as _exc:
    #: True when OMPL with T-RRT imported; decided once, at the first import of this module.
    AVAILABLE = False
    #: Why T-RRT is not available (one line), or "" when it is.
    UNAVAILABLE_REASON = _reason(_exc)
    del _exc
else:
    AVAILABLE = True
    UNAVAILABLE_REASON = ""


def __getattr__(name: str):
    if name in ("base", "geometric", "util"):
        raise ImportError(f"T-RRT is not available: {UNAVAILABLE_REASON}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["AVAILABLE", "TRRT_PLATFORMS", "UNAVAILABLE_REASON", "base", "geometric", "util"]
