"""A mid-drive estimate's low band applied over distance (:mod:`equiroad.methods.profile`)
on a long record: its two zero-phase filters window by window and its series on working
files, against the same profile made whole."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

import equiroad
import equiroad.methods.conditioning.windows as windows
import equiroad.methods.streaming as streaming
import equiroad.road.speed as speed


def test_the_band_over_distance_in_windows_is_the_whole_ones(monkeypatch):
    fs = 200.0
    t = np.arange(0.0, 600.0, 1 / fs)
    rng = np.random.default_rng(3)
    road = np.cumsum(rng.standard_normal(t.size)) * 2e-5 + 0.004 * np.sin(2 * np.pi * 1.1 * t)
    rec = equiroad.reconstruct(equiroad.simulate(road, fs).accel_unsprung, fs)
    assert rec.low_band is not None  # mid-drive: a band, and its part kept
    track = (t[::20], 12 + 6 * np.sin(2 * np.pi * t[::20] / 200))
    whole = equiroad.to_profile(rec, track, spacing_m=0.05)
    monkeypatch.setattr(streaming, "WINDOWED_FROM_SAMPLES", 5000)
    monkeypatch.setattr(windows, "WINDOWED_FROM_SAMPLES", 5000)
    monkeypatch.setattr(speed, "MAPPED_FROM_VALUES", 1000)
    got = equiroad.to_profile(rec, track, spacing_m=0.05)
    assert got.low_band_per_m == whole.low_band_per_m
    assert np.array_equal(got.distance, whole.distance)
    assert_allclose(got.elevation, whole.elevation, rtol=0,
                    atol=1e-9 * np.max(np.abs(whole.elevation)))  # fmt: skip
    assert got.problems == whole.problems
    # and the band is there: without it the profile keeps the time record's own cut
    monkeypatch.setattr(streaming, "WINDOWED_FROM_SAMPLES", 1 << 20)
    monkeypatch.setattr(windows, "WINDOWED_FROM_SAMPLES", 1 << 20)
    plain = speed.to_profile(rec.excitation, fs, track, 0.05)
    assert np.max(np.abs(plain.elevation - whole.elevation)) > 1e-6
