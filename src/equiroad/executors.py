"""Executors for grid and batch work: a local process pool or a Dask cluster.

Jobs carry configuration and small arrays; results come back as small arrays. The
same job functions run unchanged on both, so results do not depend on where they ran.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor

from equiroad.dependencies import optional_import
from equiroad.errors import InputError

__all__ = [
    "SCHEDULER_TIMEOUT_S",
    "default_workers",
    "executor_gone",
    "open_executor",
    "quiet_worker",
]

#: How long to wait for a Dask scheduler before giving up (s).
SCHEDULER_TIMEOUT_S = 10.0


def default_workers() -> int:
    """Worker processes of the local pool: one per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def quiet_worker() -> None:
    """A pool worker's start: SIGINT and SIGTERM end it at once and quietly.

    A forked worker inherits the command line's handlers, which raise in the main thread
    (:mod:`equiroad.interrupts`): a Ctrl-C to the process group then printed a traceback
    per worker. The parent says what was interrupted and what was kept; a worker stopped
    mid-write leaves only a tagged temporary file, which the batch removes.
    """
    import os
    import signal

    def leave(signum, frame):  # pragma: no cover - runs in a worker
        os._exit(128 + signum)

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, leave)
    _end_with_parent()


def _end_with_parent() -> None:
    """Linux: the worker gets SIGTERM (and so ends) when its parent dies; a batch killed
    with SIGKILL left its workers running, writing outputs and then hanging for ever."""
    import ctypes
    import os
    import signal

    parent = os.getppid()
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
    except OSError:  # pragma: no cover - not glibc
        return
    libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM))
    if os.getppid() != parent:  # pragma: no cover - the parent died before the call
        os._exit(128 + int(signal.SIGTERM))


#: prctl's option that sends the calling process a signal when its parent dies.
_PR_SET_PDEATHSIG = 1


def _reach(scheduler: str, timeout_s: float) -> None:
    """Raise OSError or ValueError when a TCP scheduler's address is malformed or its
    port does not answer within ``timeout_s``."""
    import socket

    from distributed.comm.addressing import parse_address, parse_host_port

    scheme, location = parse_address(scheduler)
    if scheme in ("tcp", "tls"):
        host, port = parse_host_port(location)
        socket.create_connection((host, port), timeout=timeout_s).close()


@contextlib.contextmanager
def open_executor(
    scheduler: str | None = None,
    max_workers: int | None = None,
    timeout_s: float = SCHEDULER_TIMEOUT_S,
) -> Iterator[Executor]:
    """Yield an Executor: a local process pool, or Dask's for ``scheduler``.

    Parameters
    ----------
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:8786``); the executor is
        then ``Client(address).get_executor()``. Needs the ``equiroad[dask]`` extra.
    max_workers : int, optional
        Size of the local pool (default: one process per available core).
    timeout_s : float
        Bound on the time spent connecting to the scheduler (s).

    Raises
    ------
    MissingDependency
        When Dask is not installed (the message gives the pip line).
    InputError
        When the scheduler cannot be reached within ``timeout_s``.
    """
    if scheduler is None:
        with ProcessPoolExecutor(max_workers=max_workers or default_workers(),
                                 initializer=quiet_worker) as pool:  # fmt: skip
            yield pool
        return
    Client = optional_import("distributed", "dask", f"--scheduler {scheduler}", "Dask").Client
    try:
        # the address and the port first: a Client that fails in its constructor is
        # left half-made, and its finaliser blocks 20 s and prints a traceback
        _reach(scheduler, timeout_s)
        client = Client(scheduler, timeout=timeout_s, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise InputError(
            f"{scheduler}: cannot connect within {timeout_s:g} s "
            f"({type(exc).__name__}: {' '.join(str(exc).split())})",
            "scheduler",
        ) from None
    quiet = _QuietTracebacks()
    handlers = logging.getLogger("distributed").handlers
    for handler in handlers:
        handler.addFilter(quiet)
    try:
        yield client.get_executor()
    finally:
        with contextlib.suppress(Exception):  # a scheduler gone: nothing is left to close
            client.close(timeout=timeout_s)
        for handler in handlers:
            handler.removeFilter(quiet)


def executor_gone(executor: Executor) -> bool:
    """Whether ``executor`` can no longer give results: a Dask executor whose client
    closed (its scheduler went away and did not come back within its timeout). A local
    pool that lost a worker says so in its futures (BrokenProcessPool).

    Parameters
    ----------
    executor : Executor
        What :func:`open_executor` gave.
    """
    client = getattr(executor, "_client", None)
    return client is not None and str(getattr(client, "status", "running")) in _CLOSED


#: A Dask client's states once it has given up.
_CLOSED = ("closing", "closed", "failed")


class _QuietTracebacks(logging.Filter):
    """Drop Dask's logged tracebacks (a lost scheduler's reconnection, logged as it goes):
    the batch says what was lost, in one line, in its status."""

    def filter(self, record: logging.LogRecord) -> bool:
        return record.exc_info is None and "Traceback" not in record.getMessage()
