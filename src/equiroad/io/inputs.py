"""Input files checked before any reader opens them: what is not a regular file (a FIFO,
``/dev/zero``, a socket) would make a reader wait forever or read without end."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from equiroad.errors import InputError

__all__ = ["MAX_TEXT_BYTES", "check_input_file"]

#: The largest text file (CSV, profile) read (bytes): its numbers take about ten times
#: that in memory; larger recordings belong in a binary format (MDF4, HDF5, MAT).
MAX_TEXT_BYTES = 2 * 1024**3


def check_input_file(path: str | Path, text: bool = False) -> Path:
    """``path`` as a Path, if it is a regular file that can be read.

    Parameters
    ----------
    path : str or Path
        The file.
    text : bool
        A text format: also refuse one over :data:`MAX_TEXT_BYTES`, or a sparse one (its
        holes are no data).

    Raises
    ------
    InputError
        For a missing file, a folder, a FIFO or device, one that cannot be read, or (text)
        one too large or sparse; the message names it.
    """
    p = Path(path)
    try:
        info = p.stat()
    except FileNotFoundError:
        raise InputError(f"{p}: no such file") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror})") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{p}: is a folder, not a file")
    if not stat.S_ISREG(info.st_mode):
        kind = "a FIFO" if stat.S_ISFIFO(info.st_mode) else "a device or socket"
        raise InputError(f"{p}: is {kind}, not a regular file (it could be read forever)")
    if not os.access(p, os.R_OK):
        raise InputError(f"{p}: cannot read (permission denied)")
    from equiroad.io.atomic import protect_input

    protect_input(p)  # no output of this command may replace it
    if text:
        if info.st_size > MAX_TEXT_BYTES:
            limit = MAX_TEXT_BYTES / 1024**3
            raise InputError(f"{p}: {info.st_size / 1024**3:.1f} GB of text is more than "
                             f"{limit:g} GB: write it as MDF4, HDF5 or MAT")  # fmt: skip
        blocks = getattr(info, "st_blocks", None)
        if blocks is not None and info.st_size > 1024**2 and blocks * 512 < info.st_size // 8:
            raise InputError(f"{p}: a sparse file ({blocks * 512} bytes stored of "
                             f"{info.st_size}): its holes are no data")  # fmt: skip
    return p
