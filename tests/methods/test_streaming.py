"""Each block-by-block counterpart (:mod:`equiroad.methods.streaming`) against its
whole-record original, over blocks of awkward sizes (the record's ends inside a block,
blocks shorter than a filter margin)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.integration import double_integrate
from equiroad.analysis.metrics import band_filter
from equiroad.analysis.spectra import _segment, welch_psd
from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import remove_trend, zero_phase_highpass
from equiroad.methods.evidence.assessment import open_loop_accel
from equiroad.methods.streaming import (
    BandWindows,
    DoubleIntegral,
    HighpassWindows,
    OpenLoop,
    RunningStats,
    TrendFit,
    WelchSum,
)
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate_accel_unsprung

FS = 200.0


def _blocks(n, size):
    return [(s, min(n, s + size)) for s in range(0, n, size)]


def _road(n, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return (np.cumsum(rng.normal(size=n)) * 1e-4 + 0.01 * np.sin(2 * np.pi * 0.05 * t)
            + 0.002 * t)  # fmt: skip


@pytest.mark.parametrize("degree", [1, 3])
@pytest.mark.parametrize("size", [37, 1000, 5000])
def test_trend_fit_in_blocks_is_the_whole_records(degree, size):
    x = _road(4321) + 3.0
    fit = TrendFit(x.size, degree)
    for s, e in _blocks(x.size, size):
        fit.add(x[s:e], s)
    mean = float(np.mean(x))
    coefficients = fit.coefficients(less=mean)
    out = np.concatenate([fit.subtract(x[s:e] - mean, s, coefficients)
                          for s, e in _blocks(x.size, size)])  # fmt: skip
    assert_allclose(out, remove_trend(x - mean, FS, degree), rtol=0, atol=1e-12)


def test_double_integral_in_blocks_is_bit_for_bit_one_pass():
    a = np.random.default_rng(1).normal(size=(3001, 2))
    integral = DoubleIntegral(FS, 2)
    parts = [integral.step(a[s:e]) for s, e in _blocks(3001, 250)]
    z = np.concatenate([p[0] for p in parts])
    v = np.concatenate([p[1] for p in parts])
    for lane in range(2):
        z1, v1 = double_integrate(a[:, lane], FS)
        assert np.array_equal(z[:, lane], z1) and np.array_equal(v[:, lane], v1)


@pytest.mark.parametrize("moving", [True, False])
@pytest.mark.parametrize("size", [3, 100, 2500])
def test_open_loop_in_blocks_is_the_whole_records(moving, size):
    car = QuarterCar.paper()
    h = _road(5003)
    loop = OpenLoop(car, FS, moving)
    out = np.concatenate([loop.push(h[s:e]) for s, e in _blocks(h.size, size)] + [loop.finish()])
    expected = open_loop_accel(h, FS, car, moving=moving)
    assert out.shape == expected.shape
    assert_allclose(out, expected, rtol=0, atol=1e-9 * np.max(np.abs(expected)))


def test_open_loop_with_the_rate_given_is_simulate_with_it():
    car = QuarterCar.paper()
    h = _road(3000)
    rate = np.gradient(h, 1 / FS) * 1.1
    loop = OpenLoop(car, FS, moving=False, with_rate=True)
    out = np.concatenate([loop.push(h[s:e], rate[s:e]) for s, e in _blocks(h.size, 700)]
                         + [loop.finish()])  # fmt: skip
    expected = simulate_accel_unsprung(h, FS, car, excitation_rate=rate)
    assert_allclose(out, expected, rtol=0, atol=1e-9 * np.max(np.abs(expected)))


@pytest.mark.parametrize("cutoff", [0.2, 1.0])
@pytest.mark.parametrize("size", [1000, 7777])
def test_highpass_windows_are_the_whole_records_filter(cutoff, size):
    x = remove_trend(_road(40_000), FS, 3)
    windows = HighpassWindows(x.size, FS, cutoff)
    parts = []
    for s, e in _blocks(x.size, size):
        runs = windows.runs(s, e)
        window = np.concatenate([x[a:b][::-1] if rev else x[a:b] for a, b, rev in runs])
        parts.append(windows.apply(window, s, e))
    expected = zero_phase_highpass(x, FS, cutoff)
    assert_allclose(np.concatenate(parts), expected, rtol=0, atol=1e-12 * np.max(np.abs(x)))


def test_band_windows_are_the_whole_records_filter():
    x = _road(30_000)
    band = (0.5, 0.5 * FS)
    windows = BandWindows(x.size, FS, band)
    parts = []
    for s, e in _blocks(x.size, 4000):
        a, b = windows.span(s, e)
        parts.append(windows.apply(x[a:b], s, e))
    expected = band_filter(x, FS, band)
    assert_allclose(np.concatenate(parts), expected, rtol=0, atol=1e-10 * np.max(np.abs(expected)))


@pytest.mark.parametrize("size", [100, 3333, 50_000])
def test_welch_sum_is_welch_psd(size):
    x = np.random.default_rng(2).normal(size=60_000)
    nper = _segment(x.size, FS, 8.0)
    acc = WelchSum(nper, FS)
    for s, e in _blocks(x.size, size):
        acc.add(x[s:e])
    f, pxx = acc.result()
    f1, p1 = welch_psd(x, FS, segment_s=8.0)
    assert_allclose(f, f1)
    assert_allclose(pxx, p1, rtol=1e-10)


def test_running_stats_of_a_record_with_a_large_mean():
    x = 1e6 + np.random.default_rng(3).normal(size=10_001)
    stats = RunningStats()
    for s, e in _blocks(x.size, 999):
        stats.add(x[s:e])
    assert_allclose(stats.std, np.std(x), rtol=1e-9)
    assert_allclose(stats.rms, np.sqrt(np.mean(x**2)), rtol=1e-12)
    assert stats.ptp == np.ptp(x) and stats.peak == np.max(np.abs(x)) and stats.finite
    stats.add(np.array([np.nan]))
    assert not stats.finite


def test_the_causal_inverse_in_blocks_is_bit_for_bit_one_pass():
    from equiroad.methods.inverse.causal import CausalInverse, causal_inverse

    a = equiroad.simulate(_road(4000), FS).accel_unsprung
    whole = causal_inverse(a, FS)
    stepper = CausalInverse(None, FS, a.size)
    parts = [stepper.step(a[s:e], a[e : e + 2]) for s, e in _blocks(a.size, 333)]
    out = np.concatenate(parts, axis=1)
    assert np.array_equal(out[1], whole.excitation)
    assert np.array_equal(out[0], whole.preliminary_excitation)


@pytest.mark.parametrize("windowed_from", [1000, 10**9])
def test_the_highpass_by_windows_is_the_whole_records_filter(monkeypatch, windowed_from):
    """Read by ranges, window by window (from a small size: many windows, each on a
    working file) or whole: the whole record's filter."""
    from equiroad import working_arrays
    from equiroad.methods.conditioning import windows
    from equiroad.methods.conditioning.windows import highpass_by_windows

    monkeypatch.setattr(windows, "WINDOWED_FROM_SAMPLES", windowed_from)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    x = remove_trend(_road(40_000), FS, 3)
    reads = []

    def read(a, b):
        reads.append(b - a)
        return x[a:b]

    got = highpass_by_windows(read, x.size, FS, 0.5)
    expected = zero_phase_highpass(x, FS, 0.5)
    assert_allclose(got, expected, rtol=0, atol=1e-12 * np.max(np.abs(x)))
    if windowed_from < x.size:
        assert max(reads) < x.size  # never the whole record at once
        assert isinstance(got.base, np.memmap) or isinstance(got.base.base, np.memmap)
    else:
        assert reads == [x.size]


