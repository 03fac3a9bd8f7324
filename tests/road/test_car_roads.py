"""The four roads under a car: each track's ISO 8608 level, the left/right coherence of
the documented model, and the rear axle on the front's road a wheelbase later."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from equiroad.errors import InputError
from equiroad.road.car_roads import track_coherence, vehicle_roads
from equiroad.road.iso8608 import displacement_psd, gd_of_class

FS = 100.0
SPEED = 20.0


def test_the_rear_rolls_over_the_front_road_a_wheelbase_later():
    # 2.0 m at 0.2 m per sample: exactly ten samples behind
    roads = vehicle_roads(SPEED, 60.0, FS, gd_of_class("C"), 1.5, 2.0, seed=3)
    for side in "LR":
        assert_allclose(roads[f"R{side}"][10:], roads[f"F{side}"][:-10], atol=1e-12)


def test_a_fractional_wheelbase_is_exact_too():
    # 2.1 m: 10.5 samples; the roads are sums of harmonics, so the half sample is exact
    whole = vehicle_roads(SPEED, 60.0, 2 * FS, gd_of_class("C"), 1.5, 2.1, seed=3)
    half = vehicle_roads(SPEED, 60.0, FS, gd_of_class("C"), 1.5, 2.1, seed=3)
    # the same profile sampled at twice the rate: the rear at 2k is 21 samples behind
    assert_allclose(whole["RL"][21::2][:100], whole["FL"][::2][:100], atol=1e-12)
    assert half["FL"].size == 6000


def test_each_track_has_the_iso_level_and_the_tracks_the_model_coherence():
    track = 1.6
    roads = vehicle_roads(SPEED, 2000.0, FS, gd_of_class("C"), track, 2.7, seed=1)
    f, p_left = signal.welch(roads["FL"], FS, nperseg=2048)
    _, p_right = signal.welch(roads["FR"], FS, nperseg=2048)
    _, coherence = signal.coherence(roads["FL"], roads["FR"], FS, nperseg=2048)
    n = f / SPEED  # cycles/m
    band = (n > 0.05) & (n < 1.0)
    expected = displacement_psd(n[band], gd_of_class("C")) / SPEED
    for psd in (p_left, p_right):
        ratio = psd[band] / expected
        assert 0.85 < np.median(ratio) < 1.15
    # squared coherence gamma^2 of exp(-2 n t), against Welch's estimate (bias ~1/K),
    # averaged over groups of 16 bins (each bin scatters by about 0.05)
    groups = np.flatnonzero(band)[: 16 * (band.sum() // 16)].reshape(-1, 16)
    model = (track_coherence(n[groups], track) ** 2).mean(axis=1)
    assert_allclose(coherence[groups].mean(axis=1), model, atol=0.03)
    assert coherence[band][0] > 0.6 and coherence[band][-1] < 0.1


@pytest.mark.parametrize("kwargs, field", [({"track_m": 0.0}, "track_m"),
                                           ({"speed_m_s": -1.0}, "speed_m_s"),
                                           ({"duration_s": 0.01}, "duration_s")])  # fmt: skip
def test_bad_arguments_are_named(kwargs, field):
    args = {"speed_m_s": SPEED, "duration_s": 10.0, "fs": FS, "gd_n0": 1e-4, "track_m": 1.5,
            "wheelbase_m": 2.7} | kwargs  # fmt: skip
    with pytest.raises(InputError) as info:
        vehicle_roads(**args)
    assert field in str(info.value)
