"""The figures' block-by-block passes against the whole-array numpy they replace, with
blocks small enough that every record spans several, and their memory on a mapped
hour-long series."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from numpy.testing import assert_allclose

from equiroad.report import long_series
from equiroad.report.long_series import Series, largest_abs_index, rms
from equiroad.report.style import envelope

finite = st.floats(-1e3, 1e3, allow_nan=False)


@pytest.fixture(autouse=True)
def _small_blocks(monkeypatch):
    monkeypatch.setattr(long_series, "BLOCK_SAMPLES", 97)


def _envelope_whole(t, x, bins):
    # the whole-array envelope (every bin reshaped at once), the oracle
    per = x.size // bins
    xs, ts = x[: per * bins].reshape(bins, per), t[: per * bins].reshape(bins, per)
    lo, hi = np.argmin(xs, axis=1), np.argmax(xs, axis=1)
    first, second, rows = np.minimum(lo, hi), np.maximum(lo, hi), np.arange(bins)
    return (np.column_stack([ts[rows, first], ts[rows, second]]).ravel(),
            np.column_stack([xs[rows, first], xs[rows, second]]).ravel())  # fmt: skip


@settings(max_examples=40, deadline=None)
@given(arrays(float, st.integers(1, 3000), elements=finite),
       arrays(float, 3000, elements=finite), st.integers(2, 300))  # fmt: skip
def test_the_envelope_of_a_difference_is_the_whole_arrays_one(x, y, bins):
    y = y[: x.size]
    t = np.arange(x.size) * 0.002
    tt, xx = envelope(t, Series(np.subtract, x, y), bins=bins)
    if x.size <= 2 * bins:
        assert np.array_equal(tt, t) and np.array_equal(xx, x - y)
        return
    want_t, want_x = _envelope_whole(t, x - y, bins)
    assert np.array_equal(tt, want_t) and np.array_equal(xx, want_x)


@settings(max_examples=40, deadline=None)
@given(arrays(float, st.integers(1, 2000), elements=finite), st.integers(0, 1999),
       st.lists(st.tuples(st.floats(0, 4), st.floats(0, 0.5)), max_size=4))  # fmt: skip
def test_the_largest_value_and_the_rms_outside_unmeasured_stretches(x, start, stretches):
    start = min(start, x.size - 1)
    t = np.arange(x.size) * 0.002
    unmeasured = [(a, a + w) for a, w in stretches]
    kept = np.ones(x.size, dtype=bool)
    for a, b in unmeasured:
        kept[(t >= a) & (t <= b)] = False
    want = start + int(np.argmax(np.abs(np.where(kept, x, 0.0)[start:])))
    assert largest_abs_index(x, start, t, unmeasured) == want
    if np.any(kept):
        assert_allclose(rms(x, t, unmeasured), np.sqrt(np.mean(x[kept] ** 2)), rtol=1e-12,
                        atol=1e-300)  # fmt: skip
    else:
        assert np.isnan(rms(x, t, unmeasured))


def test_the_mean_and_a_series_slice_are_numpys():
    x = np.random.default_rng(1).standard_normal(1001) + 3.0
    assert_allclose(long_series.mean(x), np.mean(x), rtol=1e-14)
    sq = Series(np.square, x)
    assert np.array_equal(sq[10:500:7], np.square(x)[10:500:7])
    assert long_series.size(sq) == 1001


def test_an_acceleration_figure_of_a_mapped_hour_holds_no_copy_of_it(tmp_path, monkeypatch):
    """The figure of a mapped hour at 1 kHz (29 MB a series) draws measured, simulated
    and their error: whole-array arithmetic held about 3 copies (90 MB) at once; the
    blocks hold 26 MB (the block and matplotlib's own). Measured as the traced
    allocations' peak (numpy's arrays are traced; the mapped series' pages are not)."""
    import tracemalloc

    from equiroad.methods.evidence.assessment import Assessment
    from equiroad.methods.result import Reconstruction
    from equiroad.report.figures import acceleration_figure
    from equiroad.workflows.streamed import mapped_time

    monkeypatch.setattr(long_series, "BLOCK_SAMPLES", 1 << 20)
    n, fs = 3_600_000, 1000.0
    rng = np.random.default_rng(2)
    stored = []
    for k in range(3):
        path = tmp_path / f"s{k}.f8"
        rng.standard_normal(n).tofile(path)
        stored.append(np.memmap(path, dtype=float, mode="r", shape=(n,)))
    measured, simulated, excitation = stored
    rec = Reconstruction(time=mapped_time(n, fs), excitation=excitation,
                         preliminary_excitation=excitation, accel_measured=measured,
                         accel_simulated=simulated, method="inverse")  # fmt: skip
    assessment = Assessment(rec, accel_resimulated=simulated, truth=None)
    acceleration_figure(assessment, tmp_path / "warm.png")  # matplotlib's first figure
    tracemalloc.start()
    acceleration_figure(assessment, tmp_path / "a.png", unmeasured=[(100.0, 101.0)])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert (tmp_path / "a.png").stat().st_size > 10_000
    assert peak < 40e6, f"{peak / 1e6:.0f} MB traced at the peak"
