"""Distance to time: a profile driven at a speed or a speed history, and the round trip
profile -> drive -> the car -> reconstruct -> profile."""

from __future__ import annotations

import numpy as np
import pytest

import equiroad
from equiroad.analysis.spectra import welch_psd
from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.road.drive import drive_profile
from equiroad.road.iso8608 import gd_of_class, road_profile
from equiroad.road.speed import to_profile

FS = 1000.0


def test_a_constant_speed_is_the_profile_at_x_equals_v_t():
    """Measured: within 1.2e-6 m of the 10 mm sine (the profile's linear interpolation)."""
    x = np.arange(0.0, 500.0, 0.05)
    drive = drive_profile(x, 0.01 * np.sin(2 * np.pi * 0.1 * x), FS, 20.0)
    assert drive.time[-1] == pytest.approx(499.95 / 20.0, abs=1 / FS)
    np.testing.assert_allclose(drive.excitation, 0.01 * np.sin(2 * np.pi * 2.0 * drive.time),
                               atol=2e-6)  # fmt: skip
    # h' is v times the segment's slope: the derivative of h within h'' dt / 2 over
    # half a segment (1.58 m/s^2 x 1.25 ms = 2e-3 m/s)
    np.testing.assert_allclose(drive.excitation_rate,
                               0.01 * 2 * np.pi * 2.0 * np.cos(2 * np.pi * 2.0 * drive.time),
                               atol=2.5e-3)  # fmt: skip


def test_a_stop_holds_the_excitation_and_the_envelope_is_one_contact_length_at_any_speed():
    x = np.arange(0.0, 400.0, 0.01)
    z = 0.003 * np.sin(2 * np.pi * 2.0 * x)
    t = np.arange(0.0, 40.0, 0.1)
    v = np.interp(t, [0, 10, 15, 20, 25, 40], [20, 20, 0, 0, 5, 5])
    drive = drive_profile(x, z, FS, (t, v), envelope_m=0.25)
    stopped = (drive.time > 15.5) & (drive.time < 19.5)
    assert np.ptp(drive.excitation[stopped]) == 0 and np.all(drive.excitation_rate[stopped] == 0)
    # a moving average over 0.25 m of 2 cycles/m: sinc(0.5) = 0.637 at 20 m/s and at 5 m/s
    gain = np.sinc(2.0 * 0.25)
    for lo, hi in ((2.0, 9.0), (27.0, 39.0)):
        part = (drive.time > lo) & (drive.time < hi)
        assert np.max(np.abs(drive.excitation[part])) == pytest.approx(0.003 * gain, rel=2e-3)


def test_bad_profiles_and_speeds():
    x = np.arange(10.0)
    with pytest.raises(InputError, match="profile: distance does not increase at point 5"):
        drive_profile(np.r_[x[:5], x[4:]], np.zeros(11), FS, 10.0)
    with pytest.raises(InputError, match="speed: must be a positive speed"):
        drive_profile(x, np.zeros(10), FS, -1.0)
    with pytest.raises(InputError, match="envelope: must be moving-average or lowpass"):
        drive_profile(x, np.zeros(10), FS, 10.0, envelope_m=0.2, envelope="box")


def _band_rms(x, spacing, band=(0.05, 2.0)):
    n, psd = welch_psd(x, 1.0 / spacing, segment_s=200.0)
    inside = (n >= band[0]) & (n <= band[1])
    return float(np.sqrt(np.sum(psd[inside]) * (n[1] - n[0])))


def _high_passed(x, spacing, per_m=0.05):
    from scipy import signal

    return signal.sosfiltfilt(signal.butter(4, per_m, "highpass", fs=1 / spacing, output="sos"), x)


