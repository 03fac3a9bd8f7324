"""Passes over a record that may be mapped from a working file (a long one): a block at
a time, each block's pages given back, results into working arrays
(:mod:`equiroad.working_arrays`). What every identification's conditioning, fit and
held-out check share, so that none holds a record whole."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from equiroad import working_arrays

__all__ = [
    "as_floats",
    "band_filtered_copy",
    "first_non_finite",
    "held_out_figures",
    "less_mean",
    "pass_block",
    "sum_in_blocks",
]


def pass_block() -> int:
    """Samples per block of a pass over a (possibly mapped) record."""
    return working_arrays.BLOCK_ROWS


def as_floats(x: Any) -> np.ndarray:
    """An array of floats as it is (a mapped one is not read whole), else converted.

    Parameters
    ----------
    x : array_like
        The samples.
    """
    is_floats = isinstance(x, np.ndarray) and x.dtype == float
    return x if is_floats else np.asarray(x, dtype=float)


def less_mean(x: np.ndarray) -> tuple[np.ndarray, float]:
    """``x`` less its mean, a block at a time into a working array, and the mean.

    Parameters
    ----------
    x : ndarray
        The samples (a mapped array is read a block at a time).
    """
    spans = list(working_arrays.spans(x.size, pass_block()))
    mean = sum(float(np.sum(x[a:b])) for a, b in spans) / max(x.size, 1)
    out = working_arrays.table_for(x.size, 1)[:, 0]
    for a, b in spans:
        np.subtract(x[a:b], mean, out=out[a:b])
        working_arrays.release(out, x)
    return out, mean


def first_non_finite(x: np.ndarray) -> int | None:
    """The first NaN or inf sample of ``x``, or None.

    Parameters
    ----------
    x : ndarray
        The samples.
    """
    return working_arrays.first_where(x.size, lambda a, b: ~np.isfinite(x[a:b]), pass_block(), (x,))


def band_filtered_copy(x: np.ndarray, fs: float, band: tuple[float, float]) -> np.ndarray:
    """:func:`~equiroad.analysis.metrics.band_filter` of ``x``, a block at a time into a
    working array (:func:`~equiroad.analysis.blockwise_filters.band_filtered`).

    Parameters
    ----------
    x : ndarray
        The samples.
    fs : float
        Sample rate (Hz).
    band : (float, float)
        Band edges (Hz).
    """
    from equiroad.analysis.blockwise_filters import band_filtered

    return band_filtered(lambda a, b: np.asarray(x[a:b], dtype=float), x.size, fs, band, (x,))


def held_out_figures(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    """RMS of ``a - b``, RMS of ``b`` and their correlation, a block at a time.

    Parameters
    ----------
    a, b : ndarray
        A prediction and what it predicts, on the same samples.
    """
    n = a.size
    spans = list(working_arrays.spans(n, pass_block()))
    mean_a = sum(float(np.sum(a[s:e])) for s, e in spans) / n
    mean_b = sum(float(np.sum(b[s:e])) for s, e in spans) / n
    sums = np.zeros(5)  # (a-b)^2, b^2, centred a^2, b^2 and ab
    for s, e in spans:
        x, y = np.asarray(a[s:e]), np.asarray(b[s:e])
        cx, cy = x - mean_a, y - mean_b
        sums += [np.dot(x - y, x - y), np.dot(y, y), np.dot(cx, cx), np.dot(cy, cy),
                 np.dot(cx, cy)]  # fmt: skip
        working_arrays.release(a, b)
    spread = math.sqrt(sums[2] * sums[3])
    return (math.sqrt(sums[0] / n), math.sqrt(sums[1] / n),
            float(sums[4] / spread) if spread > 0 else float("nan"))  # fmt: skip


def sum_in_blocks(values: np.ndarray, start: int, term) -> float:
    """The sum of ``term(block)`` over the samples from ``start``.

    Parameters
    ----------
    values : ndarray
        The samples.
    start : int
        The first one summed.
    term : callable
        ``term(block)``: what is summed of each block.
    """
    total = 0.0
    for a, b in working_arrays.spans(values.size, pass_block(), start):
        total += float(np.sum(term(np.asarray(values[a:b], dtype=float))))
        working_arrays.release(values)
    return total
