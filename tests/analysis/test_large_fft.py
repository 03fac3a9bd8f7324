"""A frequency response applied by the four-step FFT out of core: the whole record's
``irfft(rfft(x) * response)`` to rounding."""

from __future__ import annotations

import itertools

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


@settings(max_examples=40, deadline=None)
@given(n=st.integers(2, 20_000), seed=st.integers(0, 2**16), bins=st.integers(1, 3000))
def test_a_record_synthesised_from_its_spectrum_is_irffts(n, seed, bins):
    """A road drawn from a spectrum, its bins given a block at a time (real parts first,
    then the coefficients), any length and block: numpy's ``irfft`` of the same half
    spectrum to 1e-13 of its peak, the imaginary parts irfft drops dropped too."""
    rng = np.random.default_rng(seed)
    half = n // 2 + 1
    coefficients = rng.standard_normal(half) + 1j * rng.standard_normal(half)
    coefficients *= 1.0 / (1.0 + np.arange(half))  # a road's falling spectrum
    asked = []

    def real_parts(a, b):
        asked.append(("real", a, b))
        return coefficients[a:b].real

    def whole(a, b, real):
        asked.append(("complex", a, b))
        assert np.array_equal(real, coefficients[a:b].real)  # given back what it drew
        return coefficients[a:b]

    old = large_fft._BINS
    large_fft._BINS = bins
    try:
        got = large_fft.synthesise_out_of_core(real_parts, whole, n)
    finally:
        large_fft._BINS = old
    expected = np.fft.irfft(coefficients, n)
    assert_allclose(got, expected, rtol=0, atol=1e-13 * np.max(np.abs(expected)))
    # every bin asked for once in each pass, in order: as a random generator draws them
    for kind in ("real", "complex"):
        spans = [(a, b) for k, a, b in asked if k == kind]
        assert spans[0][0] == 0 and spans[-1][1] == half
        assert all(b == a2 for (_, b), (a2, _) in itertools.pairwise(spans))
    assert [k for k, *_ in asked] == sorted(k for k, *_ in asked)[::-1]  # real ones first


def test_a_synthesised_record_is_mapped_and_its_spectrum_matters(monkeypatch):
    """From 1000 values on working files; a wrong coefficient (one bin's sign) is seen."""
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    n = 3 * 5 * 2**10
    rng = np.random.default_rng(4)
    c = rng.standard_normal(n // 2 + 1) + 1j * rng.standard_normal(n // 2 + 1)
    got = large_fft.synthesise_out_of_core(lambda a, b: c[a:b].real, lambda a, b, r: c[a:b], n)
    assert _mapped(got)
    assert_allclose(got, np.fft.irfft(c, n), rtol=0, atol=1e-13 * np.max(np.abs(got)))
    wrong = c.copy()
    wrong[100] *= -1
    assert np.max(np.abs(got - np.fft.irfft(wrong, n))) > 1e-4 * np.max(np.abs(got))
