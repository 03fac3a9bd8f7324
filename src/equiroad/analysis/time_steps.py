"""The steps of a (long, mapped) time column a block at a time: the first step that is
wrong, and the median step selected exactly without the steps' series (a CSV's time
column, an MDF channel's master, a speed channel at the logger's rate).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

__all__ = ["LARGE_TABLE_BYTES", "first_step", "median_of", "median_step", "steps"]

#: A time column from which its steps' median is selected block by block (8 MB of steps).
LARGE_TABLE_BYTES = 1 << 23
_BINS = 4096


def median_step(t: np.ndarray) -> float:
    """``np.median(np.diff(t))`` exactly, without the steps' series: each middle value
    selected in passes over the steps a block at a time, each pass counting them in
    4096 bins of the range still holding it (a few passes: the range shrinks 4096-fold
    each, down to one value).

    Parameters
    ----------
    t : ndarray
        The times (s), at least two.
    """
    m = t.size - 1
    if m * 8 < LARGE_TABLE_BYTES:  # a short column: numpy's own
        return float(np.median(np.diff(t)))
    middle = [_ranked_step(t, m // 2)] if m % 2 else [_ranked_step(t, m // 2 - 1),
                                                      _ranked_step(t, m // 2)]  # fmt: skip
    return float(np.mean(middle))


def steps(t: np.ndarray) -> Iterator[np.ndarray]:
    """``np.diff(t)`` a block at a time, ``t``'s pages given back as it goes.

    Parameters
    ----------
    t : ndarray
        The times (s).
    """
    from equiroad import working_arrays

    release, rows = working_arrays.release, working_arrays.BLOCK_ROWS
    try:
        for first in range(0, t.size - 1, rows):
            yield np.diff(t[first : first + rows + 1])
            release(t)
    finally:
        release(t)


def _ranked_step(t: np.ndarray, rank: int) -> float:
    """The step of rank ``rank`` (0 the smallest) among ``np.diff(t)`` (:func:`_ranked`)."""
    return _ranked(lambda: steps(t), rank)


def median_of(blocks: Callable[[], Iterator[np.ndarray]]) -> float:
    """``np.median`` of the values ``blocks()`` yields a block at a time, exactly,
    without them side by side (:func:`median_step`'s selection).

    Parameters
    ----------
    blocks : callable
        ``blocks()``: a new pass over the values, an array a block (empty ones too).
    """
    count = sum(int(block.size) for block in blocks())
    if count == 0:
        return float("nan")
    if count % 2:
        return _ranked(blocks, count // 2)
    return float(np.mean([_ranked(blocks, count // 2 - 1), _ranked(blocks, count // 2)]))


def _ranked(blocks: Callable[[], Iterator[np.ndarray]], rank: int) -> float:
    """The value of rank ``rank`` (0 the smallest) among those ``blocks()`` yields: the
    range that holds it cut in :data:`_BINS` bins a pass, the bin holding it the next
    range (its own lowest and highest value), until the range is one value. The bins'
    index is monotone in the value, so every value within a bin's range is in that bin."""
    low, high = np.inf, -np.inf
    for step in blocks():
        if step.size:
            low, high = min(low, float(step.min())), max(high, float(step.max()))
    below = 0  # values under ``low``
    for _ in range(64):  # each pass shrinks the range 4096-fold: a double's in six
        if low == high:
            return low
        width = (high - low) / _BINS

        def binned(step, low=low, high=high, width=width):
            inside = step[(step >= low) & (step <= high)]
            return inside, np.minimum(((inside - low) / width).astype(np.int64), _BINS - 1)

        counts = np.zeros(_BINS, dtype=np.int64)
        for step in blocks():
            counts += np.bincount(binned(step)[1], minlength=_BINS)
        total = np.cumsum(counts)
        k = int(np.searchsorted(total, rank - below, side="right"))
        below += int(total[k - 1]) if k else 0
        low, high = np.inf, -np.inf
        for step in blocks():
            inside, bins = binned(step)
            mine = inside[bins == k]
            if mine.size:
                low, high = min(low, float(mine.min())), max(high, float(mine.max()))
    # (not reached: each pass shrinks the range 4096-fold) the range's values, sorted
    inside = [step[(step >= low) & (step <= high)] for step in blocks()]
    return float(np.sort(np.concatenate(inside))[rank - below])


def first_step(t: np.ndarray, wrong: Callable[[np.ndarray], np.ndarray]) -> int | None:
    """The first ``i`` whose step ``t[i + 1] - t[i]`` is ``wrong`` (a vectorised test),
    a block of steps at a time (a mapped column's pages given back as it goes).

    Parameters
    ----------
    t : ndarray
        The times (s).
    wrong : callable
        ``wrong(steps)``: a boolean array, True where a step is wrong.
    """
    first = 0
    for step in steps(t):
        found = np.flatnonzero(wrong(step))
        if found.size:
            return first + int(found[0])
        first += step.size
    return None
