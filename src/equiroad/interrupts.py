"""Signals as an orderly stop: SIGTERM (and, for the command line, SIGINT) raise
:class:`Signalled` in the main thread, so that the work unwinds like an exception:
atomic writes remove their temporary files, a batch keeps what finished, and the
command line says what was interrupted (exit code 128 + the signal)."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = [
    "Signalled",
    "signals_stop_work",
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
        raise Signalled(signum)

    caught = (signal.SIGTERM, signal.SIGINT) if interrupt else (signal.SIGTERM,)
    previous = {s: signal.signal(s, stop) for s in caught}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
