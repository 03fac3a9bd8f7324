"""The ``equiroad`` command line: one short module per command (see ``app``)."""

import signal as _signal
import sys as _sys

_said: list[int] = []  # the line is said once, however often the signal is sent again


def _stopped_before_work(signum, frame):
    from equiroad.interrupts import defer_in_native_code, handled

    if defer_in_native_code(signum, frame):  # within an import: not raised there
        return
    handled(signum)
    # as it starts (nothing written yet), or in the instant after its work (files whole)
    if not _said:
        _said.append(signum)
        _sys.stderr.write(f"equiroad: interrupted ({_signal.Signals(signum).name}) outside "
                          f"its work: no file was left half-written\n")  # fmt: skip
    _sys.exit(128 + signum)


_stopped_before_work.acts_on_resent = True  # type: ignore[attr-defined]  # it calls handled


def _swallowed_before_work(unraisable, previous=_sys.unraisablehook):
    """The exit of :func:`_stopped_before_work` raised where Python swallows it (a weakref
    callback: numba's type disposal, as the command line starts): sent again, so that
    the run stops (it went on, and exited 1)."""
    code = getattr(unraisable.exc_value, "code", None)
    if isinstance(unraisable.exc_value, SystemExit) and code in _STOP_CODES:
        from equiroad.interrupts import send_again_soon

        send_again_soon(code - 128)
        return
    previous(unraisable)


# the process is the command line (its console script, or ``python -m equiroad.cli.app``
# while Python imports the packages above it): a signal before its work starts is one
# line, not the import's traceback (the app installs its own handlers as work starts).
# Set before any other import here, so that only Python's own start precedes it.
_STOP_CODES = (128 + _signal.SIGINT, 128 + _signal.SIGTERM)
if _sys.argv and _sys.argv[0].rsplit("/", 1)[-1] in ("equiroad", "-m"):
    for _signum in (_signal.SIGINT, _signal.SIGTERM):
        _signal.signal(_signum, _stopped_before_work)
    _sys.unraisablehook = _swallowed_before_work

from equiroad._lazy import lazy_exports  # noqa: E402
from equiroad.interrupts import defers_signals  # noqa: E402

defers_signals(_swallowed_before_work)  # a signal landing in it is sent again, not lost

_EXPORTS = {
    "main": "equiroad.cli.app",
    "app": "equiroad.cli.app",
    "COMMANDS": "equiroad.cli.app",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
