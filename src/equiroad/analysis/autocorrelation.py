"""A long series' autocorrelation at its first lags, summed a block at a time.

What a time-domain fit's standard errors need (the residual's samples are not
independent: :func:`correlation_factor`), without the residual held whole or its
transform twice the record's length: each block's products with the lags before it
come from one FFT of the block and the samples carried from the block before.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from equiroad.errors import InputError

__all__ = ["LaggedProducts", "correlation_factor", "correlation_factor_of"]

#: The lags (samples) a correlation factor sums up to, at most.
MAX_LAG = 2000


class LaggedProducts:
    """Sums ``P_k = sum_t r_t r_(t+k)`` for lags ``k < lags`` of a series given in blocks,
    with the sums that centre them on any mean afterwards.

    Parameters
    ----------
    lags : int
        The lags summed (0 to ``lags - 1``).
    """

    def __init__(self, lags: int) -> None:
        if lags < 1:
            raise InputError(f"must be at least 1, got {lags}", "lags")
        self.lags = lags
        self.products = np.zeros(lags)
        self.count = 0
        self.total = 0.0
        self._head = np.zeros(0)  # the series' first samples, up to lags
        self._tail = np.zeros(0)  # the last samples seen, up to lags

    def add(self, block: np.ndarray) -> None:
        """Add the next block of the series.

        Parameters
        ----------
        block : ndarray
            The next samples.
        """
        from scipy import fft

        a = np.asarray(block, dtype=float)
        if a.size == 0:
            return
        carried = self._tail.size
        joined = np.concatenate([self._tail, a])
        size = fft.next_fast_len(joined.size + self.lags, real=True)
        # sum_j a_j joined_(carried + j - k): the block against itself and what came before
        placed = np.zeros(size)
        placed[carried : carried + a.size] = a
        lagged = fft.irfft(fft.rfft(placed) * np.conj(fft.rfft(joined, size)), size)
        self.products += lagged[: self.lags]
        if self._head.size < self.lags:
            self._head = np.concatenate([self._head, a[: self.lags - self._head.size]])
        self._tail = joined[-self.lags :].copy()
        self.count += a.size
        self.total += float(np.sum(a))

    def centred(self, mean: float) -> np.ndarray:
        """``sum_t (r_t - mean)(r_(t+k) - mean)`` over the pairs the series holds, for
        each lag (fewer than ``count`` of them).

        Parameters
        ----------
        mean : float
            The mean taken off.
        """
        k = np.arange(min(self.lags, self.count))
        head = np.concatenate([[0.0], np.cumsum(self._head)])[k]  # sum of the first k
        tail = np.concatenate([[0.0], np.cumsum(self._tail[::-1])])[k]  # of the last k
        pairs = self.count - k
        return self.products[: k.size] - mean * (2.0 * self.total - head - tail) + pairs * mean**2


def correlation_factor(rho: np.ndarray) -> float:
    """``1 + 2 sum rho_k`` over the lags before the first below 0.05: how many samples
    of a coloured residual are worth one independent one (at least 1).

    Parameters
    ----------
    rho : ndarray
        The autocorrelation, ``rho[0] = 1``.
    """
    below = np.nonzero(rho[1:] < 0.05)[0]
    last = int(below[0]) + 1 if below.size else rho.size
    return max(1.0, 1.0 + 2.0 * float(np.sum(rho[1:last])))


def correlation_factor_of(series: Sequence[LaggedProducts]) -> float:
    """The correlation factor of several series' residuals taken together, each centred on
    their common mean (the pairs within each series; none across two).

    Parameters
    ----------
    series : sequence of LaggedProducts
        Each channel's sums, over the same lags.
    """
    count = sum(s.count for s in series)
    if count < 10:
        return 1.0
    mean = sum(s.total for s in series) / count
    lags = min(min(s.lags for s in series), count // 4)
    summed = np.zeros(max(lags, 1))
    for s in series:
        centred = s.centred(mean)[:lags]
        summed[: centred.size] += centred
    if summed[0] <= 0:
        return 1.0
    return correlation_factor(summed / summed[0])
