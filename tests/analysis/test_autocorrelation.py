"""A series' first lags' products summed a block at a time, and the correlation factor
a time-domain fit's standard errors take from them."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy import signal

from equiroad.analysis.autocorrelation import (
    LaggedProducts,
    correlation_factor,
    correlation_factor_of,
)


def _direct(r: np.ndarray, mean: float, lags: int) -> np.ndarray:
    c = r - mean
    return np.array([np.dot(c[: c.size - k], c[k:]) for k in range(min(lags, r.size))])


def _in_blocks(r: np.ndarray, lags: int, block: int) -> LaggedProducts:
    summed = LaggedProducts(lags)
    for start in range(0, r.size, block):
        summed.add(r[start : start + block])
    return summed


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 3000), lags=st.integers(1, 400), block=st.integers(1, 5000),
       seed=st.integers(0, 2**16), offset=st.floats(-3.0, 3.0))  # fmt: skip
def test_the_lag_sums_in_any_blocks_are_the_direct_sums(n, lags, block, seed, offset):
    """Blocks shorter and longer than the lags, a mean far from zero, and the record
    shorter than the lags: the pairs the series holds, centred on any mean."""
    r = np.random.default_rng(seed).standard_normal(n) + offset
    summed = _in_blocks(r, lags, block)
    for mean in (0.0, float(r.mean()), 1.7):
        direct = _direct(r, mean, lags)
        assert_allclose(summed.centred(mean), direct, rtol=0, atol=1e-9 * (1 + direct[0]))


def test_the_factor_of_a_first_order_residual_is_its_formula():
    """An AR(1) residual of pole a: rho_k = a^k, so the factor 1 + 2 sum a^k up to the
    first lag below 0.05 is (for a = 0.9, 28 lags) 1 + 2 a (1 - a^28) / (1 - a) = 17.0;
    the blocks' figure is the whole series' to rounding."""
    rng = np.random.default_rng(4)
    a = 0.9
    r = signal.lfilter([1.0], [1.0, -a], rng.standard_normal(400_000)) + 0.3
    whole = _direct(r, float(r.mean()), 2000)
    expected_rho = correlation_factor(whole / whole[0])
    got = correlation_factor_of([_in_blocks(r, 2000, 65_536)])
    assert got == expected_rho
    assert_allclose(got, 1 + 2 * a * (1 - a**28) / (1 - a), rtol=0.03)
    white = correlation_factor_of([_in_blocks(rng.standard_normal(100_000), 2000, 10_000)])
    assert white < 1.05


def test_two_series_share_their_mean_and_no_pairs():
    rng = np.random.default_rng(5)
    a, b = rng.standard_normal(5000) + 1.0, rng.standard_normal(7000) - 2.0
    mean = float(np.concatenate([a, b]).mean())
    summed = _direct(a, mean, 2000) + _direct(b, mean, 2000)
    expected = correlation_factor(summed / summed[0])
    got = correlation_factor_of([_in_blocks(a, 2000, 999), _in_blocks(b, 2000, 3001)])
    assert_allclose(got, expected, rtol=1e-12)
    assert got > 1.5  # the two means, one centre: the lags correlate
