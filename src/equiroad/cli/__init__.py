"""The ``equiroad`` command line: one short module per command (see ``app``)."""

import signal as _signal
import sys as _sys


def _stopped_before_work(signum, frame):
    from equiroad.interrupts import defer_in_native_code

    if defer_in_native_code(signum, frame):  # within an import: not raised there
        return
    # as it starts (nothing written yet), or in the instant after its work (files whole)
    _sys.stderr.write(f"equiroad: interrupted ({_signal.Signals(signum).name}) outside its "
                      f"work: no file was left half-written\n")  # fmt: skip
    _sys.exit(128 + signum)


# the process is the command line (its console script, or ``python -m equiroad.cli.app``
# while Python imports the packages above it): a signal before its work starts is one
# line, not the import's traceback (the app installs its own handlers as work starts).
# Set before any other import here, so that only Python's own start precedes it.
if _sys.argv and _sys.argv[0].rsplit("/", 1)[-1] in ("equiroad", "-m"):
    for _signum in (_signal.SIGINT, _signal.SIGTERM):
        _signal.signal(_signum, _stopped_before_work)

from equiroad._lazy import lazy_exports  # noqa: E402

_EXPORTS = {
    "main": "equiroad.cli.app",
    "app": "equiroad.cli.app",
    "COMMANDS": "equiroad.cli.app",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
