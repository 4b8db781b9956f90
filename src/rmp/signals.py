"""Signals that end a run: SIGINT (Ctrl-C), SIGTERM (what a CI runner sends) and SIGHUP.

While :func:`signals_end_run` is active each of them raises :class:`Terminated`, a
``KeyboardInterrupt``, so every clean-up that Ctrl-C triggers runs for all three: the temporary
output folder is removed and the output folder is left as it was. The CLI then prints one line
and exits ``128 + signum`` (130, 143, 129). Inside :func:`deferred` a signal is held until the
block ends, so moving files into an output folder is never cut halfway. A signal that is ignored
when the run starts (``nohup`` ignores SIGHUP) stays ignored. SIGHUP exists on POSIX only; on
Windows the first two apply.
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager


class Terminated(KeyboardInterrupt):
    """Raised by the handler of an ending signal; ``signum`` is the signal's number."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = int(signum)


def ending_signals() -> tuple[int, ...]:
    """The signals that end a run on this platform: SIGINT, SIGTERM and (POSIX) SIGHUP."""
    found = [signal.SIGINT, signal.SIGTERM]
    if hasattr(signal, "SIGHUP"):
        found.append(signal.SIGHUP)
    return tuple(int(s) for s in found)


def signal_name(signum: int) -> str:
    """``"SIGTERM"`` for 15 (the number itself for an unknown signal)."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


#: Delay (s) before a signal swallowed where it could not raise is sent again.
REDELIVER_S = 0.002

_state = {"depth": 0, "pending": None, "received": None, "raised": None}


def _handler(signum, frame) -> None:
    _state["received"] = signum
    if _state["depth"] > 0:
        if _state["pending"] is None:
            _state["pending"] = signum
        return
    _state["raised"] = signum  # until the Terminated reaches signals_end_run
    raise Terminated(signum)


def raise_if_swallowed() -> None:
    """Raise :class:`Terminated` again for an ending signal whose exception never reached
    :func:`signals_end_run`: swallowed by a library's ``except BaseException`` (some optional
    imports do that) or where Python cannot raise. :func:`deferred` calls it on entry, so no
    output is committed after such a signal, and :func:`signals_end_run` at its end, so the run
    never ends as if done."""
    if _state["raised"] is not None:
        raise Terminated(_state["raised"])


def received() -> int | None:
    """The ending signal this process received last (None if none)."""
    return _state["received"]


def _redeliver_hook(previous):
    """An ``sys.unraisablehook`` that sends a :class:`Terminated` swallowed where exceptions
    cannot propagate (a weakref callback of the import system, a ``__del__``) to the process
    again, so its handler raises it in the code that runs next instead of Python printing
    "Exception ignored in …" with a traceback and the run going on. The signal is sent from a
    timer thread a moment later (``REDELIVER_S``): sent from the hook itself, its handler would
    run inside the hook, where it cannot raise either."""

    def hook(args) -> None:
        if isinstance(args.exc_value, Terminated):
            resend = threading.Timer(REDELIVER_S, signal.raise_signal, (args.exc_value.signum,))
            resend.daemon = True
            resend.start()
            return
        previous(args)

    return hook


@contextmanager
def signals_end_run() -> Iterator[None]:
    """Make SIGINT, SIGTERM and SIGHUP raise :class:`Terminated` in the block (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _state["received"] = None
    old = {}
    for signum in ending_signals():
        if signal.getsignal(signum) is not signal.SIG_IGN:
            old[signum] = signal.signal(signum, _handler)
    old_hook, sys.unraisablehook = sys.unraisablehook, _redeliver_hook(sys.unraisablehook)
    _state["raised"] = None
    try:
        yield
        raise_if_swallowed()
    except Terminated:
        _state["raised"] = None
        raise
    finally:
        sys.unraisablehook = old_hook
        for signum, handler in old.items():
            signal.signal(signum, handler)


@contextmanager
def deferred() -> Iterator[None]:
    """Hold ending signals until the block is done, then raise :class:`Terminated` for the first."""
    raise_if_swallowed()
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        pending = _state["pending"]
        if _state["depth"] == 0 and pending is not None:
            _state["pending"] = None
            raise Terminated(pending)
