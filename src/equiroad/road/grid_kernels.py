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

__all__ = ["cell_means", "distance_travelled", "evaluate_on_grid", "not_a_knot_slopes"]


@njit(cache=True, nogil=True)
def cell_means(d, y, step, cells, kept):  # pragma: no cover - compiled
    """The samples at distances ``d`` (increasing) where ``kept`` (a moving car's) put in
    the grid's cells (the nearest point ``step * k``, ``k`` clipped to ``[0, cells)``):
    each occupied cell's mean distance and mean value, in order. ``np.bincount`` of the
    kept samples' cells with each as weights, divided by the counts (its sums in the same
    order, so the same numbers), without the grid-length arrays or the kept samples'
    copies: one pass counts the cells, one fills them."""
    n = d.size
    found = 0
    last = -1.0
    for i in range(n):
        if kept[i]:
            cell = min(max(np.rint(d[i] / step), 0.0), cells - 1.0)
            if cell != last:
                found += 1
                last = cell
    where = np.empty(found)
    value = np.empty(found)
    k = -1
    last = -1.0
    total_d, total_y, count = 0.0, 0.0, 0
    for i in range(n):
        if not kept[i]:
            continue
        cell = min(max(np.rint(d[i] / step), 0.0), cells - 1.0)
        if cell != last:
            if k >= 0:
                where[k] = total_d / count
                value[k] = total_y / count
            k += 1
            last = cell
            total_d, total_y, count = 0.0, 0.0, 0
        total_d += d[i]
        total_y += y[i]
        count += 1
    if k >= 0:
        where[k] = total_d / count
        value[k] = total_y / count
    return where, value


@njit(cache=True, nogil=True)
def distance_travelled(v, fs, out):  # pragma: no cover - compiled
    """The trapezoidal integral of the speeds ``v`` (m/s) from 0 into ``out`` (m): the
    same numbers as ``np.cumsum(0.5 * (v[1:] + v[:-1]) / fs)`` (numpy's running sum is
    sequential), without its two temporaries."""
    total = 0.0
    if out.size:
        out[0] = 0.0
    for i in range(1, v.size):
        total += 0.5 * (v[i] + v[i - 1]) / fs
        out[i] = total


@njit(cache=True, nogil=True)
def not_a_knot_slopes(x, y):  # pragma: no cover - compiled
    """The first derivatives at the knots of the not-a-knot cubic spline through
    ``(x, y)`` (at least 4 knots, ``x`` increasing)."""
    m = x.size
    upper = np.empty(m)  # the sweep's modified upper diagonal
    s = np.empty(m)  # the right-hand side, then the slopes
    dx0, dx1 = x[1] - x[0], x[2] - x[1]
    slope0, slope1 = (y[1] - y[0]) / dx0, (y[2] - y[1]) / dx1
    d = x[2] - x[0]
    # row 0 (not-a-knot): dx1 s0 + d s1 = ((dx0 + 2 d) dx1 slope0 + dx0^2 slope1) / d
    diag = dx1
    upper[0] = d / diag
    s[0] = ((dx0 + 2.0 * d) * dx1 * slope0 + dx0 * dx0 * slope1) / d / diag
    for i in range(1, m - 1):
        left, right = x[i] - x[i - 1], x[i + 1] - x[i]
        slope_left, slope_right = (y[i] - y[i - 1]) / left, (y[i + 1] - y[i]) / right
        # row i: right s[i-1] + 2 (left + right) s[i] + left s[i+1]
        lower = right
        denominator = 2.0 * (left + right) - lower * upper[i - 1]
        upper[i] = left / denominator
        rhs = 3.0 * (right * slope_left + left * slope_right)
        s[i] = (rhs - lower * s[i - 1]) / denominator
    # row m-1 (not-a-knot): (x[-1] - x[-3]) s[m-2] + dx[-2] s[m-1] = ...
    dxa, dxb = x[m - 2] - x[m - 3], x[m - 1] - x[m - 2]
    slope_a, slope_b = (y[m - 2] - y[m - 3]) / dxa, (y[m - 1] - y[m - 2]) / dxb
    d = x[m - 1] - x[m - 3]
    rhs = (dxb * dxb * slope_a + (2.0 * d + dxb) * dxa * slope_b) / d
    lower = d
    denominator = dxa - lower * upper[m - 2]
    s[m - 1] = (rhs - lower * s[m - 2]) / denominator
    for i in range(m - 2, -1, -1):
        s[i] -= upper[i] * s[i + 1]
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
