"""The compiled spline of the distance grid against scipy's CubicSpline (not-a-knot)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.interpolate import CubicSpline

from equiroad.road.grid_kernels import evaluate_on_grid, not_a_knot_slopes


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), m=st.integers(4, 400), spread=st.floats(0.0, 0.9),
       start=st.integers(-20, 50))  # fmt: skip
def test_slopes_and_grid_values_are_scipys(seed, m, spread, start):
    """Knots as a drive's cells give them (a uniform step, each moved by up to
    ``spread`` of it, some cells empty), a rough road's values; the grid from before
    the first knot to past the last (scipy extrapolates its end cubics: so do these)."""
    rng = np.random.default_rng(seed)
    step = 0.0125
    cells = np.sort(rng.choice(3 * m, size=m, replace=False)).astype(float)
    x = step * (cells + spread * (rng.random(m) - 0.5))
    y = np.cumsum(rng.standard_normal(m)) * 1e-3
    want = CubicSpline(x, y)
    s = not_a_knot_slopes(x, y)
    assert_allclose(s, want(x, 1), rtol=1e-9, atol=1e-9 * np.max(np.abs(want(x, 1))))
    count = int((x[-1] - x[0]) / step) + 60
    k0 = int(np.floor(x[0] / step)) + start
    out = np.empty(count)
    evaluate_on_grid(x, y, s, step, k0, out)
    points = step * np.arange(k0, k0 + count)
    assert_allclose(out, want(points), rtol=1e-9, atol=1e-9 * np.max(np.abs(y)) + 1e-15)


def test_a_wrong_end_condition_would_show():
    """The figure can fail: a natural spline (zero curvature at the ends) differs from
    not-a-knot by far more than the tolerance near the ends."""
    rng = np.random.default_rng(4)
    x = np.sort(rng.random(40)) * 10.0
    y = np.sin(x) + 0.1 * x**2
    natural = CubicSpline(x, y, bc_type="natural")
    s = not_a_knot_slopes(x, y)
    assert np.max(np.abs(s - natural(x, 1))) > 1e-3
    assert_allclose(s, CubicSpline(x, y)(x, 1), rtol=1e-10)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 3000), stand=st.floats(0.0, 0.5),
       low=st.floats(0.0, 0.03))  # fmt: skip
def test_the_cells_means_are_the_bincount_of_the_moving_samples_cells(seed, n, stand, low):
    """A drive's distances (standing still a share ``stand`` of the time, so that many
    samples share a cell; faster elsewhere, so that cells stay empty), the samples
    slower than ``low`` left out as to_profile leaves them: the same numbers as numpy's
    bincount of the kept samples' cells, exactly; and the distance is numpy's cumsum."""
    from equiroad.road.grid_kernels import cell_means
    from equiroad.road.speed import distance_travelled

    rng = np.random.default_rng(seed)
    step, fs = 0.0125, 1.0
    v = np.where(rng.random(n) < stand, 0.0, rng.random(n) * 0.05)
    d = distance_travelled(v, fs)
    want_distance = np.zeros(n)
    np.cumsum(0.5 * (v[1:] + v[:-1]) / fs, out=want_distance[1:])
    assert np.array_equal(d, want_distance)
    y = rng.standard_normal(n)
    moving = v >= low
    if np.count_nonzero(moving) == 0:
        return
    size = int(np.floor(d[-1] / step + 1e-9)) + 1
    cell = np.clip(np.rint(d[moving] / step).astype(np.int64), 0, size - 1)
    count = np.bincount(cell, minlength=size)
    dense = count > 0
    want_d = np.bincount(cell, weights=d[moving], minlength=size)[dense] / count[dense]
    want_y = np.bincount(cell, weights=y[moving], minlength=size)[dense] / count[dense]
    where, value = cell_means(d, y, step, size, moving)
    assert np.array_equal(where, want_d) and np.array_equal(value, want_y)
