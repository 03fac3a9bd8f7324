"""Compiled passes of :func:`equiroad.analysis.spectra.welch_in_blocks`: the segments of
a block windowed (each its mean removed) into one buffer, and their power summed, with
no temporary of the block's size (numpy's mean, difference, product and squares were
more than half of an estimate's time, beside its FFT)."""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def window_segments(block, step, window, out):  # pragma: no cover - compiled
    """Row r of ``out``: ``block[r * step : r * step + len(window)]`` less its mean,
    times ``window``."""
    rows, segment = out.shape
    for r in range(rows):
        start = r * step
        mean = 0.0
        for i in range(segment):
            mean += block[start + i]
        mean /= segment
        residual = 0.0  # a second pass takes the sum's rounding off the mean (as numpy's)
        for i in range(segment):
            residual += block[start + i] - mean
        mean += residual / segment
        for i in range(segment):
            out[r, i] = (block[start + i] - mean) * window[i]


@njit(cache=True, nogil=True)
def add_power(spectrum, total):  # pragma: no cover - compiled
    """``total`` plus the sum over the rows of ``|spectrum|^2``."""
    rows, bins = spectrum.shape
    for r in range(rows):
        for k in range(bins):
            v = spectrum[r, k]
            total[k] += v.real * v.real + v.imag * v.imag
