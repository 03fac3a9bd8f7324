"""Compiled passes that put a drive's samples on the distance grid: each grid cell's
samples averaged (:func:`cell_means`), and the cubic spline through the averages,
``scipy.interpolate.CubicSpline(x, y)`` (not-a-knot ends) with its knots' slopes solved
in one tridiagonal sweep and the spline evaluated straight onto a uniform grid.

scipy's spline holds a banded matrix, its right-hand side and four coefficients per
interval, about 20 copies of a record-length series at once: a survey's peak. Here the
slopes and one work array are all (the coefficients are formed per interval as the grid
passes it). The arithmetic is scipy's (its ``_cubic.py``): the same system, the same
coefficients, Horner's evaluation; only the elimination differs (Thomas's sweep without
pivoting, where scipy calls LAPACK's banded solver), to rounding.
"""

from __future__ import annotations

import numpy as np
from numba import njit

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


@njit(cache=True, nogil=True)
def slopes_forward(x, y, upper, s, first, last):  # pragma: no cover - compiled
    """Rows ``[first, last)`` of the forward sweep of :func:`not_a_knot_slopes`' system
    (rows before ``first`` swept already): ``upper`` and ``s`` hold the sweep's modified
    upper diagonal and right-hand side; the last row leaves its slope in ``s``."""
    m = x.size
    for i in range(first, last):
        if i == 0:
            dx0, dx1 = x[1] - x[0], x[2] - x[1]
            slope0, slope1 = (y[1] - y[0]) / dx0, (y[2] - y[1]) / dx1
            d = x[2] - x[0]
            # row 0 (not-a-knot): dx1 s0 + d s1 = ((dx0 + 2 d) dx1 slope0 + dx0^2 slope1) / d
            diag = dx1
            upper[0] = d / diag
            s[0] = ((dx0 + 2.0 * d) * dx1 * slope0 + dx0 * dx0 * slope1) / d / diag
        elif i < m - 1:
            left, right = x[i] - x[i - 1], x[i + 1] - x[i]
            slope_left, slope_right = (y[i] - y[i - 1]) / left, (y[i + 1] - y[i]) / right
            # row i: right s[i-1] + 2 (left + right) s[i] + left s[i+1]
            lower = right
            denominator = 2.0 * (left + right) - lower * upper[i - 1]
            upper[i] = left / denominator
            rhs = 3.0 * (right * slope_left + left * slope_right)
            s[i] = (rhs - lower * s[i - 1]) / denominator
        else:
            # row m-1 (not-a-knot): (x[-1] - x[-3]) s[m-2] + dx[-2] s[m-1] = ...
            dxa, dxb = x[m - 2] - x[m - 3], x[m - 1] - x[m - 2]
            slope_a, slope_b = (y[m - 2] - y[m - 3]) / dxa, (y[m - 1] - y[m - 2]) / dxb
            d = x[m - 1] - x[m - 3]
            rhs = (dxb * dxb * slope_a + (2.0 * d + dxb) * dxa * slope_b) / d
            lower = d
            denominator = dxa - lower * upper[m - 2]
            s[m - 1] = (rhs - lower * s[m - 2]) / denominator


@njit(cache=True, nogil=True)
def slopes_backward(upper, s, first, last):  # pragma: no cover - compiled
    """Rows ``last - 1`` down to ``first`` of the back substitution (rows from ``last``
    done already; ``last`` at most the number of knots less one)."""
    for i in range(last - 1, first - 1, -1):
        s[i] -= upper[i] * s[i + 1]


def not_a_knot_slopes(x, y, upper=None, s=None, block=None, give_back=None):
    """The first derivatives at the knots of the not-a-knot cubic spline through
    ``(x, y)`` (at least 4 knots, ``x`` increasing).

    Parameters
    ----------
    x, y : ndarray
        The knots.
    upper, s : ndarray, optional
        Knot-length work arrays (mapped ones too), made when not given; the slopes end
        in ``s``.
    block : int, optional
        Rows of each sweep at a time (all at once by default): the same rows in the same
        order.
    give_back : callable, optional
        Called after each block (a mapped array's pages given back).
    """
    m = x.size
    upper = np.empty(m) if upper is None else upper
    s = np.empty(m) if s is None else s
    step = m if block is None else int(block)
    for first in range(0, m, step):
        slopes_forward(x, y, upper, s, first, min(m, first + step))
        if give_back is not None:
            give_back()
    for last in range(m - 1, 0, -step):
        slopes_backward(upper, s, max(0, last - step), last)
        if give_back is not None:
            give_back()
    return s


@njit(cache=True, nogil=True)
def evaluate_on_grid(x, y, s, step, start, out):  # pragma: no cover - compiled
    """The spline with knots ``(x, y)`` and slopes ``s`` at the grid points ``step * k``
    for ``k = start, start + 1, ...`` into ``out`` (one per point); outside the knots
    the end intervals' cubics go on (scipy's extrapolation)."""
    m = x.size
    first = step * start
    i = np.searchsorted(x, first, side="right") - 1
    i = min(max(i, 0), m - 2)
    for k in range(out.size):
        p = step * (start + k)
        while i < m - 2 and p >= x[i + 1]:
            i += 1
        h = x[i + 1] - x[i]
        slope = (y[i + 1] - y[i]) / h
        t = (s[i] + s[i + 1] - 2.0 * slope) / h
        c0 = t / h
        c1 = (slope - s[i]) / h - t
        dt = p - x[i]
        out[k] = ((c0 * dt + c1) * dt + s[i]) * dt + y[i]
