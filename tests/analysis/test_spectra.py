import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy import signal

from equiroad.analysis.spectra import cross_spectra_in_blocks, transfer_h1, welch_psd
from equiroad.errors import InputError


def test_h1_recovers_a_known_filter():
    fs = 1000.0
    rng = np.random.default_rng(1)
    x = rng.standard_normal(200_000)
    b, a = signal.butter(2, 50.0, fs=fs)
    y = signal.lfilter(b, a, x) + 0.05 * rng.standard_normal(x.size)  # output noise
    f, h1, coh = transfer_h1(x, y, fs, segment_s=2.0)
    _, expected = signal.freqz(b, a, worN=f, fs=fs)
    band = f < 50
    assert_allclose(h1[band], expected[band], atol=0.02)
    assert np.all(coh[band] > 0.95)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), std=st.floats(0.01, 100))
def test_welch_integrates_to_variance(seed, std):
    # Parseval: the integral of the one-sided PSD is the variance
    fs = 200.0
    x = np.random.default_rng(seed).standard_normal(40_000) * std
    f, pxx = welch_psd(x, fs, segment_s=2.0)
    assert_allclose(np.trapezoid(pxx, f), np.var(x), rtol=0.05)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(0, 5000))
def test_long_records_in_blocks_equal_scipy_welch(seed, extra):
    """Above 64 segments the estimate is formed a block at a time: the same numbers."""
    fs = 200.0
    x = np.random.default_rng(seed).standard_normal(64 * 800 + 400 + extra)
    f, pxx = welch_psd(x, fs, segment_s=4.0)  # 800-sample segments
    f_ref, p_ref = signal.welch(x, fs=fs, window="hann", nperseg=800)
    assert_allclose(f, f_ref, rtol=0, atol=0)
    assert_allclose(pxx, p_ref, rtol=1e-10, atol=0)


def test_the_mimo_h1_is_the_filters_frequency_responses():
    """Two uncorrelated inputs through four known FIR filters into two outputs, with
    noise on the outputs: H1 against scipy.signal.freqz, and each output's multiple
    coherence against S / (S + N)."""
    from scipy import signal as sps

    from equiroad.analysis.spectra import transfer_h1_mimo

    fs, n = 100.0, 400_000
    rng = np.random.default_rng(0)
    x = rng.normal(size=(n, 2))
    taps = {(0, 0): [1.0, 0.5], (0, 1): [0.2, -0.3, 0.1], (1, 0): [0.0, 0.7], (1, 1): [0.4]}
    clean = np.zeros((n, 2))
    for (out, inp), b in taps.items():
        clean[:, out] += sps.lfilter(b, [1.0], x[:, inp])
    noise = 0.3 * rng.normal(size=(n, 2))
    f, h1, coherence = transfer_h1_mimo(x, clean + noise, fs, segment_s=2.56)
    for (out, inp), b in taps.items():
        _, expected = sps.freqz(b, worN=f, fs=fs)
        np.testing.assert_allclose(h1[:, out, inp], expected, atol=0.03)
    for out in range(2):
        signal_power = sum(np.abs(sps.freqz(taps[(out, i)], worN=f, fs=fs)[1]) ** 2
                           for i in range(2))  # fmt: skip
        expected = signal_power / (signal_power + 0.09)
        np.testing.assert_allclose(coherence[1:-1, out], expected[1:-1], atol=0.03)


@pytest.mark.parametrize("segment", [4000, 4001, 257, 50_003])
def test_welch_in_blocks_is_scipys(segment):
    from equiroad.analysis import spectra
    from equiroad.analysis.spectra import welch_in_blocks

    x = np.random.default_rng(0).standard_normal(50_003) + 3.0  # a mean each segment loses
    freq, psd = signal.welch(x, 1000.0, nperseg=segment)
    got_f, got = welch_in_blocks(x, 1000.0, segment, segments_per_block=5)
    assert_allclose(got_f, freq, rtol=0, atol=0)
    assert_allclose(got, psd, rtol=1e-12, atol=1e-30)
    # the compiled passes (a long record's path) give the same estimate
    spectra._COMPILED_FROM, was = 0, spectra._COMPILED_FROM
    try:
        compiled = welch_in_blocks(x, 1000.0, segment, segments_per_block=5)[1]
    finally:
        spectra._COMPILED_FROM = was
    assert_allclose(compiled, psd, rtol=1e-12, atol=1e-30)
    with pytest.raises(InputError, match="at most the record's 50003 samples"):
        welch_in_blocks(x, 1000.0, 50_004)


