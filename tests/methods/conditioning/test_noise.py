"""A channel's noise level: given or from its spectral floor, from the channel or from
what a stream summed of it."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import signal

from equiroad.errors import InputError, InputWarning
from equiroad.methods.conditioning.noise import estimate_noise_rms, noise_levels, noise_segment


def _channel(fs=1000.0, seconds=60.0, noise=0.02, seed=0):
    rng = np.random.default_rng(seed)
    sos = signal.butter(4, 40.0, fs=fs, output="sos")
    road = signal.sosfilt(sos, rng.standard_normal(int(fs * seconds)))
    return road + noise * rng.standard_normal(road.size)


def test_white_noise_is_read_from_the_floor():
    """Against an independent oracle: the white noise added, read back at 0.3-0.45 fs."""
    x = _channel(noise=0.02)
    assert estimate_noise_rms(x, 1000.0) == pytest.approx(0.02, rel=0.05)
    assert estimate_noise_rms(_channel(noise=0.002), 1000.0) == pytest.approx(0.002, rel=0.05)


@pytest.mark.parametrize("noise", [None, 0.02, "3%", [0.5], {"accel_unsprung": "0.1%"}])
def test_levels_from_a_streams_sums_are_the_channels_own(noise):
    """The spectrum and RMS a stream summed stand for the channel: the same levels, the
    same flag, the same warning, without reading the channel."""
    fs = 1000.0
    x = _channel()
    names = ("accel_unsprung",)
    spectrum = signal.welch(x, fs, window="hann", nperseg=noise_segment(x.size))
    rms = float(np.sqrt(np.mean(x**2)))
    with warnings.catch_warnings(record=True) as own:
        warnings.simplefilter("always")
        expected = noise_levels(noise, names, [x], fs)
    with warnings.catch_warnings(record=True) as summed:
        warnings.simplefilter("always")
        got = noise_levels(noise, names, [None], fs, spectra=[spectrum], rms=[rms])
    assert got[1] == expected[1] == (noise is None)
    assert got[0] == pytest.approx(expected[0], rel=1e-9)
    assert [str(w.message) for w in summed] == [str(w.message) for w in own]
    assert all(w.category is InputWarning for w in own)
    if noise == [0.5]:  # 25x the floor: said
        assert len(own) == 1 and "cannot be the noise" in str(own[0].message)


def test_a_share_of_a_silent_channel_and_a_bad_level_are_refused():
    x = _channel()
    with pytest.raises(InputError, match="percentage"):
        noise_levels("lots", ("accel_unsprung",), [x], 1000.0)
    with pytest.raises(InputError, match="non-negative"):
        noise_levels(-1.0, ("accel_unsprung",), [None], 1000.0, rms=[1.0])
