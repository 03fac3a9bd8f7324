"""Libraries that log to stderr (npTDMS, asammdf): their messages caught instead.

A reader says what matters in its own error or :class:`~equiroad.errors.InputWarning`;
a library's log lines (asammdf prints a whole traceback for a truncated file) would be
extra lines beside the one-line error the command line promises.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator

__all__ = ["library_log"]


@contextlib.contextmanager
def library_log(name: str) -> Iterator[list[str]]:
    """The messages (warnings and above) a library logs under ``name`` while inside,
    kept off stderr; yields the list they are collected in.

    Parameters
    ----------
    name : str
        The library's logger name (``"nptdms"``, ``"asammdf"``); its module loggers
        (``name.*``), which may carry their own handlers, are caught too.
    """
    collected: list[str] = []

    class _Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            collected.append(" ".join(record.getMessage().split()))

    handler = _Collect(level=logging.WARNING)
    names = [name] + [n for n in logging.root.manager.loggerDict if n.startswith(name + ".")]
    saved = []
    for each in names:
        logger = logging.getLogger(each)
        saved.append((logger, logger.handlers[:], logger.propagate))
        logger.handlers = [handler]
        logger.propagate = False
    try:
        yield collected
    finally:
        for logger, handlers, propagate in saved:
            logger.handlers = handlers
            logger.propagate = propagate
