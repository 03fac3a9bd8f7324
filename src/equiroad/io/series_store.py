"""Working files of a long record: float64 series written block by block to temporary
files, read back by range, or mapped into memory for the result.

A streamed reconstruction (:mod:`equiroad.workflows.streamed`) keeps its intermediate
and final series here instead of in memory. Each series is an unnamed temporary file
(``tempfile.TemporaryFile``: on Linux one that never has a name, elsewhere one whose
name is removed at once), so nothing is left behind whatever ends the process, SIGKILL
included: the system frees a file no process holds. Mapped series are read-only and stay
readable after the store closes (a mapping keeps its file). Pages of a mapped series that
were read stay resident until :func:`release` gives them back, which a consumer reading a
whole series a part at a time calls as it goes.

The files go to the system's temporary folder (``TMPDIR`` sets it).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from equiroad import working_arrays as _arrays
from equiroad.errors import InputError
from equiroad.io.heap import trim_heap
from equiroad.working_arrays import release, working_table

__all__ = [
    "MAPPED_FROM_VALUES",
    "SeriesStore",
    "in_blocks",
    "read_into_table",
    "release",
    "slices_of",
    "stacked_rows",
    "table_for",
    "trim_heap",
    "working_table",
]

_ITEM = np.dtype(float).itemsize


class SeriesStore:
    """Named float64 series on disk, each appended to in order."""

    def __init__(self) -> None:
        self.folder = Path(tempfile.gettempdir())
        self._handles: dict[str, IO[bytes]] = {}
        self._sizes: dict[str, int] = {}

    def _handle(self, key: str) -> IO[bytes]:
        handle = self._handles.get(key)
        if handle is None:
            handle = self._handles[key] = tempfile.TemporaryFile(prefix="equiroad-")
        return handle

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
            handle = self._handle(key)
            handle.seek(0, os.SEEK_END)
            handle.write(data.tobytes())
        except OSError as exc:
            raise InputError(
                f"{self.folder}: {exc.strerror or exc} (the working files of a long "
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

    def read(self, key: str, start: int, stop: int) -> np.ndarray:
        """Samples [start, stop) of a series, read (not mapped).

        Parameters
        ----------
        key : str
            The series.
        start, stop : int
            The samples.
        """
        stop = min(stop, self.size(key))
        if stop <= start:
            return np.zeros(0)
        handle = self._handles[key]
        handle.flush()
        data = os.pread(handle.fileno(), (stop - start) * _ITEM, start * _ITEM)
        return np.frombuffer(data, dtype=float).copy()

    def drop(self, key: str) -> None:
        """Remove a series no longer needed (its disk space back).

        Parameters
        ----------
        key : str
            The series.
        """
        handle = self._handles.pop(key, None)
        if handle is not None:
            with contextlib.suppress(OSError):
                handle.close()
        self._sizes.pop(key, None)

    def map(self, key: str) -> np.ndarray:
        """A whole series as a read-only array mapped from its file (readable after the
        store closes: the mapping keeps the file).

        Parameters
        ----------
        key : str
            The series.
        """
        if self.size(key) == 0:
            return np.zeros(0)
        handle = self._handles[key]
        handle.flush()
        return np.memmap(handle, dtype=float, mode="r", shape=(self.size(key),))

    def close(self) -> None:
        """Close every file; their space comes back as their mappings go."""
        for handle in self._handles.values():
            with contextlib.suppress(OSError):
                handle.close()
        self._handles.clear()


def stacked_rows(columns: Sequence[np.ndarray], start: int, stop: int) -> np.ndarray:
    """Rows ``[start, stop)`` of equal-length columns side by side, shape (rows,
    columns); the mapped columns' pages given back (a writer or a stream that goes
    through a long file's columns a block at a time holds one block of them).

    Parameters
    ----------
    columns : sequence of ndarray
        The columns (mapped ones too).
    start, stop : int
        The rows.
    """
    block = np.column_stack([c[start:stop] for c in columns])
    release(*columns)
    return block


#: Values from which a file's table is read into a working file (32 MB), not memory.
MAPPED_FROM_VALUES = _arrays.MAPPED_FROM_VALUES


def table_for(rows: int, columns: int) -> np.ndarray:
    """An empty float64 table (rows, columns), column-major: in memory, or from
    :data:`MAPPED_FROM_VALUES` values on a :func:`working_table`.

    Parameters
    ----------
    rows, columns : int
        Its shape.
    """
    return _arrays.table_for(rows, columns, MAPPED_FROM_VALUES)


def read_into_table(
    read: Callable[[int, int], Any], size: int, source: Any = None, out: np.ndarray | None = None
) -> np.ndarray:
    """A channel of ``size`` values as float64, read by ``read(start, stop)`` a block at
    a time (a file's dataset sliced: HDF5, MATLAB v7.3, a mapped TDMS channel): in
    memory, or from :data:`MAPPED_FROM_VALUES` values on a :func:`working_table` whose
    pages are given back as it fills, so that a long file's channel is never held whole.

    Parameters
    ----------
    read : callable
        ``read(start, stop)``: the values ``[start, stop)``, any numeric dtype.
    size : int
        How many values.
    source : ndarray, optional
        A mapped array ``read`` slices, whose pages are given back as it goes too.
    out : ndarray, optional
        Where to put them (a working table's column, say); a new column otherwise.
    """
    if out is None:
        out = table_for(size, 1)[:, 0]
    for start in range(0, size, BLOCK_ROWS):
        stop = min(size, start + BLOCK_ROWS)
        out[start:stop] = read(start, stop)
        release(out, source)
    return out


def slices_of(source: Any) -> Callable[[int, int], np.ndarray]:
    """``read(start, stop)`` for :func:`read_into_table`: values ``[start, stop)`` of a
    sliceable source (an HDF5 dataset, a TDMS channel, an array) as an array.

    Parameters
    ----------
    source : object
        Anything that slices.
    """
    return lambda start, stop: np.asarray(source[start:stop])


#: Rows of a (possibly mapped) array looked at a time by :func:`in_blocks`.
BLOCK_ROWS = 1 << 20


def in_blocks(array: np.ndarray, rows: int | None = None):
    """``(first row, view)`` of an array a block of rows at a time, a mapped array's
    pages given back after each: a check over a long file's values that holds none of
    them (the last view's pages are given back when the loop ends or breaks).

    Parameters
    ----------
    array : ndarray
        The array (its first axis is cut).
    rows : int, optional
        Rows per block (:data:`BLOCK_ROWS` by default).
    """
    step = BLOCK_ROWS if rows is None else int(rows)
    try:
        for first in range(0, array.shape[0], step):
            yield first, array[first : first + step]
            release(array)
    finally:
        release(array)
