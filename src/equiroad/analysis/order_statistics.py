"""Order statistics of long series in bounded memory: the k-th smallest value of a
(mapped) series without sorting or copying it whole.

:func:`kth_smallest` is ``np.partition(x, k)[k]``, the same number. A long series is read
a block at a time: each pass counts the values by 16 more bits of a key that orders the
floats as their bit patterns do (the sign bit flipped for a positive value, every bit
for a negative one), keeps the bucket that holds the k-th and gathers it once it is
small; at most four passes, whatever the values.
"""

from __future__ import annotations

import numpy as np

from equiroad.errors import InputError
from equiroad.working_arrays import BLOCK_ROWS, release, spans

__all__ = ["SELECTED_WHOLE_BELOW", "kth_smallest", "median"]

#: Below this many values the series is partitioned whole (numpy's selection).
SELECTED_WHOLE_BELOW = 1 << 20
_DIGIT_BITS = 16
_SIGN = np.uint64(1 << 63)


def kth_smallest(x: np.ndarray, k: int) -> float:
    """The ``k``-th smallest value of ``x`` (0: the least), as ``np.partition(x, k)[k]``.

    Parameters
    ----------
    x : ndarray, shape (N,)
        The series (a mapped working array is read a block at a time, its pages given
        back).
    k : int
        The rank, 0 to N - 1.
    """
    n = x.size
    if not 0 <= k < n:
        raise InputError(f"rank {k} out of {n} values", "k")
    if n < SELECTED_WHOLE_BELOW:
        return float(np.partition(np.asarray(x, dtype=float), k)[k])
    prefix, known = np.uint64(0), 0  # the key's top `known` bits, and the rank within them
    while known < 64:
        shift = np.uint64(64 - known - _DIGIT_BITS)
        counts = np.zeros(1 << _DIGIT_BITS, dtype=np.int64)
        for a, b in spans(n, BLOCK_ROWS):
            keys = _within(_keys(x[a:b]), prefix, known)
            counts += np.bincount((keys >> shift).astype(np.int64) & 0xFFFF,
                                  minlength=counts.size)  # fmt: skip
            release(x)
        below = np.cumsum(counts)
        digit = int(np.searchsorted(below, k, side="right"))
        k -= int(below[digit - 1]) if digit else 0
        prefix = (prefix << np.uint64(_DIGIT_BITS)) | np.uint64(digit)
        known += _DIGIT_BITS
        if counts[digit] <= SELECTED_WHOLE_BELOW:  # few enough to gather and select
            gathered = []
            for a, b in spans(n, BLOCK_ROWS):
                gathered.append(_within(_keys(x[a:b]), prefix, known))
                release(x)
            keys = np.partition(np.concatenate(gathered), k)[k]
            return float(_values(np.array([keys], dtype=np.uint64))[0])
    return float(_values(np.array([prefix], dtype=np.uint64))[0])  # every bit known: all equal


def median(x: np.ndarray) -> float:
    """``np.median(x)``, the same number, without a copy of a long ``x``: its middle value,
    or the mean of its two middle ones.

    Parameters
    ----------
    x : ndarray, shape (N,)
        The series (N at least 1).
    """
    n = x.size
    if n < SELECTED_WHOLE_BELOW:
        return float(np.median(np.asarray(x, dtype=float)))
    if n % 2:
        return kth_smallest(x, n // 2)
    return float(np.mean([kth_smallest(x, n // 2 - 1), kth_smallest(x, n // 2)]))


def _keys(values: np.ndarray) -> np.ndarray:
    """Unsigned keys in the floats' order."""
    bits = np.ascontiguousarray(values, dtype=float).view(np.uint64)
    return np.where(bits & _SIGN, ~bits, bits | _SIGN)


def _values(keys: np.ndarray) -> np.ndarray:
    """The floats of :func:`_keys`' keys."""
    bits = np.where(keys & _SIGN, keys & ~_SIGN, ~keys)
    return bits.view(float)


def _within(keys: np.ndarray, prefix: np.uint64, known: int) -> np.ndarray:
    """The keys whose top ``known`` bits are ``prefix``."""
    if known == 0:
        return keys
    return keys[(keys >> np.uint64(64 - known)) == prefix]
