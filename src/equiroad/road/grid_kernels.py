"""Compiled passes that put a drive's samples on the distance grid: each grid cell's
samples averaged (:func:`cell_means`), and the cubic spline through the averages
(:mod:`equiroad.analysis.spline_kernels`, whose names are here too): scipy's spline
held about 20 copies of a record-length series at once, a survey's peak.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from equiroad.analysis.spline_kernels import (
    evaluate_on_grid,
    not_a_knot_slopes,
    slopes_backward,
    slopes_forward,
)

__all__ = [
    "cell_means",
    "cell_means_into",
    "close_cell",
    "distance_between",
    "distance_travelled",
    "evaluate_on_grid",
    "not_a_knot_slopes",
    "slopes_backward",
    "slopes_forward",
]


@njit(cache=True, nogil=True)
def cell_means_into(d, y, kept, step, cells, state, where, value, found):  # pragma: no cover
    """The samples at distances ``d`` (increasing) where ``kept`` (a moving car's) put in
    the grid's cells (the nearest point ``step * k``, ``k`` clipped to ``[0, cells)``):
    each completed cell's mean distance and mean value written to ``where[found]`` and
    ``value[found]`` onwards, in order; the number written so far returned. A block of
    samples at a time: ``state`` (the open cell, its sums and count; ``[-1, 0, 0, 0]``
    to begin) carries a cell over the blocks' edges, and :func:`close_cell` writes the
    last. ``np.bincount`` of the kept samples' cells with each as weights, divided by the
    counts (its sums in the same order, so the same numbers), without grid-length
    arrays."""
    last, total_d, total_y, count = state[0], state[1], state[2], state[3]
    for i in range(d.size):
        if not kept[i]:
            continue
        cell = min(max(np.rint(d[i] / step), 0.0), cells - 1.0)
        if cell != last:
            if count > 0:
                where[found] = total_d / count
                value[found] = total_y / count
                found += 1
            last = cell
            total_d, total_y, count = 0.0, 0.0, 0.0
        total_d += d[i]
        total_y += y[i]
        count += 1.0
    state[0], state[1], state[2], state[3] = last, total_d, total_y, count
    return found


@njit(cache=True, nogil=True)
def close_cell(state, where, value, found):  # pragma: no cover - compiled
    """The open cell of :func:`cell_means_into`'s ``state`` written; the count returned."""
    if state[3] > 0:
        where[found] = state[1] / state[3]
        value[found] = state[2] / state[3]
        found += 1
    return found


def cell_means(d, y, step, cells, kept):
    """:func:`cell_means_into` of a whole series: ``(where, value)`` of the occupied
    cells.

    Parameters
    ----------
    d, y : ndarray
        The samples' distances (m, increasing) and values.
    step : float
        The grid's spacing (m).
    cells : int
        The grid's points.
    kept : ndarray of bool
        The samples that count (a moving car's).
    """
    where, value = np.empty(d.size), np.empty(d.size)
    state = np.array([-1.0, 0.0, 0.0, 0.0])
    found = cell_means_into(d, y, kept, step, float(cells), state, where, value, 0)
    found = close_cell(state, where, value, found)
    return where[:found].copy(), value[:found].copy()


@njit(cache=True, nogil=True)
def distance_between(v, fs, out, first, last):  # pragma: no cover - compiled
    """``out[first:last]`` of the trapezoidal integral of the speeds ``v`` (m/s) from 0
    (m), ``out[first - 1]`` already there: the same numbers as ``np.cumsum(0.5 * (v[1:]
    + v[:-1]) / fs)`` (numpy's running sum is sequential) a block at a time, without its
    two temporaries."""
    if first == 0 and last > 0:
        out[0] = 0.0
        first = 1
    if first >= last:
        return
    total = out[first - 1]
    for i in range(first, last):
        total += 0.5 * (v[i] + v[i - 1]) / fs
        out[i] = total


def distance_travelled(v, fs, out):
    """:func:`distance_between` over the whole of ``v`` into ``out``.

    Parameters
    ----------
    v : ndarray
        The speed (m/s) at each sample.
    fs : float
        Sample rate (Hz).
    out : ndarray
        Where the distances (m) go, as long as ``v``.
    """
    distance_between(v, float(fs), out, 0, v.size)
