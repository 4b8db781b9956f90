"""Several cores for the cost map: independent blocks of map rows evaluated side by side.

:func:`map_blocks` runs the blocks in forked worker processes that write into shared memory
(:func:`shared_empty`): the state-cost chain works on cache-sized chunks whose array
operations are too short for threads (numpy releases the interpreter lock inside each, but two
threads then mostly wait for it). :func:`map_threads` runs blocks on threads, for work made of
long array operations (and where ``fork`` does not exist). Both are used only on maps of at
least :data:`PARALLEL_MIN_STATES` states (below that, starting them costs about what they
save while other work of the run shares the cores), or of :data:`IDLE_MIN_STATES` when the map
has the cores to itself, with as many workers as :func:`worker_threads` allows. Results come
back in the order of the blocks, each block computed exactly as in one process, so the map is
the same bytes either way.
"""

from __future__ import annotations

import mmap
import os
import pickle
import select
import signal
import struct
import sys
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from itertools import islice

import numpy as np

from rmp.signals import ending_signals
from rmp.threads import DEFAULT_MAX_THREADS, THREADS_ENV, can_fork, worker_threads

__all__ = [
    "DEFAULT_MAX_THREADS",
    "IDLE_MIN_STATES",
    "PARALLEL_MIN_STATES",
    "THREADS_ENV",
    "block_workers",
    "map_blocks",
    "map_threads",
    "shared_empty",
    "tune_allocator",
    "worker_threads",
]

#: Fewest map states for which the blocks run on several threads.
PARALLEL_MIN_STATES = 1_000_000
#: Fewest map states for which the blocks run in worker processes when nothing else of the run
#: uses the other cores meanwhile (no plotting process): forking two workers costs ~10 ms.
IDLE_MIN_STATES = 100_000
#: Items a worker process of :func:`map_blocks` is given ahead of the one it computes.
QUEUED = 2
#: Buffer of the pipes that bring results back, bytes.
PIPE_BYTES = 1 << 20
_INDEX = struct.Struct("<q")
_HEADER = struct.Struct("<qQB")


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


def shared_empty(shape, dtype, shared: bool) -> np.ndarray:
    """An uninitialised array of ``shape`` and ``dtype``; with ``shared`` in anonymous shared
    memory, so the worker processes of :func:`map_blocks` write into the same pages."""
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if not shared or nbytes == 0:
        return np.empty(shape, dtype)
    return np.frombuffer(mmap.mmap(-1, nbytes), dtype).reshape(shape)


#: glibc's ``mallopt`` parameters: arrays up to this many bytes come from the heap (not a
#: fresh mapping each), and this much free memory stays at its top before it is trimmed.
MMAP_THRESHOLD_BYTES = 32 << 20
TRIM_THRESHOLD_BYTES = 32 << 20
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_allocator = {"tuned": False}


def tune_allocator() -> None:
    """Keep freed array memory for the next arrays (glibc only; once per process): a large
    map allocates and frees its block temporaries many times, and with glibc's defaults the
    memory went back to the system and was faulted in again every time (a tenth of the cost
    map's CPU time was spent in the kernel)."""
    if _allocator["tuned"] or not sys.platform.startswith("linux"):
        return
    _allocator["tuned"] = True
    try:
        import ctypes

        libc = ctypes.CDLL(None)
        libc.mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)
        libc.mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES)
        _allocator["trim"] = libc.malloc_trim
    except (OSError, AttributeError):  # not glibc
        pass


def _release_free_memory() -> None:
    """Give the free memory the allocator keeps back to the system (after
    :func:`tune_allocator`), so that forked workers do not copy those pages when they reuse
    them: the run's memory then holds each worker's own arrays only."""
    trim = _allocator.get("trim")
    if trim is not None:
        trim(0)


def block_workers(n_items: int, n_states: int, min_states: int | None = None) -> int:
    """Workers :func:`map_blocks` uses for ``n_items`` blocks of a map of ``n_states`` states:
    :func:`worker_threads` of them (an InputError for a bad ``RMP_THREADS``, whatever the map)
    on a map of at least ``min_states`` states (default :data:`PARALLEL_MIN_STATES`;
    :data:`IDLE_MIN_STATES` for a map with the cores to itself), else 1 (the blocks run in this
    process, one after the other)."""
    threads = worker_threads()
    if n_states < (PARALLEL_MIN_STATES if min_states is None else min_states):
        return 1
    return max(1, min(threads, n_items))


def map_blocks(
    fn: Callable,
    items: Iterable,
    n_states: int,
    workers: int | None = None,
    meanwhile: Callable[[], object] | None = None,
):
    """``fn(item)`` for every item, in order: in ``workers`` forked processes (default
    :func:`block_workers`; on threads where processes are not forked,
    :func:`~rmp.threads.can_fork`), else one after the other in this process.
    ``meanwhile()`` (if given) is called once in this process while the workers compute
    (before the first item when there are none): work of the run that does not depend on the
    results, such as an import, costs no wall time then.

    A worker process has its own interpreter lock, so the short array operations of the
    state-cost chain (cache-sized chunks, where threads mostly wait for the lock) run on every
    core. ``fn`` must write only into arrays of :func:`shared_empty` (``shared=True``) and
    return a picklable value (bytes, a block's text, go back as they are); each block is
    computed exactly as in this process, so the results are the same bytes. An exception of
    ``fn`` is raised here. Close the iterator when stopping early: the workers are then ended
    at once.
    """
    items = list(items)
    workers = block_workers(len(items), n_states) if workers is None else workers
    if workers < 2 or not can_fork():
        if meanwhile is not None:
            meanwhile()
        if workers < 2:
            yield from map(fn, items)
        else:
            yield from map_threads(fn, items, PARALLEL_MIN_STATES)
        return
    pool = _ForkPool(fn, items, min(workers, len(items)))
    try:
        if meanwhile is not None:
            meanwhile()
        yield from pool.results()
    finally:
        pool.close()


