"""The ``equiroad`` command line: one short module per command (see ``app``)."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "main": "equiroad.cli.app",
    "app": "equiroad.cli.app",
    "COMMANDS": "equiroad.cli.app",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
