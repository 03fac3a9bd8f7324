"""Working files of a long record: float64 series written block by block to temporary
files, read back by range, or mapped into memory for the result.

A streamed reconstruction (:mod:`equiroad.workflows.streamed`) keeps its intermediate
and final series here instead of in memory. Mapped series are read-only, and their
files are removed as soon as they are mapped (POSIX keeps a mapped file's data until it
is unmapped), so nothing is left behind, whatever ends the process. Pages of a mapped
series that were read stay resident until :func:`release` gives them back, which a
consumer reading a whole series a part at a time calls as it goes.

The files go to the system's temporary folder (``TMPDIR`` sets it).
"""

from __future__ import annotations

import contextlib
import mmap
import shutil
import tempfile
from pathlib import Path
from typing import IO, Any

import numpy as np

from equiroad.errors import InputError

__all__ = ["SeriesStore", "release", "trim_heap"]

_ITEM = np.dtype(float).itemsize


class SeriesStore:
    """Named float64 series on disk, each appended to in order."""

    def __init__(self) -> None:
        self.folder = Path(tempfile.mkdtemp(prefix="equiroad-"))
        self._handles: dict[str, IO[bytes]] = {}
        self._sizes: dict[str, int] = {}

    def _path(self, key: str) -> Path:
        return self.folder / f"{key}.f8"

    def append(self, key: str, values: np.ndarray) -> None:
        """Append to a series (made on first use).

        Parameters
        ----------
        key : str
            The series.
        values : ndarray
            Its next samples.
        """
        data = np.ascontiguousarray(values, dtype=float)
        try:
            handle = self._handles.get(key)
            if handle is None:
                handle = self._handles[key] = self._path(key).open("wb")
            handle.write(data.tobytes())
        except OSError as exc:
            raise InputError(
                f"{self._path(key)}: {exc.strerror or exc} (the working files of a long "
                f"record: {self.bytes_used() / 1e6:.0f} MB so far; TMPDIR sets their folder)"
            ) from None
        self._sizes[key] = self._sizes.get(key, 0) + data.size

    def bytes_used(self) -> int:
        """Bytes written so far."""
        return _ITEM * sum(self._sizes.values())

    def size(self, key: str) -> int:
        """Samples in a series.

        Parameters
        ----------
        key : str
            The series.
        """
        return self._sizes.get(key, 0)

    def _flush(self, key: str) -> None:
        handle = self._handles.get(key)
        if handle is not None:
            handle.flush()

    def read(self, key: str, start: int, stop: int) -> np.ndarray:
        """Samples [start, stop) of a series, read (not mapped).

        Parameters
        ----------
        key : str
            The series.
        start, stop : int
            The samples.
        """
        self._flush(key)
        stop = min(stop, self.size(key))
        if stop <= start:
            return np.zeros(0)
        with self._path(key).open("rb") as handle:
            handle.seek(start * _ITEM)
            return np.frombuffer(handle.read((stop - start) * _ITEM), dtype=float).copy()

    def drop(self, key: str) -> None:
        """Remove a series no longer needed (its disk space back).

        Parameters
        ----------
        key : str
            The series.
        """
        handle = self._handles.pop(key, None)
        if handle is not None:
            handle.close()
        self._sizes.pop(key, None)
        with contextlib.suppress(OSError):
            self._path(key).unlink()

    def map(self, key: str) -> np.ndarray:
        """A whole series as a read-only array mapped from its file.

        Parameters
        ----------
        key : str
            The series.
        """
        handle = self._handles.pop(key, None)
        if handle is not None:
            handle.close()
        if self.size(key) == 0:
            return np.zeros(0)
        return np.memmap(self._path(key), dtype=float, mode="r", shape=(self.size(key),))

    def close(self) -> None:
        """Close and remove every file (mapped series stay readable)."""
        for handle in self._handles.values():
            with contextlib.suppress(OSError):
                handle.close()
        self._handles.clear()
        shutil.rmtree(self.folder, ignore_errors=True)


def release(array: np.ndarray) -> None:
    """Give back the resident pages of a mapped array (or a view of one); a plain array
    is left as it is. The data stay readable: they are read again when next used.

    Parameters
    ----------
    array : ndarray
        A series from :meth:`SeriesStore.map`, or any array.
    """
    mapped = None
    node: Any = array
    while isinstance(node, np.ndarray) and mapped is None:
        mapped = getattr(node, "_mmap", None)
        node = node.base
    if isinstance(mapped, mmap.mmap) and hasattr(mapped, "madvise"):
        with contextlib.suppress(OSError, ValueError):
            mapped.madvise(mmap.MADV_DONTNEED)


def trim_heap() -> None:
    """Give the C heap's free memory back to the system (glibc's ``malloc_trim``; a no-op
    elsewhere). Arrays of a few MB to 32 MB are carved from the heap, and what they
    leave when freed stays resident unless trimmed."""
    global _MALLOC_TRIM
    if _MALLOC_TRIM is None:
        _MALLOC_TRIM = False
        with contextlib.suppress(OSError, AttributeError):
            import ctypes

            _MALLOC_TRIM = ctypes.CDLL("libc.so.6").malloc_trim
    if _MALLOC_TRIM:
        _MALLOC_TRIM(0)


_MALLOC_TRIM: Any = None
