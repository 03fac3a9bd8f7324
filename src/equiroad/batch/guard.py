"""What keeps a batch's output folder whole: one batch at a time in it (a lock file
naming its holder), and no temporary file of a killed run left behind (SIGTERM as an
orderly stop is :mod:`equiroad.interrupts`).

A batch killed with SIGKILL leaves its lock; the next batch on the folder finds the
holder dead (same host, no such process) and takes the lock over, saying so. A lock
held by a live process, or by another host, is refused with a message that names it.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import socket
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

from equiroad.errors import InputError, InputWarning

__all__ = [
    "LOCK_NAME",
    "folder_lock",
    "lock_token",
    "remove_temporaries",
]

#: The lock file in a batch's output folder.
LOCK_NAME = ".equiroad-lock"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process: alive
    return True


@contextlib.contextmanager
def folder_lock(folder: str | Path) -> Iterator[Path]:
    """Hold the batch lock of ``folder`` while the block runs.

    The lock is created with its content in one step (written to a temporary file,
    then linked to the lock's name, which fails if the name exists), so no run ever
    sees an empty lock; it names the holder's PID, host, start and a run token that the
    batch's jobs carry (a worker that does not see this lock does not see this folder).

    Parameters
    ----------
    folder : str or Path
        The output folder (existing).

    Raises
    ------
    InputError
        When a live batch (or one on another host) holds the folder.
    """
    path = Path(folder) / LOCK_NAME
    me = {"pid": os.getpid(), "host": socket.gethostname(),
          "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
          "run": secrets.token_hex(8)}  # fmt: skip
    text = json.dumps(me) + "\n"
    for _ in range(5):
        if _create_with(path, text):
            break
        _take_over_if_stale(path)
    else:  # pragma: no cover - races lost in a row
        raise InputError(f"{path}: another batch keeps taking this folder's lock")
    try:
        yield path
    finally:
        with contextlib.suppress(OSError, ValueError):
            if json.loads(path.read_text()).get("run") == me["run"]:
                path.unlink()


def lock_token(folder: str | Path) -> str | None:
    """The run token in ``folder``'s batch lock (None without a readable lock).

    Parameters
    ----------
    folder : str or Path
        A batch's output folder.
    """
    try:
        return str(json.loads((Path(folder) / LOCK_NAME).read_text())["run"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _create_with(path: Path, text: str) -> bool:
    """Create ``path`` holding ``text`` atomically; False when it exists."""
    from equiroad.io.atomic import TEMP_TAG

    tmp = path.with_name(f"{path.name}.{TEMP_TAG}{secrets.token_hex(4)}.tmp")
    try:
        with open(tmp, "x", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.link(tmp, path)
    except FileExistsError:
        return False
    except OSError as exc:
        raise InputError(f"{path}: cannot write the batch lock ({exc.strerror}); "
                         f"nothing was written") from None  # fmt: skip
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()
    return True


def _take_over_if_stale(path: Path) -> None:
    """Remove ``path`` if its holder is a dead process on this host, with a warning;
    else refuse, naming the holder. Two runs taking over one stale lock at once: the
    lock is moved aside and checked before it is removed, so a live lock that another
    run has just created is put back, never removed."""
    try:
        seen = path.read_text()
    except FileNotFoundError:
        return
    except OSError as exc:
        raise InputError(f"{path}: cannot read the batch lock ({exc.strerror})") from None
    try:
        holder = json.loads(seen)
        pid, host = int(holder["pid"]), str(holder["host"])
    except (ValueError, KeyError, TypeError):
        # an unreadable lock (an older release's, killed between creating and writing
        # it, or damaged): no live holder can be named
        holder, pid, host = {}, -1, socket.gethostname()
    if host != socket.gethostname():
        raise InputError(f"{path.parent}: a batch on host {host} (PID {pid}, since "
                         f"{holder.get('started', '?')}) holds this folder; if it is not "
                         f"running, remove {path}")  # fmt: skip
    if pid > 0 and _alive(pid):
        raise InputError(f"{path.parent}: another batch (PID {pid}, since "
                         f"{holder.get('started', '?')}) is writing here: wait for it, or "
                         f"give another --out")  # fmt: skip
    aside = path.with_name(f"{path.name}.stale-{secrets.token_hex(4)}")
    try:
        os.rename(path, aside)
    except FileNotFoundError:
        return  # another run took it over first: try again
    try:
        if aside.read_text() != seen:  # moved a lock another run made meanwhile
            with contextlib.suppress(FileExistsError):
                os.link(aside, path)
            return
    finally:
        with contextlib.suppress(OSError):
            aside.unlink()
    warnings.warn(f"{path.parent}: took over the lock of a batch that is no longer running "
                  f"(PID {pid}); what it finished is kept and the rest is redone",
                  InputWarning, stacklevel=4)  # fmt: skip


def remove_temporaries(out_dir: str | Path | None, report_dir: str | Path | None = None) -> int:
    """Remove the temporary files a killed run left; only while the folder's lock is held.

    Only equiroad's own temporary names (:func:`~equiroad.io.atomic.is_our_temporary`)
    are touched: in the output folder itself (its outputs lie there, and with
    ``--force`` it may be a user's folder with subfolders of their own), and in the
    report folder and its pages' subfolders (a report folder is always equiroad's).

    Parameters
    ----------
    out_dir : str or Path or None
        The batch's output folder.
    report_dir : str or Path or None
        Its report folder.

    Returns
    -------
    int
        How many were removed.
    """
    from equiroad.io.atomic import is_our_temporary

    candidates: list[Path] = []
    if out_dir is not None and Path(out_dir).is_dir():
        candidates += Path(out_dir).glob(".*")
    if report_dir is not None and Path(report_dir).is_dir():
        candidates += Path(report_dir).rglob(".*")
    removed = 0
    for path in candidates:
        if is_our_temporary(path.name) and path.is_file() and not path.is_symlink():
            with contextlib.suppress(OSError):
                path.unlink()
                removed += 1
    return removed
