"""Threads for the cost map: independent blocks of map rows evaluated side by side.

numpy releases the interpreter lock inside its array operations, so two threads running the
state-cost chain on different blocks use two cores. Threads are used only on maps of at least
:data:`PARALLEL_MIN_STATES` states (below that, starting them costs about what they save), and
as many as :func:`worker_threads` allows. Results come back in the order of the blocks, each
block computed exactly as on one thread, so the map is the same bytes either way.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from itertools import islice

from rmp.threads import DEFAULT_MAX_THREADS, THREADS_ENV, worker_threads

__all__ = [
    "DEFAULT_MAX_THREADS",
    "PARALLEL_MIN_STATES",
    "THREADS_ENV",
    "map_threads",
    "worker_threads",
]

#: Fewest map states for which the blocks run on several threads.
PARALLEL_MIN_STATES = 1_000_000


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
