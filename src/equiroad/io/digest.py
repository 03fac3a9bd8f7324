"""Content digests of input files (for resumable batches and report metadata)."""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = [
    "file_digest",
]


def file_digest(path: str | Path) -> str:
    """SHA-256 of a file's bytes, as hex; read in 1 MiB blocks.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    digest = hashlib.sha256()
    with Path(path).open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
