"""The only module that imports OMPL.

``ompl/__init__.py`` (1.7.0) loads a second copy of libompl with ctypes; both copies free the same
global at interpreter exit, which kills the process with a segfault. Disabling that loader before
the extension modules are imported makes them use only the bundled copy, and the process exits
cleanly. Everything else in rmp imports ``base``, ``geometric`` and ``util`` from here.
"""

import ompl

ompl.dll_loader = lambda *args, **kwargs: None

from ompl import base, geometric, util  # noqa: E402

util.setLogLevel(util.LogLevel.LOG_NONE)

__all__ = ["base", "geometric", "util"]
