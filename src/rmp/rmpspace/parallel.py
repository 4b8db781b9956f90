"""Threads for the cost map: independent blocks of map rows evaluated side by side.

numpy releases the interpreter lock inside its array operations, so two threads running the
state-cost chain on different blocks use two cores. Threads are used only on maps of at least
:data:`PARALLEL_MIN_STATES` states (below that, starting them costs about what they save), and
as many as :func:`worker_threads` allows. Results come back in the order of the blocks, each
block computed exactly as on one thread, so the map is the same bytes either way.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from itertools import islice

from rmp.errors import InputError

#: Fewest map states for which the blocks run on several threads.
PARALLEL_MIN_STATES = 1_000_000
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


def map_threads(fn: Callable, items: Iterable, n_states: int) -> Iterator:
    """``fn(item)`` for every item, in order: on :func:`worker_threads` threads when the map has
    at least :data:`PARALLEL_MIN_STATES` states, else one after the other on this thread.

    Close the iterator when stopping early (``contextlib.closing``): the items not yet started
    are then dropped, and only those running are waited for (a Ctrl-C ends the run at once).
    """
    items = list(items)
    threads = min(worker_threads(), len(items))
    if n_states < PARALLEL_MIN_STATES or threads < 2:
        yield from map(fn, items)
        return
    pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="rmp-map")
    todo = iter(items)
    pending = deque(pool.submit(fn, item) for item in islice(todo, threads + 1))
    try:
        while pending:  # at most threads + 1 results held: the memory stays bounded
            result = pending.popleft().result()
            for item in islice(todo, 1):
                pending.append(pool.submit(fn, item))
            yield result
    finally:
        for future in pending:
            future.cancel()
        pool.shutdown(wait=True, cancel_futures=True)
