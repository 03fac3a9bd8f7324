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
import socket
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

from equiroad.errors import InputError, InputWarning

__all__ = [
    "LOCK_NAME",
    "folder_lock",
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
          "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}  # fmt: skip
    for _ in range(3):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            _take_over_if_stale(path)
            continue
        except OSError as exc:
            raise InputError(f"{path}: cannot write the batch lock ({exc.strerror})") from None
        with os.fdopen(fd, "w") as handle:
            handle.write(json.dumps(me) + "\n")
        break
    else:  # pragma: no cover - three races lost in a row
        raise InputError(f"{path}: another batch keeps taking this folder's lock")
    try:
        yield path
    finally:
        with contextlib.suppress(OSError, ValueError):
            if json.loads(path.read_text()).get("pid") == me["pid"]:
                path.unlink()


def _take_over_if_stale(path: Path) -> None:
    """Remove ``path`` if its holder is a dead process on this host, with a warning;
    else refuse, naming the holder."""
    try:
        holder = json.loads(path.read_text())
        pid, host = int(holder["pid"]), str(holder["host"])
    except (OSError, ValueError, KeyError, TypeError):
        # killed between creating the lock and writing it: nobody holds it
        holder, pid, host = {}, -1, socket.gethostname()
    if host != socket.gethostname():
        raise InputError(f"{path.parent}: a batch on host {host} (PID {pid}, since "
                         f"{holder.get('started', '?')}) holds this folder; if it is not "
                         f"running, remove {path}")  # fmt: skip
    if pid > 0 and _alive(pid):
        raise InputError(f"{path.parent}: another batch (PID {pid}, since "
                         f"{holder.get('started', '?')}) is writing here: wait for it, or "
                         f"give another --out")  # fmt: skip
    warnings.warn(f"{path.parent}: took over the lock of a batch that is no longer running "
                  f"(PID {pid}); what it finished is kept and the rest is redone",
                  InputWarning, stacklevel=3)  # fmt: skip
    with contextlib.suppress(FileNotFoundError):
        path.unlink()


def remove_temporaries(*folders: str | Path | None) -> int:
    """Remove the temporary files a killed run left (``.NAME.*.tmp``, ``.NAME.tmp*``) in
    ``folders`` and their subfolders; only while the folder's lock is held.

    Parameters
    ----------
    *folders : str or Path or None
        Folders of ours (None is skipped).

    Returns
    -------
    int
        How many were removed.
    """
    removed = 0
    for folder in folders:
        if folder is None or not Path(folder).is_dir():
            continue
        for path in Path(folder).rglob(".*"):
            if ".tmp" in path.name and path.name != LOCK_NAME and path.is_file():
                with contextlib.suppress(OSError):
                    path.unlink()
                    removed += 1
    return removed
