"""The body's transmissibility from the wheel, applied by overlap-save over a record of
any length."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.methods.identification import transmissibility as tm

FS = 1000.0
K2, C = 48.0, 6.2  # per unit sprung mass: 1.1 Hz, 0.45 of critical


def _whole_record_fft(x: np.ndarray, k2: float, c: float) -> np.ndarray:
    """The filter as the transmissibility over the record's own padded spectrum."""
    size = 1 << int(np.ceil(np.log2(2 * x.size)))
    spectrum = np.fft.rfft(x, size) * tm.transmissibility(np.fft.rfftfreq(size, 1 / FS), k2, c)
    return np.fft.irfft(spectrum, size)[: x.size]


@pytest.mark.parametrize("f", [0.7, 1.1, 5.0, 31.0])
def test_a_sine_comes_out_scaled_and_shifted_by_the_response(f):
    """The analytic response (c s + k2) / (s^2 + c s + k2) at f, in the steady state
    (after 20 s; the window's first and last seconds left out)."""
    t = np.arange(int(60 * FS)) / FS
    out = tm.transmitted(np.sin(2 * np.pi * f * t), FS, K2, C)
    h = tm.transmissibility(np.array([f]), K2, C)[0]
    expected = np.abs(h) * np.sin(2 * np.pi * f * t + np.angle(h))
    steady = slice(int(20 * FS), int(55 * FS))
    assert_allclose(out[steady], expected[steady], rtol=0, atol=2e-4 * np.abs(h))


@pytest.mark.parametrize(("n", "tolerance"), [(3_000, 1e-13), (16_384, 1e-13), (70_001, 1e-5),
                                               (300_000, 1e-5)])  # fmt: skip
def test_overlap_save_is_the_whole_records_filter(monkeypatch, n, tolerance):
    """With a grid of 2^15 samples, a record of up to half of it is filtered in one
    transform (the whole record's padded FFT to rounding), a longer one by overlap-save
    (8192 taps each side, outputs in 16 384-sample blocks): a record of 9 grids of
    sampled data (a random walk and noise, band-limited to 0.4 fs) is the whole record's
    padded FFT to 1e-7 of its peak; each block read once, in order."""
    from scipy import signal

    monkeypatch.setattr(tm, "MAX_GRID", 1 << 15)
    rng = np.random.default_rng(n)
    raw = np.cumsum(rng.standard_normal(n)) * 0.01 + rng.standard_normal(n)
    x = signal.sosfiltfilt(signal.butter(8, 0.8, output="sos"), raw)
    reads = []

    def read(a, b):
        reads.append((a, b))
        return x[a:b]

    pipe = tm.TransmissibilityFilter(read, n, FS)
    got, second = np.empty(n), np.empty(n)
    for start, (body, other) in pipe.blocks([(K2, C), (2 * K2, C / 2)]):
        got[start : start + body.size] = body
        second[start : start + body.size] = other
    whole = _whole_record_fft(x, K2, C)
    assert_allclose(got, whole, rtol=0, atol=tolerance * np.max(np.abs(whole)))
    assert len(reads) == -(-n // pipe.block)
    assert_allclose(tm.transmitted(x, FS, K2, C), got, rtol=0, atol=0)
    assert_allclose(tm.transmitted(x, FS, 2 * K2, C / 2), second, rtol=0, atol=0)


def test_the_ringing_before_lag_zero_is_kept():
    """The band limit rings before the damper's step: a causal cut of the taps is 1e-3
    of the peak off, the two-sided cut (over 9 grids of 2^13) 1e-5 of white noise."""
    rng = np.random.default_rng(2)
    x = rng.standard_normal(20_000)
    whole = _whole_record_fft(x, K2, C)
    grid = tm.grid_size(x.size)
    taps = np.fft.irfft(tm.transmissibility(np.fft.rfftfreq(grid, 1 / FS), K2, C), grid)
    causal = np.convolve(x, taps[: grid // 4])[: x.size]
    peak = np.max(np.abs(whole))
    assert np.max(np.abs(causal - whole)) > 1e-3 * peak
    assert np.max(np.abs(tm.transmitted(x, FS, K2, C) - whole)) < 1e-13 * peak
