"""A signal whose handler runs where Python cannot raise (a ``__del__``, a weakref callback of
the import system) still ends the run, at the next ordinary line, without "Exception ignored"
and a traceback on stderr (seen when SIGTERM met a lazy import of a batch)."""

from __future__ import annotations

import signal
import sys
import time
import weakref

import pytest

from rmp.signals import Terminated, signals_end_run


class _SignalsInDel:
    """Sends SIGTERM to the process inside ``__del__``, so its handler runs there."""

    def __del__(self):
        signal.raise_signal(signal.SIGTERM)
        for _ in range(100):  # the handler runs at one of these lines: Terminated is swallowed
            pass


class _Target:
    pass


def _busy(seconds: float = 5.0) -> float:
    """Ordinary Python lines for up to ``seconds`` (the redelivered signal ends it early)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass
    return seconds


def test_a_signal_swallowed_in_del_is_raised_again_after_it(capsys):
    after = []
    with pytest.raises(Terminated) as info:
        with signals_end_run():
            obj = _SignalsInDel()
            del obj
            after.append(_busy())  # the redelivered signal raises before this completes
    assert info.value.signum == signal.SIGTERM
    assert after == []
    err = capsys.readouterr().err
    assert "Exception ignored" not in err and "Traceback" not in err


def test_a_signal_swallowed_in_a_weakref_callback_is_raised_again(capsys):
    def callback(_ref):
        signal.raise_signal(signal.SIGTERM)
        for _ in range(100):
            pass

    with pytest.raises(Terminated):
        with signals_end_run():
            target = _Target()
            ref = weakref.ref(target, callback)
            del target
            _busy()
    assert ref() is None
    assert "Exception ignored" not in capsys.readouterr().err


def test_the_hook_is_restored_and_other_unraisables_still_reach_it():
    before = sys.unraisablehook
    seen = []

    def recorder(args):
        seen.append(type(args.exc_value))

    sys.unraisablehook = recorder
    try:
        with signals_end_run():
            inner = sys.unraisablehook
            assert inner is not recorder

            class Fails:
                def __del__(self):
                    raise ValueError("not a signal")

            obj = Fails()
            del obj
        assert sys.unraisablehook is recorder
    finally:
        sys.unraisablehook = before
    assert seen == [ValueError]


def _swallowing_import():
    """A library's optional import that catches everything, the signal's exception included."""
    try:
        signal.raise_signal(signal.SIGTERM)
        _busy(1.0)
    except BaseException:  # noqa: BLE001 - what some libraries do around optional imports
        return "swallowed"
    return "not interrupted"


def test_a_signal_swallowed_by_except_baseexception_stops_the_next_deferred_block():
    from rmp.signals import deferred

    committed = []
    with pytest.raises(Terminated) as info:
        with signals_end_run():
            assert _swallowing_import() == "swallowed"
            with deferred():
                committed.append("output moved into place")
    assert info.value.signum == signal.SIGTERM
    assert committed == []


def test_a_run_whose_signal_was_swallowed_does_not_end_as_done():
    with pytest.raises(Terminated):
        with signals_end_run():
            assert _swallowing_import() == "swallowed"
    with signals_end_run():  # the next run starts clean
        pass
