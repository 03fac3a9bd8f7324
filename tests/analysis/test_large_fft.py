"""A frequency response applied by the four-step FFT out of core: the whole record's
``irfft(rfft(x) * response)`` to rounding."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy import fft

from equiroad import working_arrays
from equiroad.analysis import large_fft
from tests.road.test_profile_in_blocks import _mapped


def _response(f):
    return (1.0 + 2j * f) / (1.0 + 0.5j * f + (f / 10.0) ** 2)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(2, 20_000), seed=st.integers(0, 2**16), columns=st.integers(1, 300))
def test_the_four_step_filter_is_the_whole_records(n, seed, columns):
    """Any length (odd, even, prime: one row), any block of columns: to 1e-13 of the
    peak of a random walk (its spectrum's dynamic range the widest a road gives)."""
    old = large_fft._COLUMNS
    large_fft._COLUMNS = columns
    try:
        x = np.cumsum(np.random.default_rng(seed).standard_normal(n))
        whole = fft.irfft(fft.rfft(x) * _response(np.fft.rfftfreq(n, 1 / 200.0)), n)
        got = large_fft.apply_response_out_of_core(x, 200.0, _response)
    finally:
        large_fft._COLUMNS = old
    assert_allclose(got, whole, rtol=0, atol=1e-13 * max(np.max(np.abs(whole)), 1e-300))


def test_a_mapped_record_and_the_bins_left_alone(monkeypatch):
    """Working files from 1000 values: the record, the spectrum and the result mapped;
    ``passes_above_hz`` leaves the bins above it as they are (a high-pass's)."""
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    n = 3 * 5 * 2**10
    x = np.cumsum(np.random.default_rng(3).standard_normal(n))
    mapped = working_arrays.working_table(n, 1)[:, 0]
    mapped[:] = x
    f = np.fft.rfftfreq(n, 1 / 200.0)
    weight = np.where(f < 7.0, _response(f), 1.0)
    whole = fft.irfft(fft.rfft(x) * weight, n)
    got = large_fft.apply_response_out_of_core(mapped, 200.0, _response, passes_above_hz=7.0)
    assert _mapped(got)
    assert_allclose(got, whole, rtol=0, atol=1e-13 * np.max(np.abs(whole)))


@pytest.mark.parametrize(
    ("n", "rows"),
    [(1, 1), (12, 3), (10_000, 100), (1_000_000, 500), (10_828_125, 495), (15_015, 105)],
)
def test_few_rows_up_to_the_root(n, rows):
    assert large_fft.factor_pair(n) == (rows, n // rows)
