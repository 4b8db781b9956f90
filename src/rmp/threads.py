"""How many threads a run may use (``RMP_THREADS``, else the cores it may run on).

Read by the cost map's threads (:mod:`rmp.rmpspace.parallel`), the batch runner and the
plotting process, which a run starts before it imports anything heavy: this module imports
nothing but the standard library and :mod:`rmp.errors`.
"""

from __future__ import annotations

import os
import sys

from rmp.errors import InputError

#: Environment variable limiting the threads of a run (``1``: everything on one thread).
THREADS_ENV = "RMP_THREADS"
#: Most threads used by default (the cores the process may run on, at most this many).
DEFAULT_MAX_THREADS = 4


def worker_threads() -> int:
    """Threads a run may use: ``RMP_THREADS`` when set (a positive integer), otherwise the
    cores this process may run on (``os.sched_getaffinity``), at most
    :data:`DEFAULT_MAX_THREADS`."""
    text = os.environ.get(THREADS_ENV, "").strip()
    if text:
        try:
            n = int(text)
        except ValueError:
            n = 0
        if n < 1:
            raise InputError(f"{THREADS_ENV} must be a positive integer, got {text!r}")
        return n
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, DEFAULT_MAX_THREADS))


def can_fork() -> bool:
    """Worker processes are forked here: on Linux, with ``fork``. Elsewhere (no ``fork``, or one
    that system libraries do not support after threads started) the cost map's blocks run on
    threads and files made beside a run are made in it."""
    return sys.platform.startswith("linux") and hasattr(os, "fork")