@pytest.mark.parametrize("cutoff", [0.2, 1.0])
@pytest.mark.parametrize("size", [1000, 7777])
def test_odd_highpass_windows_are_apply_responses_filter(cutoff, size):
    """The odd reflection (kalman's highpass_hz: apply_response's default padding) a
    window at a time, against the whole record's."""
    from equiroad.methods.conditioning.regularisation import apply_response, highpass_weight

    x = _road(40_000)
    windows = HighpassWindows(x.size, FS, cutoff, reflection="odd")
    parts = [windows.apply(windows.window(lambda a, b: x[a:b], s, e), s, e)
             for s, e in _blocks(x.size, size)]  # fmt: skip
    expected = apply_response(x, FS, lambda f: highpass_weight(f, cutoff), 4.0 / cutoff)
    assert_allclose(np.concatenate(parts), expected, rtol=0, atol=1e-12 * np.max(np.abs(x)))
    even = HighpassWindows(x.size, FS, cutoff)  # and the reflection matters at the ends
    first = even.apply(even.window(lambda a, b: x[a:b], 0, size), 0, size)
    assert np.max(np.abs(first - expected[:size])) > 1e-6 * np.max(np.abs(x))


@pytest.mark.parametrize("cutoff", [5.0, 17.0])
@pytest.mark.parametrize("size", [1000, 7777])
def test_lowpass_windows_are_the_inverses_zero_phase_lowpass(cutoff, size):
    """The inverse's zero-phase lowpass_hz a window at a time, against the whole record's
    (17 Hz of 200 Hz: a weight of 9e-7 left at the Nyquist frequency, just inside the
    limit); a window cut without its margin differs, so the margin is what makes it
    exact."""
    from equiroad.methods.inverse.causal import lowpass
    from equiroad.methods.streaming import LowpassWindows

    x = _road(40_000) + 0.01 * np.random.default_rng(3).normal(size=40_000)
    windows = LowpassWindows(x.size, FS, cutoff)
    parts = [windows.apply(windows.window(lambda a, b: x[a:b], s, e), s, e)
             for s, e in _blocks(x.size, size)]  # fmt: skip
    expected = lowpass(x, FS, cutoff)
    assert_allclose(np.concatenate(parts), expected, rtol=0, atol=1e-12 * np.max(np.abs(x)))
    windows.margin = 2  # no margin to speak of: the window's own ends show
    cut = windows.apply(windows.window(lambda a, b: x[a:b], size, 2 * size), size, 2 * size)
    assert np.max(np.abs(cut - expected[size : 2 * size])) > 1e-4 * np.max(np.abs(x))


