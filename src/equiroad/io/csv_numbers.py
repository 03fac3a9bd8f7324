"""The numbers of a CSV table's data rows, parsed by a compiled pass over the file's
bytes: what numpy's reader gives, bit for bit, several times faster.

A cell is a decimal number: an optional sign, digits with the dialect's decimal mark,
an optional exponent. Where its digits make an integer below 2^53 and its power of ten
is at most 22 either way, the value is that integer times or over an exact power of ten,
one correctly rounded operation: the nearest double, as ``float()`` gives it (Clinger's
fast path). Any other cell (more digits, a large exponent, ``nan`` or ``inf``) is parsed
by ``float()`` from its bytes. Anything that is not a table of numbers (a quote, an empty
or missing cell, a row too long or short, a non-ASCII byte) stops the pass: the caller's
own reader then reads the file and names the fault.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numba import njit

from equiroad.io.series_store import release, table_for

__all__ = ["CHUNK_BYTES", "parse_numbers"]

#: Exact powers of ten (10^22 is the largest that a double holds exactly).
_POWERS = np.array([10.0**k for k in range(23)])
#: Cells parsed by float() at most, as a share of all (more: numpy's reader is as fast:
#: a file of 17-digit numbers, numpy's savetxt default, say).
_SLOW_SHARE = 0.01
#: Statuses of the compiled pass.
_DONE, _NOT_A_TABLE = 0, 1


def parse_numbers(
    path: str | Path, skip_lines: int, columns: int, delimiter: str, decimal: str
) -> np.ndarray | None:
    """The data rows of a CSV file as floats, shape (rows, columns), or None where the
    file is not a plain table of numbers (the caller's reader then reads it).

    The file is read :data:`CHUNK_BYTES` at a time, each chunk cut after its last line
    end, so that the bytes held beside the values are one chunk's (the whole file and a
    mask of its line ends were three times an hour of four channels' values).

    Parameters
    ----------
    path : str or Path
        The file (UTF-8 or ASCII).
    skip_lines : int
        Lines before the first data row.
    columns : int
        Cells per row.
    delimiter, decimal : str
        One character each.
    """
    with open(path, "rb") as handle:
        start = _data_start(handle, skip_lines)
        if start is None:
            return None
        rows = _line_ends_from(handle, start) + 1
        # column-major: each column of the result a contiguous array as it is (a
        # row-major table was split into column copies beside it); a long file's
        # values in a working file, given back a chunk at a time
        out = table_for(rows, columns)
        capacity = max(1024, int(_SLOW_SHARE * rows * columns))
        spans = np.empty((capacity, 3), dtype=np.int64)
        handle.seek(start)
        done, slow_cells, carry = 0, 0, b""
        while True:
            chunk = handle.read(CHUNK_BYTES)
            data = carry + chunk if carry else chunk
            if chunk:
                cut = data.rfind(b"\n") + 1
                if cut == 0:  # no line end yet: a line longer than a chunk
                    carry = data
                    continue
                data, carry = data[:cut], data[cut:]
            buf = np.frombuffer(data, dtype=np.uint8)
            status, parsed, slow = _parse(buf, 0, columns, ord(delimiter), ord(decimal),
                                          _POWERS, out, spans, done)  # fmt: skip
            slow_cells += slow
            if status != _DONE or slow_cells > capacity:
                return None
            for cell, first, last in spans[:slow]:
                text = buf[first:last].tobytes().decode("ascii")
                if decimal != ".":
                    text = text.replace(decimal, ".")
                try:
                    out.flat[cell] = float(text)
                except ValueError:
                    return None
            done = parsed
            release(out)  # (a table in memory: nothing)
            if not chunk:
                return out[:done]


#: Bytes of the file read at a time (a chunk ends after its last line end).
CHUNK_BYTES = 1 << 24
#: At least this much of the file's start is searched for its header's lines.
_HEAD_BYTES = 1 << 20


def _data_start(handle, skip_lines: int) -> int | None:
    """The byte where the data rows start (after a UTF-8 byte-order mark and
    ``skip_lines`` lines), None where the file's first MB (or chunk) holds fewer lines."""
    head = np.frombuffer(handle.read(max(CHUNK_BYTES, _HEAD_BYTES)), dtype=np.uint8)
    start = 3 if head[:3].tobytes() == b"\xef\xbb\xbf" else 0
    if skip_lines > 0:
        ends = np.flatnonzero(head == 10)
        if ends.size < skip_lines:
            return None
        start = int(ends[skip_lines - 1]) + 1
    return start


def _line_ends_from(handle, start: int) -> int:
    """How many line ends the file holds from byte ``start`` on (a chunk at a time)."""
    handle.seek(start)
    count = 0
    while chunk := handle.read(CHUNK_BYTES):
        count += int(np.count_nonzero(np.frombuffer(chunk, dtype=np.uint8) == 10))
    return count


@njit(cache=True, nogil=True)
def _parse(buf, start, columns, delimiter, decimal, powers, out, spans,
           first_row):  # pragma: no cover  # fmt: skip
    """The compiled pass from row ``first_row`` of ``out`` on: ``(status, rows so far,
    slow cells)``; ``spans`` holds each slow cell's (flat index in ``out``, first byte,
    end byte)."""
    n = buf.size
    i = start
    row = first_row
    slow = 0
    while i < n:
        # a blank line (the file's last, say) is no row
        j = i
        while j < n and (buf[j] == 32 or buf[j] == 13 or (buf[j] == 9 and delimiter != 9)):
            j += 1
        if j >= n:
            break
        if buf[j] == 10:
            i = j + 1
            continue
        if row >= out.shape[0]:
            return 1, row, slow
        for col in range(columns):
            while i < n and (buf[i] == 32 or (buf[i] == 9 and delimiter != 9)):
                i += 1
            first = i
            negative = False
            if i < n and (buf[i] == 45 or buf[i] == 43):  # - +
                negative = buf[i] == 45
                i += 1
            mantissa = 0
            scale = 0
            seen = False
            exact = True
            while i < n and 48 <= buf[i] <= 57:
                seen = True
                if mantissa < 100_000_000_000_000_000:
                    mantissa = mantissa * 10 + (buf[i] - 48)
                else:  # beyond int64: float() reads it
                    exact = False
                    scale += 1
                i += 1
            if i < n and buf[i] == decimal:
                i += 1
                while i < n and 48 <= buf[i] <= 57:
                    seen = True
                    if mantissa < 100_000_000_000_000_000:
                        mantissa = mantissa * 10 + (buf[i] - 48)
                        scale -= 1
                    else:
                        exact = False
                    i += 1
            if seen and i < n and (buf[i] == 101 or buf[i] == 69):  # e E
                i += 1
                sign = 1
                if i < n and (buf[i] == 45 or buf[i] == 43):
                    sign = -1 if buf[i] == 45 else 1
                    i += 1
                power = 0
                any_digit = False
                while i < n and 48 <= buf[i] <= 57:
                    any_digit = True
                    if power < 100_000:
                        power = power * 10 + (buf[i] - 48)
                    i += 1
                if not any_digit:
                    return 1, row, slow
                scale += sign * power
            if not seen:
                # nan, inf and their spellings: float() reads them; anything else stops
                while i < n and ((65 <= buf[i] <= 90) or (97 <= buf[i] <= 122)):
                    i += 1
                if i == first or (i == first + 1 and (buf[first] == 45 or buf[first] == 43)):
                    return 1, row, slow
                exact = False
            end = i
            while i < n and (buf[i] == 32 or buf[i] == 13 or (buf[i] == 9 and delimiter != 9)):
                i += 1
            if col < columns - 1:
                if i >= n or buf[i] != delimiter:
                    return 1, row, slow
                i += 1
            elif i < n:
                if buf[i] != 10:
                    return 1, row, slow
                i += 1
            if exact and mantissa < 9_007_199_254_740_992 and -22 <= scale <= 22:
                value = float(mantissa)
                value = value * powers[scale] if scale >= 0 else value / powers[-scale]
                out[row, col] = -value if negative else value
            else:
                if slow >= spans.shape[0]:
                    return 1, row, slow
                spans[slow, 0] = row * columns + col
                spans[slow, 1] = first
                spans[slow, 2] = end
                slow += 1
                out[row, col] = 0.0
        row += 1
    return 0, row, slow
