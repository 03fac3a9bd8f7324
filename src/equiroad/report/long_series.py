"""The figures' passes over long series, a block at a time: what a figure draws or
quotes of a record (its envelope, its largest value, its RMS) without a record-length
temporary, so that a report's memory does not grow with the record.

A series is an array (a mapped one is read block by block and its pages given back as
the pass goes) or a :class:`Series`, an elementwise expression of equal-length arrays
(the error ``measured - simulated``) evaluated a block at a time.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

__all__ = [
    "BLOCK_SAMPLES",
    "Series",
    "every",
    "give_back",
    "largest_abs_index",
    "mean",
    "measured_samples",
    "part",
    "rms",
    "size",
]

#: Samples read at once (8 MB of float64).
BLOCK_SAMPLES = 1 << 20


class Series:
    """An elementwise expression of equal-length arrays, evaluated a block at a time.

    Parameters
    ----------
    combine : callable
        Takes one block of each array, returns the expression's block.
    *arrays : ndarray
        The arrays (mapped ones too), of one length.
    """

    def __init__(self, combine: Callable[..., np.ndarray], *arrays: Any) -> None:
        self.combine = combine
        self.arrays = arrays
        self.size = int(np.shape(arrays[0])[0])

    def part(self, start: int, stop: int) -> np.ndarray:
        """The expression's samples ``[start, stop)``.

        Parameters
        ----------
        start, stop : int
            The samples.
        """
        return self.combine(*(np.asarray(x[start:stop], dtype=float) for x in self.arrays))

    def __getitem__(self, selection: slice) -> np.ndarray:
        start, stop, step = selection.indices(self.size)
        return self.part(start, stop)[::step]


def size(x: Any) -> int:
    """Samples of a series.

    Parameters
    ----------
    x : ndarray or Series
        The series.
    """
    return x.size if isinstance(x, Series) else int(np.shape(x)[0])


def part(x: Any, start: int, stop: int) -> np.ndarray:
    """Samples ``[start, stop)`` of a series, as an array.

    Parameters
    ----------
    x : ndarray or Series
        The series.
    start, stop : int
        The samples.
    """
    return x.part(start, stop) if isinstance(x, Series) else np.asarray(x[start:stop])


def give_back(*series: Any) -> None:
    """The resident pages of the mapped arrays behind ``series`` given back (they are
    read again when next used); plain arrays are left as they are.

    Parameters
    ----------
    *series : ndarray, Series or None
        The series (None: nothing).
    """
    from equiroad.io.series_store import release

    for x in series:
        release(*(x.arrays if isinstance(x, Series) else (x,)))


def every(x: Any, step: int, start: int = 0, stop: int | None = None) -> np.ndarray:
    """``x[start:stop:step]`` read a block at a time, the pages given back as it goes
    (a strided view of a mapped series touches every page of it when the step is
    shorter than a page: an hour's band drawn left 29 MB a series resident).

    Parameters
    ----------
    x : ndarray or Series
        The series.
    step : int
        Every ``step``-th sample.
    start, stop : int
        The samples, as a slice's.
    """
    stop = size(x) if stop is None else stop
    per = max(1, BLOCK_SAMPLES // step) * step  # whole steps a block
    out = []
    for a in range(start, stop, per):
        out.append(np.array(part(x, a, min(stop, a + per))[::step]))
        give_back(x)
    return np.concatenate(out) if out else np.empty(0)


def _spans(n: int, start: int = 0) -> Iterator[tuple[int, int]]:
    block = BLOCK_SAMPLES  # read here, so that a test can make the blocks small
    for a in range(start, n, block):
        yield a, min(a + block, n)


def measured_samples(t: np.ndarray, unmeasured: Sequence[tuple[float, float]]) -> np.ndarray:
    """Whether each sample at times ``t`` (s) lies outside the ``unmeasured`` stretches.

    Parameters
    ----------
    t : ndarray
        Sample times (s), increasing.
    unmeasured : sequence of (float, float)
        Stretches (s) no sensor measured, ends included.
    """
    kept = np.ones(t.shape, dtype=bool)
    for start, end in unmeasured:
        kept[np.searchsorted(t, start, "left") : np.searchsorted(t, end, "right")] = False
    return kept


def _kept(t: Any, a: int, b: int, unmeasured: Sequence[tuple[float, float]]) -> np.ndarray | None:
    """Whether samples ``[a, b)`` lie outside the ``unmeasured`` stretches (None: all)."""
    return measured_samples(np.asarray(t[a:b]), unmeasured) if unmeasured else None


def largest_abs_index(
    x: Any, start: int = 0, t: Any = None, unmeasured: Sequence[tuple[float, float]] = ()
) -> int:
    """Index of the largest ``|x|`` from sample ``start`` on (the first such), the
    ``unmeasured`` stretches (s, on the times ``t``) counted as zero: ``start +
    argmax(|where(kept, x, 0)[start:]|)``.

    Parameters
    ----------
    x : ndarray or Series
        The series.
    start : int
        The first sample considered.
    t : ndarray, optional
        Sample times (s), needed with ``unmeasured``.
    unmeasured : sequence of (float, float)
        Stretches (s) counted as zero, ends included.
    """
    best, where = -1.0, start
    for a, b in _spans(size(x), start):
        values = np.abs(part(x, a, b))
        kept = _kept(t, a, b, unmeasured)
        if kept is not None:
            values[~kept] = 0.0
        k = int(np.argmax(values))
        if values[k] > best:
            best, where = float(values[k]), a + k
        give_back(x, t)
    return where


def mean(x: Any) -> float:
    """The mean of a series (its blocks' sums added).

    Parameters
    ----------
    x : ndarray or Series
        The series.
    """
    n = size(x)
    total = 0.0
    for a, b in _spans(n):
        total += float(np.sum(part(x, a, b)))
        give_back(x)
    return total / n if n else float("nan")


def rms(x: Any, t: Any = None, unmeasured: Sequence[tuple[float, float]] = ()) -> float:
    """The root mean square of a series outside the ``unmeasured`` stretches (s, on the
    times ``t``); NaN when no sample is left.

    Parameters
    ----------
    x : ndarray or Series
        The series.
    t : ndarray, optional
        Sample times (s), needed with ``unmeasured``.
    unmeasured : sequence of (float, float)
        Stretches (s) left out, ends included.
    """
    total, count = 0.0, 0
    for a, b in _spans(size(x)):
        values = part(x, a, b)
        kept = _kept(t, a, b, unmeasured)
        if kept is not None:
            values = values[kept]
        total += float(np.dot(values, values))
        count += values.size
        give_back(x, t)
    return float(np.sqrt(total / count)) if count else float("nan")