@pytest.fixture(scope="module")
def round_trip():
    """Class C, 2 km, driven 10 -> 30 m/s with a 4 s stop, through the SUV (not Table 1),
    noise-free, the wheel acceleration at 1 kHz."""
    x, z = road_profile(2000.0, 0.05, gd_of_class("C"), seed=4)
    t = np.arange(0.0, 140.0, 0.1)
    v = np.interp(t, [0, 20, 30, 40, 44, 50, 80, 140], [10, 10, 30, 0, 0, 20, 30, 30])
    drive = drive_profile(x, z, FS, (t, v))
    car = equiroad.QuarterCar(45.0, 550.0, 2.1e5, 150.0, 3.3e4, 3100.0)
    accel = equiroad.simulate(drive.excitation, FS, car,
                              excitation_rate=drive.excitation_rate).accel_unsprung  # fmt: skip
    speed = np.interp(np.arange(accel.size) / FS, t, v)
    return x - x[0], z - z[0], car, accel, speed


@pytest.mark.slow
def test_the_round_trip_profile_drive_reconstruct_profile(round_trip):
    """Reconstructed (the default inverse, from rest) and mapped back: within 0.5 % RMS
    in 0.05-2 cycles/m of the true profile (measured 0.29 %), the stop and 10 m at each
    end left out."""
    x, z, car, accel, speed = round_trip
    rec = equiroad.reconstruct(accel, FS, car, conditioning=Conditioning("from-rest"))
    road = to_profile(rec.excitation, FS, speed, 0.05)
    (stop,) = road.standstills
    truth = np.interp(road.distance, x, z)
    keep = (road.distance > 10.0) & (road.distance < road.distance[-1] - 10.0)
    keep &= np.abs(road.distance - 0.5 * (stop.start_m + stop.end_m)) > 10.0
    error = np.where(keep, road.elevation - truth, 0.0)
    assert _band_rms(error, 0.05) < 0.005 * _band_rms(np.where(keep, truth, 0.0), 0.05)


@pytest.mark.slow
def test_mid_drive_the_low_band_is_applied_over_distance_and_keeps_the_long_waves(round_trip):
    """Taken mid-drive, the 0.2 Hz low band is a time cut, and near the stop 0.05
    cycles/m passes the car at 0.1 Hz: cut in time, the profile's error above 0.05
    cycles/m in the 200 m either side of the stop (10 m at the stop left out) was
    3.2 % and 4.6 % of the road's, 81 % within 10 m of it. Applied over distance
    (equiroad.to_profile: the time record cut at 0.1 Hz, the profile at 0.2 Hz over the
    median moving speed), measured 2.4 % and 2.3 %, 49 % within 10 m. (A time cut at
    0.05 Hz gave 0.75 % and 0.83 %, but let 2 % noise's drift over the stop into that
    segment's IRI, +9.4 %: tests/workflows/test_survey.py.)"""
    from equiroad.methods.profile import to_profile as profile_of

    x, z, car, accel, speed = round_trip
    rec = equiroad.reconstruct(accel, FS, car)
    assert rec.low_band is not None and rec.low_band.cutoff_hz == 0.2
    unbanded = equiroad.reconstruct(accel, FS, car, conditioning=Conditioning(low_band_hz="off"))
    np.testing.assert_allclose(rec.low_band.unbanded(rec.excitation), unbanded.excitation,
                               atol=1e-5 * np.std(unbanded.excitation))  # fmt: skip

    def errors(road):
        (stop,) = road.standstills
        at = 0.5 * (stop.start_m + stop.end_m)
        truth = np.interp(road.distance, x, z)
        error = _high_passed(road.elevation - truth, 0.05)
        road_hp = _high_passed(truth, 0.05)
        out = []
        for lo, hi in ((at - 200, at - 10), (at + 10, at + 200), (at - 10, at + 10)):
            part = (road.distance > lo) & (road.distance < hi)
            out.append(np.std(error[part]) / np.std(road_hp[part]))
        return out

    over_distance = profile_of(rec, speed, 0.05)
    assert over_distance.low_band_per_m == pytest.approx(0.2 / np.median(speed[speed >= 1]))
    before, after, at_stop = errors(over_distance)
    assert before < 0.028 and after < 0.028 and at_stop < 0.6, (before, after, at_stop)
    # the time cut (the excitation over distance as it is) fails the same bounds
    before, after, at_stop = errors(to_profile(rec.excitation, FS, speed, 0.05))
    assert before > 0.03 and after > 0.04 and at_stop > 0.7, (before, after, at_stop)