@settings(max_examples=30, deadline=None)
@given(n=st.integers(16, 40_000), segment=st.integers(16, 4000), seed=st.integers(0, 2**16),
       offset=st.floats(-5.0, 5.0))  # fmt: skip
def test_the_cross_spectra_in_blocks_are_scipys(n, segment, seed, offset):
    """Welch and csd of scipy to rounding, for short records (numpy) and long ones
    (compiled), segments odd and even, a mean far from zero."""
    segment = min(segment, n)
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n) + offset
    y = signal.lfilter([1.0, 0.5], [1.0, -0.6], x) + 0.1 * rng.standard_normal(n)
    f, pxx, pyy, pxy = cross_spectra_in_blocks(x, y, 200.0, segment, 7)
    for got, (_, expected) in zip(
        (pxx, pyy, pxy),
        (signal.welch(x, 200.0, nperseg=segment), signal.welch(y, 200.0, nperseg=segment),
         signal.csd(x, y, 200.0, nperseg=segment)), strict=True,
    ):  # fmt: skip
        assert_allclose(got, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected)))
    assert_allclose(f, signal.welch(x, 200.0, nperseg=segment)[0], rtol=1e-15)


def test_the_compiled_cross_spectra_are_scipys():
    x = np.random.default_rng(9).standard_normal(1_200_000)
    y = signal.lfilter([0.3], [1.0, -0.9], x)
    f, _, pyy, pxy = cross_spectra_in_blocks(x, y, 1000.0, 4000)
    assert f.size == 2001
    _, expected = signal.csd(x, y, 1000.0, nperseg=4000)
    assert_allclose(pxy, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected)))
    assert_allclose(pyy, signal.welch(y, 1000.0, nperseg=4000)[1], rtol=1e-10)


@pytest.mark.parametrize("n", [30_000, 1_200_000])
def test_the_mimo_h1_in_blocks_is_built_from_scipys_csd(n):
    """Each cross spectrum as scipy's csd gives it (short records in numpy, long ones
    compiled), solved per bin: H1 and the multiple coherence to 1e-12."""
    from equiroad.analysis.spectra import transfer_h1_mimo

    rng = np.random.default_rng(n)
    x = rng.standard_normal((n, 2))
    y = np.column_stack([signal.lfilter([1.0, 0.3], [1.0, -0.5], x[:, 0]) + x[:, 1],
                         x[:, 1] - 0.2 * x[:, 0] + 0.3 * rng.standard_normal(n)])  # fmt: skip
    f, h1, coherence = transfer_h1_mimo(x, y, 1000.0)

    def csd(a, b):
        return signal.csd(a, b, fs=1000.0, window="hann", nperseg=4000)[1]

    sxx = np.stack([np.stack([csd(x[:, j], x[:, i]) for j in range(2)], -1) for i in range(2)], 1)
    syx = np.stack([np.stack([csd(x[:, i], y[:, k]) for i in range(2)], -1) for k in range(2)], 1)
    syy = np.stack([csd(y[:, k], y[:, k]).real for k in range(2)], -1)
    expected = np.stack([np.linalg.solve(sxx[b].T, syx[b].T).T for b in range(f.size)])
    explained = np.einsum("bpi,bij,bpj->bp", expected, sxx, expected.conj()).real
    assert_allclose(h1, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected)))
    assert_allclose(coherence, explained / syy, rtol=0, atol=1e-12)
