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
    "handled",
    "send_again_soon",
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
        handled(signum)
        raise Signalled(signum)

    stop.acts_on_resent = True  # type: ignore[attr-defined]  # (an outer block's too)
    caught = (signal.SIGTERM, signal.SIGINT) if interrupt else (signal.SIGTERM,)
    previous = {s: signal.signal(s, stop) for s in caught}
    hook = sys.unraisablehook

    @defers_signals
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
            if not getattr(handler, "acts_on_resent", False):
                handled(s)  # no handler of ours is left to act on a copy sent after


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
    if isinstance(exc, KeyboardInterrupt):  # Python's own handler: it does not say when
        _again_soon(signal.SIGINT, until_handled=False)  # it acts, so sent once
        return True
    return False


#: llvmlite's object-cache callbacks: C (LLVM, compiling for numba) calls them, and an
#: exception raised in them or below them cannot unwind (the process crashed, SIGSEGV).
_LLVMLITE_CALLBACKS = frozenset({"_raw_object_cache_notify", "_raw_object_cache_getbuffer"})
#: The import steps that run an extension module's initialisation (C), which turns an
#: exception raised in the Python it calls into "ImportError: initialization failed".
_EXTENSION_STEPS = frozenset({"create_module", "exec_module"})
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
    """Whether the signal interrupted Python code that C called back (llvmlite's object
    cache, for numba), an extension module's initialisation (which turned the exception
    into "ImportError: initialization failed", with a traceback: scipy.optimize's HiGHS
    wrapper, say), or a function that :func:`defers_signals`.

    Anything else, a pure-Python import or llvmlite's own wrappers of its C calls among
    them, is interrupted where it stands: deferring all of those kept a signal out of a
    short run's whole work (numba loading its cache is such calls end to end), and the
    run went on to exit 1."""
    import os

    llvmlite = f"{os.sep}llvmlite{os.sep}"
    while frame is not None:
        code = frame.f_code
        if code in _DEFERRING:
            return True
        if code.co_name in _LLVMLITE_CALLBACKS and llvmlite in code.co_filename:
            return True
        if code.co_name in _EXTENSION_STEPS and code.co_filename.startswith("<frozen importlib"):
            loader = frame.f_locals.get("self")
            if type(loader).__name__ == "ExtensionFileLoader":
                return True
        frame = frame.f_back
    return False


#: Signals sent again and not yet acted on: each has one sender, which sends it again
#: until a handler acts on it (:func:`handled`).
_PENDING: set[int] = set()
# re-entrant: a signal landing while this thread holds it is deferred by a handler that
# takes it again (the resend machinery defers signals: :func:`_resend_machinery`)
_PENDING_LOCK = threading.RLock()


def _again_soon(signum: int, until_handled: bool = True) -> None:
    """Send ``signum`` to this process again in a moment, and again every
    :data:`_AGAIN_S` until a handler acts on it (:func:`handled`).

    One sender per signal: a signal deferred or swallowed twice before it lands (a
    garbage collector's callback runs at a collection's start and at its end) is not
    sent twice, so that no second copy arrives after the work has stopped. And a copy
    that no handler saw (a loaded machine's cold start lost one: the run went on and
    exited 1) is sent again."""
    import os
    import time

    with _PENDING_LOCK:
        if signum in _PENDING:
            return
        _PENDING.add(signum)

    def send() -> None:
        while True:
            time.sleep(_AGAIN_S)
            with _PENDING_LOCK:
                if signum not in _PENDING:
                    return
            os.kill(os.getpid(), signum)
            if not until_handled:
                handled(signum)
                return

    threading.Thread(target=send, name=f"equiroad-resend-{signum}", daemon=True).start()


def handled(signum: int) -> None:
    """A handler acts on ``signum`` now (it raises, or exits): it is not sent again.

    Parameters
    ----------
    signum : int
        The signal.
    """
    with _PENDING_LOCK:
        _PENDING.discard(signum)


def send_again_soon(signum: int) -> None:
    """Send ``signum`` to this process again in a moment (once, however often asked
    before it lands): for a handler whose exception Python swallowed.

    Parameters
    ----------
    signum : int
        The signal.
    """
    _again_soon(signum)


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


def _resend_machinery() -> None:
    """The resend's own steps defer a signal that lands in them: one raised there (in
    the unraisable hook, as the sender thread starts) was swallowed again, its resend
    then cancelled, and the signal lost."""
    for function in (_again_soon, handled, swallowed_signal, send_again_soon):
        defers_signals(function)


_resend_machinery()