def _read_exact(fd: int, n: int) -> bytes:
    """``n`` bytes from ``fd`` (fewer only at its end)."""
    parts, got = [], 0
    while got < n:
        part = os.read(fd, n - got)
        if not part:
            break
        parts.append(part)
        got += len(part)
    return b"".join(parts)


def _send(fd: int, index: int, ok: bool, value) -> None:
    """Send a result: a header ``(index, length, kind)``, then ``value`` itself when it is
    bytes (``kind`` 1: the large text of a block is not copied into a pickle) or the pickle of
    ``(ok, value)`` (``kind`` 0)."""
    raw = ok and type(value) is bytes
    data = value if raw else pickle.dumps((ok, value), protocol=pickle.HIGHEST_PROTOCOL)
    os.write(fd, _HEADER.pack(index, len(data), int(raw)))
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _receive(fd: int) -> tuple[int, bool, object]:
    """A result sent by :func:`_send`: ``(index, ok, value)``; RuntimeError at the end of the
    pipe (the worker died)."""
    head = _read_exact(fd, _HEADER.size)
    if len(head) < _HEADER.size:
        raise RuntimeError("a worker process of the cost map ended unexpectedly")
    index, length, raw = _HEADER.unpack(head)
    data = _read_exact(fd, length)
    if len(data) < length:
        raise RuntimeError("a worker process of the cost map ended unexpectedly")
    return (index, True, data) if raw else (index, *pickle.loads(data))


def _wide_pipe() -> tuple[int, int]:
    """A pipe with a buffer of :data:`PIPE_BYTES` where the system allows (fewer calls for a
    large result)."""
    r, w = os.pipe()
    try:
        import fcntl

        fcntl.fcntl(w, fcntl.F_SETPIPE_SZ, PIPE_BYTES)
    except (ImportError, AttributeError, OSError):
        pass
    return r, w


def _picklable(exc: BaseException) -> BaseException:
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:
        return RuntimeError(f"{type(exc).__name__}: {exc}")


def _worker(fn, items, tasks: int, results: int) -> None:
    """The body of a worker process: run the items whose indices arrive on ``tasks``, send
    ``(index, ok, value)`` on ``results``; ends at the end of ``tasks`` or after an error."""
    for signum in ending_signals():  # the parent ends the run and its workers (Ctrl-C reaches
        signal.signal(signum, signal.SIG_IGN)  # all of them: the parent must see it first)
    while True:
        data = _read_exact(tasks, _INDEX.size)
        if len(data) < _INDEX.size:
            return
        (i,) = _INDEX.unpack(data)
        try:
            ok, value = True, fn(items[i])
        except BaseException as exc:
            ok, value = False, _picklable(exc)
        _send(results, i, ok, value)
        if not ok:
            return


class _ForkPool:
    """Worker processes of :func:`map_blocks`: each gets item indices on its own pipe (at most
    :data:`QUEUED` ahead) and sends its results back on another."""

    def __init__(self, fn, items, n: int):
        self.items, self.next, self.queued = items, 0, {}
        self.workers: list[tuple[int, int, int]] = []  # (pid, tasks write end, results read end)
        for stream in (sys.stdout, sys.stderr):  # a worker must not write them out again
            if stream is not None:
                stream.flush()
        _release_free_memory()
        try:
            for _ in range(n):
                self._start(fn, items)
            for _ in range(QUEUED):
                for _, task_w, result_r in self.workers:
                    self._give(task_w, result_r)
        except BaseException:  # a signal while they start: end those started
            self.close()
            raise

    def _start(self, fn, items) -> None:
        """Fork one worker process (it closes the pipe ends of the others, so each sees the
        end of its task pipe when this process closes it or dies)."""
        task_r, task_w = os.pipe()
        result_r, result_w = _wide_pipe()
        pid = os.fork()
        if pid == 0:  # the worker
            try:
                for fd in [task_w, result_r, *(fd for _, *fds in self.workers for fd in fds)]:
                    os.close(fd)
                _worker(fn, items, task_r, result_w)
            finally:
                os._exit(0)
        os.close(task_r)
        os.close(result_w)
        self.workers.append((pid, task_w, result_r))
        self.queued[result_r] = 0

    def _give(self, task_w: int, result_r: int) -> None:
        """Send the next item's index to a worker (if one is left)."""
        if self.next < len(self.items):
            try:
                os.write(task_w, _INDEX.pack(self.next))
            except BrokenPipeError:  # the worker died: the end of its results pipe says so
                pass
            self.next += 1
            self.queued[result_r] += 1

    def results(self) -> Iterator:
        """The results in the order of the items; the exception of a failed item."""
        done: dict[int, object] = {}
        to_fd = {r: w for _, w, r in self.workers}
        for i in range(len(self.items)):
            while i not in done:
                busy = [r for r, n in self.queued.items() if n]
                for r in select.select(busy, [], [])[0]:
                    j, ok, value = _receive(r)
                    if not ok:
                        raise value
                    done[j] = value
                    self.queued[r] -= 1
                    self._give(to_fd[r], r)
            yield done.pop(i)

    def close(self) -> None:
        """End the workers (at once where they still compute) and reap them."""
        for pid, task_w, result_r in self.workers:
            os.close(task_w)
            os.close(result_r)
            if self.next < len(self.items) or self.queued[result_r]:
                _kill(pid)
        for pid, _, _ in self.workers:
            os.waitpid(pid, 0)
        self.workers = []


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