def test_a_lowpass_close_to_the_nyquist_frequency_is_not_windowed():
    """Above the limit the folded weight's kink reaches further than a margin can (40 Hz
    of 200 Hz: 2.2e-9 of the record off with 2000 samples' margin, 5.4e-10 with 8000,
    measured): refused, so the record is filtered out of core (the stream's
    ``_lowpassed_out_of_core``)."""
    from equiroad.methods.streaming import LowpassWindows

    with pytest.raises(InputError, match=r"lowpass_hz.*Nyquist"):
        LowpassWindows(40_000, FS, 40.0)


@pytest.mark.parametrize(("order", "kind"), [(2, "highpass"), (4, "lowpass"), (3, "bandpass")])
@pytest.mark.parametrize("block", [10, 997, 50_000])
def test_sosfiltfilt_in_blocks_is_scipys(order, kind, block):
    """The forward pass and the backward pass over blocks give scipy's sosfiltfilt of
    the whole series, exactly (the same recurrence in the same order)."""
    from scipy import signal

    from equiroad.methods.streaming import sosfiltfilt_into

    x = _road(20_000) + 0.3
    cut = (2.0, 30.0) if kind == "bandpass" else 0.5
    sos = signal.butter(order, cut, btype=kind, fs=FS, output="sos")
    out = np.empty(x.size)
    sosfiltfilt_into(sos, lambda a, b: x[a:b], x.size, out, block)
    assert np.array_equal(out, signal.sosfiltfilt(sos, x))


def test_sosfiltfilt_in_blocks_refuses_a_series_within_its_padding():
    from scipy import signal

    from equiroad.methods.streaming import sosfiltfilt_into

    sos = signal.butter(2, 0.5, btype="highpass", fs=FS, output="sos")
    with pytest.raises(InputError, match="at least 10"):
        sosfiltfilt_into(sos, lambda a, b: np.ones(9)[a:b], 9, np.empty(9), 4)


@pytest.mark.parametrize("contact_length_m", [0.15, 0.3])
def test_a_long_profiles_deenvelope_by_windows_is_the_whole_ones(monkeypatch, contact_length_m):
    """The moving average inverted window by window, each reading the mirrored record
    2000 contact lengths beyond its ends: the whole profile's FFT to 1e-9 of its peak
    (measured 1.2e-10 and 1.3e-10). With a twentieth of that margin it is off by more
    than 1e-7: the margin is what makes it right."""
    import equiroad.methods.streaming as streaming
    from equiroad.road.envelope import deenvelope_moving_average

    monkeypatch.setattr(streaming, "WINDOWED_FROM_SAMPLES", 1 << 15)
    rng = np.random.default_rng(7)
    z = np.cumsum(rng.normal(size=300_000)) * 2e-4  # a rough road's random walk, 15 km
    whole = deenvelope_moving_average(z, 0.05, contact_length_m)
    windowed = streaming.deenvelope_by_windows(z, 0.05, contact_length_m)
    scale = np.max(np.abs(whole))
    assert np.max(np.abs(windowed - whole)) < 1e-9 * scale
    monkeypatch.setattr(streaming, "DEENVELOPE_MARGIN_LENGTHS", 100.0)
    short = streaming.deenvelope_by_windows(z, 0.05, contact_length_m)
    assert np.max(np.abs(short - whole)) > 1e-7 * scale


@pytest.mark.parametrize("reflection", ["odd", "even"])
@pytest.mark.parametrize("n", [400, 5000, 60_001])
def test_a_response_applied_in_blocks_is_apply_response(reflection, n):
    """The padded record written a block at a time and transformed out of core: the
    whole record's filter to 1e-13 of its peak, either reflection, a padding of 8 s
    (800 samples: longer than the shortest record, which is then filtered whole)."""
    from equiroad.methods.conditioning.regularisation import (
        apply_response,
        apply_response_in_blocks,
    )

    def response(f):
        return (1.0 + 2j * f) / (1.0 + 0.5j * f + (f / 10.0) ** 2)

    x = np.cumsum(np.random.default_rng(n).standard_normal(n)) + 5.0
    whole = apply_response(x, 100.0, response, 8.0, reflection)
    got = apply_response_in_blocks(lambda a, b: x[a:b], n, 100.0, response, 8.0, reflection)
    assert_allclose(got, whole, rtol=0, atol=1e-13 * np.max(np.abs(whole)))
