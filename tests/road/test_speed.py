"""Speed and distance: a time excitation mapped onto distance, against profiles known in
closed form, with standstills, anti-aliasing and every bad speed channel named."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.errors import InputError
from equiroad.road.speed import distance_travelled, speed_at_samples, to_profile

FS = 1000.0


def _profile(x):
    return 0.01 * np.sin(2 * np.pi * 0.1 * x) + 0.002 * np.sin(2 * np.pi * 1.3 * x)


def _drive(knots_s, knots_m_s, seconds):
    """A piecewise-linear speed history; the excitation of _profile along it."""
    t = np.arange(round(seconds * FS)) / FS
    v = np.interp(t, knots_s, knots_m_s)
    return t, v, _profile(distance_travelled(v, FS))


def test_distance_is_the_integral_of_speed():
    """A linear ramp 0 -> 20 m/s over 10 s: 100 m (trapezoids are exact on it)."""
    v = np.linspace(0.0, 20.0, 10001)
    np.testing.assert_allclose(distance_travelled(v, FS)[-1], 100.0, rtol=1e-12)


@pytest.mark.parametrize(("speed", "spacing", "aliased"), [(20.0, 0.05, True), (20.0, 0.01, False)])
def test_a_constant_speed_gives_the_profile(speed, spacing, aliased):
    """Measured: 2e-7 of the profile's RMS (spacing 0.05 and 0.01 m), 5 m from the ends."""
    t = np.arange(30000) / FS
    road = to_profile(_profile(speed * t), FS, speed, spacing)
    assert road.anti_aliased is aliased
    np.testing.assert_allclose(np.diff(road.distance), spacing, rtol=1e-9)
    assert road.distance[-1] <= speed * t[-1] + 1e-9
    inner = (road.distance > 5.0) & (road.distance < road.distance[-1] - 5.0)
    error = road.elevation[inner] - _profile(road.distance[inner])
    assert np.sqrt(np.mean(error**2)) < 1e-5 * np.std(_profile(road.distance))


def test_a_stop_contributes_no_profile_and_the_profile_resumes_at_its_distance():
    """20 m/s, braking to a stop at 20 s, 4 s standing, 15 m/s from 28 s: the stop is
    reported at the distance the speed integrates to (350 m: 300 m at 20 m/s, 50 m of
    braking), and after it the profile is the true one again (measured: within 0.9 µm
    of a 12 mm profile, 3 m from the stop)."""
    t, v, h = _drive([0, 15, 20, 24, 28, 40], [20, 20, 0, 0, 15, 15], 40.0)
    # the tyre stands on one spot: what it feels there is no profile (noise, a drift)
    h = h + np.where(v < 1.0, 0.005 * np.sin(2 * np.pi * 3.0 * t), 0.0)
    road = to_profile(h, FS, (t[::100], v[::100]))
    (stop,) = road.standstills
    assert stop.start_s == pytest.approx(19.75, abs=0.01)
    assert stop.end_s == pytest.approx(24.267, abs=0.01)
    assert stop.start_m == pytest.approx(350.0 - 0.5 * 1.0 * 0.25, abs=0.05)
    away = np.abs(road.distance - 350.0) > 3.0
    away &= (road.distance > 5.0) & (road.distance < road.distance[-1] - 5.0)
    error = road.elevation[away] - _profile(road.distance[away])
    assert np.max(np.abs(error)) < 5e-6
    assert np.all(np.isfinite(road.elevation))
    assert road.summary()["standstills"][0]["start_m"] == stop.start_m


def test_wavelengths_below_the_spacing_are_filtered_not_folded():
    """15 cycles/m on a 0.05 m grid (Nyquist 10 cycles/m) would alias to 5 cycles/m: it
    is gone, and 1 cycle/m passes (measured: within 0.9 µm of it, where the 15 cycles/m
    were 1 mm; 10 m from the ends). A linear interpolant onto the fine grid left 43 µm."""
    t = np.arange(20000) / FS
    x = 20.0 * t
    fine = 0.001 * np.sin(2 * np.pi * 15.0 * x)
    kept = 0.01 * np.sin(2 * np.pi * 1.0 * x)
    road = to_profile(fine + kept, FS, 20.0, 0.05)
    inner = (road.distance > 10) & (road.distance < road.distance[-1] - 10)
    residue = road.elevation[inner] - 0.01 * np.sin(2 * np.pi * road.distance[inner])
    assert np.max(np.abs(residue)) < 5e-6


def test_gps_noise_at_a_standstill_is_read_as_zero():
    """A documented repair, said: the profile's notes carry it (the CLI warns)."""
    t = np.arange(0, 10.01, 0.1)
    v = np.where(t < 5, -0.2, np.minimum(10.0, 0.2 + 2.0 * (t - 5)))
    np.testing.assert_array_equal(speed_at_samples((t, v), FS, 10001)[:4000], 0.0)
    road = to_profile(np.zeros(10001), FS, (t, v), speed_name="gps.csv: column 'v'")
    (note,) = road.notes
    assert note.startswith("gps.csv: column 'v': 50 samples between -0.3 and 0 m/s read as 0")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda t, v: (np.delete(t, range(40, 60)), np.delete(v, range(40, 60))),
         r"has a gap of 2\.1 s from t = 3\.9 s"),
        (lambda t, v: (t, np.where(t > 6.0, -2.0, v)),
         r"is negative \(-2 m/s\) at t = 6\.1 s: reversing"),
        (lambda t, v: (t, np.where(t > 6.0, v * 3.6, v)), r"jumps from 10 to 36 m/s at t = 6\.1 s"),
        (lambda t, v: (t[:50], v[:50]), r"covers 0-4\.9 s, the measurement 0-9\.999 s"),
        (lambda t, v: (t, np.where(t == 0.5, np.nan, v)), r"is not a number at t = 0\.5 s"),
        (lambda t, v: (t[::-1], v), r"time does not increase at t = 9\.9 s"),
    ],
)  # fmt: skip
def test_a_bad_speed_channel_is_named_with_its_time(change, message):
    t = np.round(np.arange(0, 10.01, 0.1), 10)
    v = np.full(t.size, 10.0)
    with pytest.raises(InputError, match=message):
        speed_at_samples(change(t, v), FS, 10000, "log.csv: channel 'v'")


def test_bad_constants_and_no_motion():
    with pytest.raises(InputError, match="speed: must be a positive speed"):
        to_profile(np.zeros(100), FS, 0.0)
    with pytest.raises(InputError, match="spacing: must be a positive length"):
        to_profile(np.zeros(100), FS, 10.0, spacing_m=-1.0)
    with pytest.raises(InputError, match="below 1 m/s all along"):
        to_profile(np.zeros(1000), FS, np.full(1000, 0.5))
