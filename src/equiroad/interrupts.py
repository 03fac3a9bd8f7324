"""Signals as an orderly stop: SIGTERM (and, for the command line, SIGINT) raise
:class:`Signalled` in the main thread, so that the work unwinds like an exception:
atomic writes remove their temporary files, a batch keeps what finished, and the
command line says what was interrupted (exit code 128 + the signal)."""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator

__all__ = [
    "Signalled",
    "defer_in_native_code",
    "defers_signals",
    "signals_stop_work",
    "swallowed_signal",
]


class Signalled(BaseException):
    """A signal arrived (a BaseException, so that no job's error handling swallows it).

    Parameters
    ----------
    signum : int
        The signal.
    """

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signal.Signals(signum).name)


@contextlib.contextmanager
def signals_stop_work(interrupt: bool = False) -> Iterator[None]:
    """SIGTERM raises :class:`Signalled` in the main thread while the block runs, and so
    does SIGINT with ``interrupt`` (else it raises KeyboardInterrupt as always, which
    the command-line library turns into a silent exit); the handlers are restored after.

    Parameters
    ----------
    interrupt : bool
        SIGINT too (the command line's own handling).
    """
    if threading.current_thread() is not threading.main_thread():
        yield  # signals reach the main thread only
        return

    def stop(signum, frame):
        if _in_native_callback(frame):
            # numba's compiler calls back into Python from C (llvmlite's object cache):
            # an exception raised there cannot unwind (the process crashed, SIGSEGV), nor
            # one in an extension's import; the signal is sent again in a moment
            _again_soon(signum)
            return
        raise Signalled(signum)

    caught = (signal.SIGTERM, signal.SIGINT) if interrupt else (signal.SIGTERM,)
    previous = {s: signal.signal(s, stop) for s in caught}
    hook = sys.unraisablehook

    def unraisable(info):
        if not swallowed_signal(info):
            hook(info)

    # a signal whose handler ran inside a weakref callback, a finaliser or a garbage
    # collector's callback raised where Python can only print "Exception ignored"
    # (numba's type disposal, say): the run would go on and exit 0, so it is sent again
    sys.unraisablehook = unraisable
    try:
        yield
    finally:
        sys.unraisablehook = hook
        for s, handler in previous.items():
            signal.signal(s, handler)


def swallowed_signal(unraisable) -> bool:
    """For an unraisable-exception hook: whether the exception Python could not raise
    (in a weakref callback, a ``__del__`` or a garbage collector's callback) is a
    signal's (:class:`Signalled` or KeyboardInterrupt); if so, the signal is sent again
    in a moment, to land where it can stop the work.

    Parameters
    ----------
    unraisable : sys.UnraisableHookArgs
        What :data:`sys.unraisablehook` was given.
    """
    exc = unraisable.exc_value
    if isinstance(exc, Signalled):
        _again_soon(exc.signum)
        return True
    if isinstance(exc, KeyboardInterrupt):
        _again_soon(signal.SIGINT)
        return True
    return False


#: A frame in these packages runs inside a C callback, where no exception can unwind.
_NATIVE_CALLBACKS = ("llvmlite",)
#: How soon (s) a signal deferred out of a C callback is sent again.
_AGAIN_S = 0.02


#: The code of the functions a signal waits for (:func:`defers_signals`).
_DEFERRING: set = set()


def defers_signals(function):
    """Decorator: a signal that arrives while ``function`` runs (or anything it calls) is
    sent again a moment later, so that it lands after the function returns. For the few
    steps that must not be cut in two: a temporary file made and its name kept, so that
    an interrupt cannot leave a temporary file nobody knows of.

    Parameters
    ----------
    function : callable
        The function (short: the signal waits for it).
    """
    _DEFERRING.add(function.__code__)
    return function


def _in_native_callback(frame) -> bool:
    """Whether the signal interrupted Python code that C called back (llvmlite), an
    import (an extension module's initialisation turned the exception into "ImportError:
    initialization failed", with a traceback: scipy.optimize's HiGHS wrapper, say), or a
    function that :func:`defers_signals`."""
    import os

    marks = tuple(f"{os.sep}{name}{os.sep}" for name in _NATIVE_CALLBACKS)
    while frame is not None:
        name = frame.f_code.co_filename
        if name.startswith("<frozen importlib") or any(mark in name for mark in marks):
            return True
        if frame.f_code in _DEFERRING:
            return True
        frame = frame.f_back
    return False


def _again_soon(signum: int) -> None:
    """Send ``signum`` to this process again in a moment (from a thread)."""
    import os

    timer = threading.Timer(_AGAIN_S, os.kill, (os.getpid(), signum))
    timer.daemon = True
    timer.start()


def defer_in_native_code(signum: int, frame) -> bool:
    """Whether a signal handler should not raise now (``frame`` is in an import or in
    llvmlite's C callback); if so the signal is sent again in a moment.

    Parameters
    ----------
    signum : int
        The signal.
    frame : frame or None
        The frame the handler interrupted.
    """
    if _in_native_callback(frame):
        _again_soon(signum)
        return True
    return False
