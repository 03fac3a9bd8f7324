"""Figures of a record given a block at a time: count, mean, spread, RMS and extremes
(:class:`RunningStats`), for a long series read from its working file."""

from __future__ import annotations

import numpy as np

__all__ = ["RunningStats"]


class RunningStats:
    """Count, mean, spread and extremes of a record given in blocks (Chan's pairwise
    update of the sum of squared deviations: no cancellation of a large mean)."""

    def __init__(self) -> None:
        self.count = 0
        self.mean = 0.0
        self._m2 = 0.0
        self.sum_squares = 0.0
        self.minimum = np.inf
        self.maximum = -np.inf
        self.finite = True

    def add(self, x: np.ndarray) -> None:
        """Add the next block.

        Parameters
        ----------
        x : ndarray
            The block.
        """
        x = np.asarray(x, dtype=float)
        if x.size == 0:
            return
        if not np.all(np.isfinite(x)):
            self.finite = False
        m = x.size
        mean = float(np.mean(x))
        m2 = float(np.sum((x - mean) ** 2))
        total = self.count + m
        delta = mean - self.mean
        self._m2 += m2 + delta * delta * self.count * m / total
        self.mean += delta * m / total
        self.count = total
        self.sum_squares += float(np.sum(x * x))
        self.minimum = min(self.minimum, float(np.min(x)))
        self.maximum = max(self.maximum, float(np.max(x)))

    @property
    def rms(self) -> float:
        """Root mean square."""
        return float(np.sqrt(self.sum_squares / self.count)) if self.count else 0.0

    @property
    def std(self) -> float:
        """Standard deviation about the mean (population)."""
        return float(np.sqrt(self._m2 / self.count)) if self.count else 0.0

    @property
    def ptp(self) -> float:
        """Peak to peak."""
        return self.maximum - self.minimum

    @property
    def peak(self) -> float:
        """Largest absolute value."""
        return max(abs(self.minimum), abs(self.maximum))
