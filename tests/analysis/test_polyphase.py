"""Rational resampling a block at a time, against ``scipy.signal.resample_poly``."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from equiroad.analysis.polyphase import PolyphaseFilter, resample_rational


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 3000), up=st.integers(1, 40), down=st.integers(1, 40),
       block=st.integers(1, 700), seed=st.integers(0, 2**16))  # fmt: skip
def test_any_ratio_in_any_blocks_is_resample_polys_numbers(n, up, down, block, seed):
    """Lengths, ends and values: scipy's, within 1e-13 of the samples' scale."""
    x = np.random.default_rng(seed).standard_normal(n)
    expected = signal.resample_poly(x, up, down)
    got = resample_rational(x, up, down, block=block)
    assert got.shape == expected.shape
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-13)


def test_the_blocks_do_not_change_a_bit():
    """Each output is its own sum over the same taps in the same order."""
    x = np.random.default_rng(1).standard_normal(20_001)
    whole = resample_rational(x, 128, 125)
    assert np.array_equal(whole, resample_rational(x, 128, 125, block=777))


def test_a_tone_below_the_new_nyquist_passes_and_one_above_is_stopped():
    """1000 Hz to 400 Hz (2/5): 50 Hz passes within 1e-3, 300 Hz (above 200 Hz) is
    attenuated below 1e-3 of its amplitude away from the ends (the Kaiser filter's
    stop band). A filter that were left out would fold 300 Hz to 100 Hz at full size."""
    t = np.arange(20_000) / 1000.0
    low = resample_rational(np.sin(2 * np.pi * 50.0 * t), 2, 5)
    grid = np.arange(low.size) / 400.0
    np.testing.assert_allclose(low[200:-200], np.sin(2 * np.pi * 50.0 * grid[200:-200]),
                               atol=1e-3)  # fmt: skip
    high = resample_rational(np.sin(2 * np.pi * 300.0 * t), 2, 5)
    assert np.max(np.abs(high[200:-200])) < 1e-3


def test_the_same_rate_is_the_samples():
    x = np.random.default_rng(2).standard_normal(99)
    assert np.array_equal(resample_rational(x, 3, 3), x)
    assert PolyphaseFilter(6, 4).up == 3 and PolyphaseFilter(6, 4).down == 2


def test_a_long_record_is_resampled_onto_a_working_file(monkeypatch):
    from equiroad import working_arrays

    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    out = resample_rational(np.ones(5000), 1, 2, block=512)
    assert isinstance(out.base, np.memmap) or isinstance(out, np.memmap)
    np.testing.assert_allclose(out[50:-50], 1.0, atol=1e-3)


def test_an_empty_record_is_empty():
    assert resample_rational(np.zeros(0), 1, 2).size == signal.resample_poly(np.zeros(0), 1, 2).size
