"""Rows of doubles as CSV text, ``"%.12g"`` each, by a compiled pass: the bytes of
Python's (and ``np.savetxt``'s) formatting, several times faster.

A value's twelve significant digits are its magnitude times an exact power of ten
(at most 10^22), rounded once: right wherever that product is not within the product's
own rounding of a half (about 3 parts in 10^4 of a digit). The few values that are, and
those too large or small for an exact power (beyond 1e-11 to 1e33), are formatted by
Python's ``%`` and copied in. ``%g`` then writes them as C does: fixed notation for
exponents -4 to 11, else ``d.ddde+XX``, trailing zeros dropped.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["DIGITS", "format_rows"]

#: Significant digits, as ``"%.12g"``.
DIGITS = 12
_POWERS = np.array([10.0**k for k in range(23)])
#: The words of the values that are not numbers, as bytes.
_WORDS = tuple(np.frombuffer(w, dtype=np.uint8).copy() for w in (b"nan", b"inf", b"-inf", b"0",
                                                                 b"-0"))  # fmt: skip
#: A rounding this close to a half (in units of the last digit) is left to Python.
_MARGIN = 1e-3
#: Bytes a value takes at most: sign, 12 digits, point, "e-XXX".
_WIDTH = 24


def format_rows(block: np.ndarray) -> bytes:
    """The rows of ``block`` (M, C) as CSV lines (ASCII), each value ``"%.12g"``.

    Parameters
    ----------
    block : ndarray, shape (M, C)
        The values.
    """
    values = np.ascontiguousarray(block, dtype=float)
    rows, columns = values.shape
    flat = values.ravel()
    out = np.empty(rows * (columns * (_WIDTH + 1)) + 1, dtype=np.uint8)
    left = np.empty(max(16, flat.size // 64), dtype=np.int64)  # value, then where
    where = np.empty_like(left)
    size, count = _write(flat, columns, _POWERS, _MARGIN, out, left, where, *_WORDS)
    if count < 0:  # more values than expected need Python: all of them, then
        row = ",".join(["%.12g"] * columns) + "\n"
        return ((row * rows) % tuple(flat.tolist())).encode("ascii")
    if count == 0:
        return out[:size].tobytes()
    pieces, start = [], 0
    for value, at in zip(flat[left[:count]].tolist(), where[:count].tolist(), strict=True):
        pieces.append(out[start:at].tobytes())
        pieces.append(b"%.12g" % value)
        start = at
    pieces.append(out[start:size].tobytes())
    return b"".join(pieces)


@njit(cache=True, nogil=True)
def _digits(a, powers):  # pragma: no cover - compiled
    """``(digits, exponent, fraction)``: ``a`` (> 0, finite) as a 12-digit integer times
    10^(exponent - 11), and how far the scaled value was from its rounding (0.5: a
    tie); exponent 999 where no exact power reaches it."""
    _, binary = math.frexp(a)
    exponent = int(np.floor((binary - 1) * 0.30102999566398120))  # within one of log10
    for _ in range(3):
        k = DIGITS - 1 - exponent
        if k > 22 or k < -22:
            return 0, 999, 0.0
        scaled = a * powers[k] if k >= 0 else a / powers[-k]
        whole = math.floor(scaled)
        # the exponent from the value before its rounding; a rounding up to 10^12 is
        # then a carry into the next exponent (9.9999999999995 is "10")
        if whole >= 1_000_000_000_000:
            exponent += 1
        elif whole < 100_000_000_000:
            exponent -= 1
        else:
            fraction = scaled - whole
            digits = int(whole) + (1 if fraction >= 0.5 else 0)
            if digits == 1_000_000_000_000:
                return 100_000_000_000, exponent + 1, fraction
            return digits, exponent, fraction
    return 0, 999, 0.0


@njit(cache=True, nogil=True)
def _put(out, at, word):  # pragma: no cover - compiled
    """``word`` (a byte array) at ``at``; the next position."""
    for j in range(word.size):
        out[at + j] = word[j]
    return at + word.size


@njit(cache=True, nogil=True)
def _write(
    flat, columns, powers, margin, out, left, where, nan, inf, minus_inf, zero, minus_zero
):  # pragma: no cover - compiled
    """Every value, a comma between and a newline after each row: ``(bytes, count)``,
    the values left to Python (module notes) in ``left`` with their places in
    ``where`` (count -1: more than they hold)."""
    at = 0
    count = 0
    buf = np.empty(DIGITS, dtype=np.uint8)
    for i in range(flat.size):
        v = flat[i]
        if v != v:
            at = _put(out, at, nan)
        elif np.isinf(v):
            at = _put(out, at, inf if v > 0 else minus_inf)
        elif v == 0.0:
            at = _put(out, at, minus_zero if np.signbit(v) else zero)
        else:
            digits, exponent, fraction = _digits(abs(v), powers)
            if exponent == 999 or abs(fraction - 0.5) < margin:
                if count >= left.size:
                    return at, -1
                left[count] = i
                where[count] = at
                count += 1
            else:
                if v < 0:
                    out[at] = 45  # -
                    at += 1
                # unsigned halves of six digits: integer division by constants without
                # Python's sign rules (those made this loop four times slower)
                high = np.uint32(digits // 1_000_000)
                low = np.uint32(digits - np.int64(high) * 1_000_000)
                for j in range(DIGITS - 1, 5, -1):
                    rest = low // np.uint32(10)
                    buf[j] = 48 + (low - rest * np.uint32(10))
                    low = rest
                for j in range(5, -1, -1):
                    rest = high // np.uint32(10)
                    buf[j] = 48 + (high - rest * np.uint32(10))
                    high = rest
                last = DIGITS - 1
                while last > 0 and buf[last] == 48:
                    last -= 1  # trailing zeros go, as %g drops them
                if -4 <= exponent < DIGITS:
                    if exponent >= 0:
                        for j in range(exponent + 1):
                            out[at] = buf[j] if j <= last else 48
                            at += 1
                        if last > exponent:
                            out[at] = 46  # .
                            at += 1
                            for j in range(exponent + 1, last + 1):
                                out[at] = buf[j]
                                at += 1
                    else:
                        out[at] = 48
                        out[at + 1] = 46
                        at += 2
                        for _ in range(-exponent - 1):
                            out[at] = 48
                            at += 1
                        for j in range(last + 1):
                            out[at] = buf[j]
                            at += 1
                else:
                    out[at] = buf[0]
                    at += 1
                    if last > 0:
                        out[at] = 46
                        at += 1
                        for j in range(1, last + 1):
                            out[at] = buf[j]
                            at += 1
                    out[at] = 101  # e
                    out[at + 1] = 45 if exponent < 0 else 43
                    at += 2
                    e = abs(exponent)
                    if e >= 100:
                        out[at] = 48 + e // 100
                        at += 1
                    out[at] = 48 + (e // 10) % 10
                    out[at + 1] = 48 + e % 10
                    at += 2
        out[at] = 44 if (i + 1) % columns else 10  # , or a newline
        at += 1
    return at, count
