"""The profile over distance without its fine grid held whole: the in-place anti-alias
filter is scipy's sosfiltfilt bit for bit, and the grid's indices are searchsorted's."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

import equiroad.road.speed as speed


@settings(max_examples=40, deadline=None)
@given(n=st.integers(min_value=1, max_value=5000), block=st.integers(min_value=1, max_value=700),
       seed=st.integers(min_value=0, max_value=2**31))  # fmt: skip
def test_the_filter_in_place_is_sosfiltfilt(n, block, seed):
    sos = signal.butter(8, 0.8 / 4, output="sos")
    x = np.cumsum(np.random.default_rng(seed).standard_normal(n))
    was = speed._BLOCK
    speed._BLOCK = block
    try:
        if n <= 3 * (2 * sos.shape[0] + 1):  # too short for scipy's padding: its error
            return
        got = speed._sosfiltfilt_in_place(sos, x.copy())
    finally:
        speed._BLOCK = was
    assert np.array_equal(got, signal.sosfiltfilt(sos, x))


@settings(max_examples=200, deadline=None)
@given(
    fine=st.floats(min_value=1e-4, max_value=1.0),
    size=st.integers(min_value=1, max_value=5000),
    value=st.floats(min_value=-10.0, max_value=6000.0),
    side=st.sampled_from(["left", "right"]),
)
def test_a_grid_index_is_searchsorteds(fine, size, value, side):
    grid = fine * np.arange(size)
    k = int(np.clip(value // fine, 0, size - 1))  # a grid point itself too, both sides
    for v in (value, fine * k):
        assert speed._grid_index(fine, size, v, side) == int(np.searchsorted(grid, v, side))
