"""Compiled passes of the not-a-knot cubic spline: ``scipy.interpolate.CubicSpline(x, y)``
with its knots' slopes solved in one tridiagonal sweep (a block of rows at a time, onto
working arrays) and the spline evaluated straight onto a uniform grid (a block of points
at a time).

scipy's spline holds a banded matrix, its right-hand side and four coefficients per
interval, about 20 copies of a record-length series at once. Here the slopes and one
work array are all (the coefficients are formed per interval as the grid passes it).
The arithmetic is scipy's (its ``_cubic.py``): the same system, the same coefficients,
Horner's evaluation; only the elimination differs (Thomas's sweep without pivoting,
where scipy calls LAPACK's banded solver), to rounding. A survey's distance grid
(:mod:`equiroad.road.speed`) and a logger's irregular stamps
(:mod:`equiroad.analysis.resampling`) use it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["evaluate_on_grid", "not_a_knot_slopes", "slopes_backward", "slopes_forward"]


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
