"""The encoding a text file (a CSV, a profile) was written in, as spreadsheets and loggers
write them: UTF-8 (with or without a byte-order mark), UTF-16 with its mark (Excel's
"Unicode text"), or, where the head is not UTF-8, Windows-1252 (Excel's "CSV" in Western
Europe: ``[m/s²]`` as the byte 0xB2).
"""

from __future__ import annotations

import warnings
from pathlib import Path

from equiroad.errors import InputWarning

__all__ = ["HEAD_BYTES", "text_encoding"]

#: How much of a file's head decides its encoding (headers hold the non-ASCII names).
HEAD_BYTES = 1 << 16


def text_encoding(path: str | Path, warn: bool = True) -> str:
    """The codec to open ``path`` with: ``"utf-16"`` for a UTF-16 byte-order mark,
    ``"utf-8-sig"`` for UTF-8 (a mark or none), ``"cp1252"`` where the head is not UTF-8
    (said once, with ``warn``).

    Parameters
    ----------
    path : str or Path
        The file (readable: checked by the caller).
    warn : bool
        Say that a file was read as Windows-1252.
    """
    with open(path, "rb") as handle:
        head = handle.read(HEAD_BYTES)
    if head[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return "utf-16"
    try:
        head.decode("utf-8")
    except UnicodeDecodeError as exc:
        if exc.start >= len(head) - 3 and len(head) == HEAD_BYTES:
            return "utf-8-sig"  # a character cut by the head's end, not another codec
        if warn:
            warnings.warn(InputWarning(f"{path}: not UTF-8 text (byte 0x{head[exc.start]:02X} "
                                       f"at {exc.start}): read as Windows-1252, as Excel "
                                       f"writes CSV"), stacklevel=3)  # fmt: skip
        return "cp1252"
    return "utf-8-sig"
