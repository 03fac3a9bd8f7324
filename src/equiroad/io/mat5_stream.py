"""A MATLAB v5 file's numeric arrays a block at a time, stored or zlib-compressed.

``scipy.io.loadmat`` reads a variable whole; a long recording's channels are read here
instead, a block of values at a time, from the file's element table (the layout of the
MAT-file format, MathWorks, "MAT-File Format", R2024a, chapter 1: data elements of an
8-byte tag, ``miMATRIX`` made of array flags, dimensions, name and real part, and
``miCOMPRESSED`` holding one ``miMATRIX`` deflated). A stored array is mapped from the
file; a compressed one is inflated as it is read, sequentially.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from equiroad.errors import InputError

__all__ = ["Mat5Array", "numeric_arrays", "value_reader"]

#: Data types of a data element (their storage dtype), and the two that hold arrays.
_STORAGE = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 9: "f8",
            12: "i8", 13: "u8"}  # fmt: skip
_MI_MATRIX, _MI_COMPRESSED = 14, 15
#: Array classes that hold numbers (double, single, int8 ... uint64).
_NUMERIC_CLASSES = frozenset(range(6, 16))
_COMPLEX_FLAG, _LOGICAL_FLAG = 0x0800, 0x0200
_HEADER_BYTES = 128
#: The first bytes of an array inflated to find its layout (tags, dims, name).
_LAYOUT_BYTES = 4096
#: Compressed bytes fed to the inflater at a time.
_CHUNK = 1 << 20


class _Unreadable(Exception):
    """The element table is not what this reader knows (the caller reads the file whole)."""


@dataclass(frozen=True)
class Mat5Array:
    """One top-level numeric array of a v5 file: where its real part's values are.

    Attributes
    ----------
    name : str
        The variable's name.
    shape : tuple of int
        Its dimensions (column-major storage).
    complex, logical : bool
        Its flags.
    storage : numpy.dtype
        The stored values' type (MATLAB stores a double array in a narrower type when
        that holds it), with the file's byte order.
    data_offset : int
        The first value's byte: in the file, or in the inflated element.
    element : int
        The top-level element's first byte in the file.
    compressed_bytes : int or None
        The deflated stream's length for a compressed element, None for a stored one.
    """

    name: str
    shape: tuple[int, ...]
    complex: bool
    logical: bool
    storage: np.dtype
    data_offset: int
    element: int
    compressed_bytes: int | None

    @property
    def size(self) -> int:
        """How many values."""
        return int(np.prod(self.shape, dtype=np.int64))


def numeric_arrays(path: Path) -> list[Mat5Array] | None:
    """The file's top-level numeric arrays, in file order; None when its element table
    holds something this reader does not follow (then read it whole).

    Parameters
    ----------
    path : Path
        A MATLAB v5 file.
    """
    try:
        with path.open("rb") as handle:
            return list(_arrays(handle, path.stat().st_size))
    except (_Unreadable, zlib.error, ValueError, OverflowError):
        return None


def _arrays(handle: BinaryIO, file_size: int):
    header = handle.read(_HEADER_BYTES)
    if len(header) < _HEADER_BYTES or header[126:128] not in (b"IM", b"MI"):
        raise _Unreadable
    order = "<" if header[126:128] == b"IM" else ">"
    position = _HEADER_BYTES
    while position + 8 <= file_size:
        handle.seek(position)
        kind, nbytes, _ = _tag(handle.read(8), order)
        body = position + 8
        if kind == _MI_COMPRESSED:
            handle.seek(body)
            inflater = zlib.decompressobj()
            head = inflater.decompress(handle.read(min(nbytes, _CHUNK)), _LAYOUT_BYTES)
            found = _layout(head, order, position, nbytes)
            position = body + nbytes
        elif kind == _MI_MATRIX:
            handle.seek(body)
            found = _layout(handle.read(min(nbytes, _LAYOUT_BYTES)), order, position, None,
                            base=body, total=nbytes)  # fmt: skip
            position = body + nbytes + (-nbytes) % 8
        else:  # a lone data element at the top level holds no variable
            position = body + nbytes + (-nbytes) % 8
            continue
        if found is not None:
            yield found


def _tag(raw: bytes, order: str) -> tuple[int, int, int]:
    """``(type, bytes, tag length)``: the small format packs both into 4 bytes."""
    if len(raw) < 8:
        raise _Unreadable
    first = int.from_bytes(raw[:4], "little" if order == "<" else "big")
    if first >> 16:
        return first & 0xFFFF, first >> 16, 4
    return first, int.from_bytes(raw[4:8], "little" if order == "<" else "big"), 8


def _layout(data: bytes, order: str, element: int, compressed: int | None, base: int = 0,
            total: int | None = None) -> Mat5Array | None:  # fmt: skip
    """The array an ``miMATRIX`` element holds (``data`` its first bytes: the matrix's
    own tag first when inflated). None for a class that holds no numbers."""
    at = 0
    if compressed is not None:
        kind, total, _ = _tag(data[:8], order)
        if kind != _MI_MATRIX:
            return None
        at = 8
    if total == 0:  # an empty variable
        return None
    parts = []
    for _ in range(3):  # array flags, dimensions, name
        kind, nbytes, length = _tag(data[at : at + 8], order)
        start = at + length
        parts.append(data[start : start + nbytes])
        at = start + (4 if length == 4 else nbytes + (-nbytes) % 8)
    flags = int.from_bytes(parts[0][:4], "little" if order == "<" else "big")
    dims = np.frombuffer(parts[1], dtype=order + "i4")
    if flags & 0xFF not in _NUMERIC_CLASSES:
        return None
    kind, nbytes, length = _tag(data[at : at + 8], order)
    if kind not in _STORAGE or length == 4:  # a tiny array is read whole
        return None
    storage = np.dtype(order + _STORAGE[kind])
    shape = tuple(int(d) for d in dims)
    if nbytes != storage.itemsize * int(np.prod(shape, dtype=np.int64)):
        raise _Unreadable
    return Mat5Array(parts[2].decode("latin-1").rstrip("\0"), shape, bool(flags & _COMPLEX_FLAG),
                     bool(flags & _LOGICAL_FLAG), storage, base + at + 8, element,
                     compressed)  # fmt: skip


def value_reader(path: Path, array: Mat5Array) -> tuple[Callable[[int, int], np.ndarray], object]:
    """``(read, source)``: ``read(start, stop)`` gives the array's values ``[start,
    stop)`` in storage order (column-major), as stored; ``source`` is the mapped file a
    stored array is sliced from (its pages to give back as it is read), None for a
    compressed array, which is inflated forwards (a read before the last one starts
    again from its first byte).

    Parameters
    ----------
    path : Path
        The file.
    array : Mat5Array
        One of :func:`numeric_arrays`.

    Raises
    ------
    InputError
        When the file ends, or its deflated stream breaks, before the values.
    """
    if array.compressed_bytes is None:
        end = array.data_offset + array.size * array.storage.itemsize
        if end > path.stat().st_size:
            raise InputError(f"{path}: variable {array.name!r} is cut short (the file ends "
                             f"before its {array.size} values)")  # fmt: skip
        values = np.memmap(path, array.storage, mode="r", offset=array.data_offset,
                           shape=(array.size,))  # fmt: skip
        return (lambda start, stop: values[start:stop]), values
    return _Inflating(path, array).read, None


class _Inflating:
    """A compressed array's values, inflated forwards as they are asked for."""

    def __init__(self, path: Path, array: Mat5Array) -> None:
        self._path, self._array = path, array
        self._item = array.storage.itemsize
        self._restart()

    def _restart(self) -> None:
        self._inflater = zlib.decompressobj()
        self._fed = 0  # compressed bytes given to the inflater
        self._at = 0  # inflated bytes passed
        self._pending = b""  # inflated, not yet passed

    def read(self, start: int, stop: int) -> np.ndarray:
        first = self._array.data_offset + start * self._item
        if first < self._at:
            self._restart()
        self._skip(first - self._at)
        wanted = (stop - start) * self._item
        out = bytearray()
        while len(out) < wanted:
            piece = self._take(wanted - len(out))
            out += piece
        return np.frombuffer(bytes(out), self._array.storage)

    def _skip(self, count: int) -> None:
        while count > 0:
            count -= len(self._take(min(count, _CHUNK)))

    def _take(self, most: int) -> bytes:
        if not self._pending:
            self._pending = self._inflate(most)
        piece, self._pending = self._pending[:most], self._pending[most:]
        self._at += len(piece)
        return piece

    def _inflate(self, most: int) -> bytes:
        tail = self._inflater.unconsumed_tail
        if not tail:
            left = self._array.compressed_bytes - self._fed  # type: ignore[operator]
            with self._path.open("rb") as handle:
                handle.seek(self._array.element + 8 + self._fed)
                tail = handle.read(min(_CHUNK, max(left, 0)))
            self._fed += len(tail)
            if not tail:
                raise InputError(f"{self._path}: variable {self._array.name!r} is cut short "
                                 f"(its compressed values end early)")  # fmt: skip
        try:
            piece = self._inflater.decompress(tail, max(most, _CHUNK))
        except zlib.error as exc:
            raise InputError(f"{self._path}: variable {self._array.name!r} cannot be "
                             f"inflated ({exc})") from None  # fmt: skip
        if not piece and self._inflater.eof:
            raise InputError(f"{self._path}: variable {self._array.name!r} is cut short "
                             f"(its compressed values end early)")  # fmt: skip
        return piece
