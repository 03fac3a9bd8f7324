"""Record-length arrays that need not sit in memory: float64 tables mapped from unnamed
temporary files, and the pages of mapped arrays given back as a pass goes.

The numerics that make a record-length series of their own (a survey's distance grid,
:mod:`equiroad.road.speed`) take their arrays from here, as the readers do
(:mod:`equiroad.io.series_store`, which re-exports these names): a short record's arrays
are plain memory, a long one's are mapped, resident only while a pass uses them.
Nothing is left behind whatever ends the process (the files never have a name).
"""

from __future__ import annotations

import contextlib
import mmap
import os
import tempfile
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from equiroad.errors import InputError

__all__ = [
    "BLOCK_ROWS",
    "MAPPED_FROM_VALUES",
    "SERIES_MAPPED_FROM",
    "first_where",
    "offloaded",
    "release",
    "spans",
    "table_for",
    "working_table",
]

_ITEM = np.dtype(float).itemsize
#: Values from which a table is a working file (32 MB), not memory.
MAPPED_FROM_VALUES = 1 << 22
#: Values from which a record-length series that many others are held beside (a whole
#: car's) is a working file (8 MB), where one alone would be memory.
SERIES_MAPPED_FROM = 1 << 20
#: Rows of a (possibly mapped) array a pass looks at a time.
BLOCK_ROWS = 1 << 20


def spans(size: int, block: int = BLOCK_ROWS, start: int = 0) -> Iterator[tuple[int, int]]:
    """``(first, stop)`` of the items ``[start, size)`` a block at a time.

    Parameters
    ----------
    size : int
        Where the items end.
    block : int
        Items per block (the caller's, read when it calls: tests make them small).
    start : int
        The first item.
    """
    return ((a, min(size, a + block)) for a in range(start, size, block))


def first_where(
    size: int, wrong: Callable[[int, int], np.ndarray], block: int = BLOCK_ROWS,
    give_back: Sequence[Any] = (),
) -> int | None:  # fmt: skip
    """The first index in ``[0, size)`` where the mask ``wrong(first, stop)`` of a block
    holds, a block at a time; None where it holds nowhere.

    Parameters
    ----------
    size : int
        The items.
    wrong : callable
        ``wrong(first, stop)``: a boolean array of the block's items.
    block : int
        Items per block.
    give_back : sequence of ndarray
        Mapped arrays the test reads, their pages given back after each block.
    """
    for a, b in spans(size, block):
        mask = wrong(a, b)
        release(*give_back)
        if np.any(mask):
            return a + int(np.argmax(mask))
    return None


def release(*arrays: Any) -> None:
    """Give back the resident pages of mapped arrays (or views of them); plain arrays,
    and anything else, are left as they are. The data stay readable: they are read
    again when next used.

    Parameters
    ----------
    *arrays : ndarray
        Series from :meth:`~equiroad.io.series_store.SeriesStore.map`, working tables'
        columns, or any arrays.
    """
    for array in arrays:
        mapped = None
        node: Any = array
        while isinstance(node, np.ndarray) and mapped is None:
            mapped = getattr(node, "_mmap", None)
            node = node.base
        if isinstance(mapped, mmap.mmap) and hasattr(mapped, "madvise"):
            with contextlib.suppress(OSError, ValueError):
                mapped.madvise(mmap.MADV_DONTNEED)


def offloaded(values: Any, mapped_from: int | None = None, copy: bool = False) -> np.ndarray:
    """A series as a working array: from ``mapped_from`` values (:data:`MAPPED_FROM_VALUES`
    by default) a copy mapped from a working file (an ndarray, not a memmap), its pages
    given back (the caller drops its own to free the memory); a shorter one as it is.

    Parameters
    ----------
    values : array_like
        A one-dimensional series.
    mapped_from : int, optional
        The size (values) from which it is mapped.
    copy : bool
        A shorter one copied too (never a view of ``values``).
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or x.size < (MAPPED_FROM_VALUES if mapped_from is None else mapped_from):
        return np.array(x) if copy else x
    out = working_table(x.size, 1)[:, 0]
    for a, b in spans(x.size):
        out[a:b] = x[a:b]
        release(out, x)  # a mapped source's pages too (a table's column: all of its rows)
    # a plain array's class over the mapped pages: numpy's memmap subclass takes other
    # paths through scipy (welch's estimate of one differs in its last bits)
    return np.asarray(out)


def table_for(rows: int, columns: int, mapped_from: int | None = None) -> np.ndarray:
    """An empty float64 table (rows, columns), column-major: in memory, or from
    ``mapped_from`` values (:data:`MAPPED_FROM_VALUES` by default) on a
    :func:`working_table`.

    Parameters
    ----------
    rows, columns : int
        Its shape.
    mapped_from : int, optional
        The size (values) from which it is mapped.
    """
    if rows * columns >= (MAPPED_FROM_VALUES if mapped_from is None else mapped_from):
        return working_table(rows, columns)
    return np.empty((columns, rows)).T


def working_table(rows: int, columns: int) -> np.ndarray:
    """A writable float64 table (rows, columns), column-major (each column contiguous),
    mapped from an unnamed temporary file: a long record's values stay on disk, resident
    only while used (:func:`release` gives them back), and the file goes with the last
    array that uses it.

    Parameters
    ----------
    rows, columns : int
        Its shape.

    Raises
    ------
    InputError
        When the temporary folder cannot hold it (naming the folder and the size).
    """
    size = rows * columns * _ITEM
    folder = tempfile.gettempdir()
    try:
        with tempfile.TemporaryFile(prefix="equiroad-") as handle:
            handle.truncate(size)
            _allocate(handle.fileno(), size)
            table = np.memmap(handle, dtype=float, mode="r+", shape=(columns, rows))
    except OSError as exc:
        raise InputError(f"{folder}: {exc.strerror or exc} (the working file of a long "
                         f"record's values: {size / 1e6:.0f} MB; TMPDIR sets its "
                         f"folder)") from None  # fmt: skip
    return table.T


def _allocate(fd: int, size: int) -> None:
    """The file's space taken now, so that a full disk is an error here and not a bus
    error at a page fault later; where the file system cannot (EOPNOTSUPP), left sparse."""
    import errno

    if not hasattr(os, "posix_fallocate"):
        return
    try:
        os.posix_fallocate(fd, 0, size)
    except OSError as exc:
        if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
            raise
