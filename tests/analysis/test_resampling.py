"""Irregular time stamps onto a uniform grid, against the signal's own formula."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.analysis.resampling import uniform_from_irregular
from equiroad.errors import InputError


def _jittered(seconds=60.0, seed=1):
    """About 105 Hz logged as steps of 9 and 10 ms (a logger's millisecond clock)."""
    rng = np.random.default_rng(seed)
    steps = np.where(rng.random(int(seconds / 0.0095)) < 0.5, 0.009, 0.010)
    return np.concatenate([[0.0], np.cumsum(steps)])


def test_a_jittered_sine_is_the_sine_on_the_grid():
    """3 Hz at 105 Hz with 1 ms of jitter, onto 100 Hz: within 2e-4 of its amplitude
    (the cubic's error at 35 samples a period), away from the ends."""
    t = _jittered()
    done = uniform_from_irregular(t, {"x": np.sin(2 * np.pi * 3.0 * t)}, 100.0)
    start, out = done.start_s, done.columns
    assert done.clock_rate_hz is None  # 9 and 10 ms at random: no clock's rounding
    grid = start + np.arange(out["x"].size) / 100.0
    assert start == 0.0 and grid[-1] <= t[-1]
    inner = (grid > 1.0) & (grid < grid[-1] - 1.0)
    np.testing.assert_allclose(out["x"][inner], np.sin(2 * np.pi * 3.0 * grid[inner]), atol=2e-4)


def test_content_above_the_new_nyquist_does_not_fold_into_the_band():
    """30 Hz sampled at about 105 Hz, onto 50 Hz (Nyquist 25 Hz): a spline read at
    50 Hz alone would fold it to 20 Hz at full amplitude; through the finer grid and the
    polyphase filter, measured 0.47 % (the spline's own error at 3.5 samples a period;
    45 Hz, 2.3 samples a period, 3.1 %). 3 Hz passes within 0.11 %."""
    t = _jittered()
    out = uniform_from_irregular(t, {"x": np.sin(2 * np.pi * 30.0 * t)}, 50.0).columns
    x = out["x"][100:-100]
    assert np.sqrt(np.mean(x**2)) < 0.01 * np.sqrt(0.5)
    out = uniform_from_irregular(t, {"x": np.sin(2 * np.pi * 3.0 * t)}, 50.0).columns
    grid = np.arange(out["x"].size) / 50.0
    np.testing.assert_allclose(out["x"][100:-100], np.sin(2 * np.pi * 3.0 * grid[100:-100]),
                               atol=1.5e-3)  # fmt: skip


def test_a_clocks_rounding_is_read_as_the_uniform_samples_it_stamped():
    """Uniform samples at 104.7 Hz stamped to the millisecond: taken at their stamps a
    20 Hz tone is off by up to 2 pi 20 x 0.5 ms = 6 %; on the clock's line within 1 %
    (the cubic's own error at 5.2 samples a period, 0.73 % measured)."""
    index = np.arange(6000)
    true_t = 0.25 + index / 104.7
    stamped = np.round(true_t, 3)
    x = np.sin(2 * np.pi * 20.0 * true_t)
    done = uniform_from_irregular(stamped, {"x": x}, 100.0)
    assert done.clock_rate_hz == pytest.approx(104.7, rel=1e-5) and done.jitter_s <= 5.1e-4
    grid = done.start_s + np.arange(done.columns["x"].size) / 100.0
    np.testing.assert_allclose(done.columns["x"][100:-100],
                               np.sin(2 * np.pi * 20.0 * grid[100:-100]), atol=1e-2)  # fmt: skip
    from scipy.interpolate import CubicSpline

    at_stamps = CubicSpline(stamped, x)(grid[100:-100])
    assert np.max(np.abs(at_stamps - np.sin(2 * np.pi * 20.0 * grid[100:-100]))) > 0.04
    assert "within 0.5 ms of a uniform 104.7 Hz clock" in done.describe(100.0)


def test_a_gap_is_a_dropout_and_refused_with_its_time():
    t = _jittered()
    t[3000:] += 0.2
    with pytest.raises(InputError, match=r"a gap of 0.2\d* s from t = 28.\d+ s"):
        uniform_from_irregular(t, {"x": np.zeros(t.size)}, 100.0, "f.csv: column 'time'")


def test_a_jittered_csv_is_refused_naming_the_cure_and_read_with_it(tmp_path):
    from equiroad.io.csv import read_recording

    t = _jittered(30.0)
    path = tmp_path / "logger.csv"
    path.write_text("time,a\n" + "\n".join(f"{x:.3f},{np.cos(2 * np.pi * x):.6f}" for x in t))
    with pytest.raises(InputError, match=r"mean rate 105.\d+ Hz\): --resample HZ"):
        read_recording(path)
    from equiroad.errors import InputWarning

    with pytest.warns(InputWarning, match="irregular time stamps"):
        (channel,) = read_recording(path, resample_hz=100.0).channels
    assert channel.fs == 100.0
    np.testing.assert_allclose(channel.values[100:-100],
                               np.cos(2 * np.pi * channel.time[100:-100]), atol=1e-4)  # fmt: skip


def _scipys(t, x, fs):
    """The resampling written with scipy whole: the spline at the stamps (or on the
    clock's line) read on the finer grid, decimated by resample_poly (the oracle)."""
    from scipy import signal
    from scipy.interpolate import CubicSpline

    index = np.arange(t.size, dtype=float)
    slope, intercept = np.polyfit(index, t, 1)
    clock = np.max(np.abs(t - (intercept + slope * index))) <= 0.3 * slope
    knots = intercept + slope * index if clock else t
    factor = max(1, int(np.ceil((t.size - 1) / (knots[-1] - knots[0]) / fs - 0.1)))
    n = int(np.floor((knots[-1] - knots[0]) * fs * factor + 1e-9)) + 1
    grid = knots[0] + np.arange(n) / (fs * factor)
    on_grid = CubicSpline(knots, x)(grid)
    return knots[0], signal.resample_poly(on_grid, 1, factor) if factor > 1 else on_grid


@pytest.mark.parametrize("fs", [100.0, 50.0, 20.0])
@pytest.mark.parametrize("kind", ["irregular", "clock"])
def test_the_blockwise_resampling_is_scipys_spline_and_filter(fs, kind, monkeypatch):
    """A block of 1000 stamps at a time, onto working files: the numbers of scipy's
    CubicSpline and resample_poly over the whole record, within 1e-9 of a unit signal
    (the knots are taken from the grid's origin here, from t = 0 there: rounding)."""
    from equiroad import working_arrays

    monkeypatch.setattr(working_arrays, "BLOCK_ROWS", 1000)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 2000)
    rng = np.random.default_rng(5)
    if kind == "irregular":
        t = _jittered(60.0)
    else:
        t = np.round(0.25 + np.arange(6000) / 104.7, 3)
    x = np.sin(2 * np.pi * 3.0 * t) + 0.3 * rng.standard_normal(t.size)
    done = uniform_from_irregular(t, {"x": x}, fs)
    start, expected = _scipys(t, x, fs)
    assert (done.clock_rate_hz is not None) == (kind == "clock")
    assert done.start_s == pytest.approx(start, abs=1e-12)
    assert done.columns["x"].shape == expected.shape
    np.testing.assert_allclose(done.columns["x"], expected, rtol=0, atol=1e-9)


def test_a_wrong_spline_would_be_seen():
    """The oracle is no tautology: a linear interpolation between the stamps (what the
    cubic replaced) is 1e-3 off it on this record, a million times the tolerance."""
    t = _jittered(60.0)
    x = np.sin(2 * np.pi * 3.0 * t)
    start, expected = _scipys(t, x, 100.0)
    linear = np.interp(start + np.arange(expected.size) / 100.0, t, x)
    assert np.max(np.abs(linear - expected)) > 1e-3
