"""Measured data as it comes: mid-drive starts, offsets, gravity, filter ends, events and
the plausibility rule, for every estimator (issue 13)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.excitations import event_excitation, fade_ends
from equiroad.analysis.metrics import band_rms
from equiroad.constants import STANDARD_GRAVITY_M_S2 as G
from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import (
    DEFAULT_LOW_BAND_HZ,
    Conditioning,
    detect_gravity,
    remove_trend,
    zero_phase_highpass,
)
from equiroad.methods.evidence.plausibility import MAX_ROAD_PTP_M, drifts, implausibilities
from equiroad.road.iso8608 import gd_of_class, road_excitation
from tests.conftest import OTHER_VEHICLES

FS = 1000.0
METHODS = ("inverse", "vrpc", "rpc", "kalman")
SUV = OTHER_VEHICLES["suv"]


@pytest.fixture(scope="module")
def mid_drive():
    """40 s of class C at 20 m/s on the SUV, 10 s cut off the start (mid-drive), 0.5 %
    noise: the measured acceleration and the true excitation under it."""
    t, h = road_excitation(20.0, 50.0, FS, gd_of_class("C"), seed=3)
    h = fade_ends(t, h)
    accel = equiroad.simulate(h, FS, SUV, excitation_rate=np.gradient(h, 1 / FS)).accel_unsprung
    cut = round(10 * FS)
    accel, h = accel[cut:], h[cut:]
    noise = 0.005 * np.std(accel) * np.random.default_rng(7).standard_normal(accel.size)
    return accel + noise, h


def _options(method):
    return {"noise": "0.5%"} if method == "kalman" else {}


@pytest.mark.parametrize("method", METHODS)
def test_mid_drive_start_offset_and_gravity_leave_no_drift(mid_drive, method):
    """Before issue 13 a mid-drive start drifted by 285 mm (vrpc) and an offset by metres;
    now the whole record is right in band and bounded, for every method. Measured in-band
    errors over the whole record: inverse 1.6 %, vrpc 2.5 %, rpc 7 %, kalman 1.2 %."""
    accel, h = mid_drive
    offset = 0.1 + G  # a sensor offset and gravity
    rec = equiroad.reconstruct(accel + offset, FS, SUV, method=method, **_options(method))
    error = rec.excitation - h
    in_band = float(band_rms(error, FS)) / float(band_rms(h, FS))
    assert in_band < {"rpc": 0.10, "vrpc": 0.04}.get(method, 0.02), in_band
    assert np.ptp(rec.excitation) < 1.3 * np.ptp(h)
    assert not drifts(rec.excitation, FS) and not implausibilities(rec.excitation, FS)
    assert rec.conditioning["gravity"] and rec.conditioning["mean_removed_m_s2"] == pytest.approx(
        np.mean(accel) + offset
    )
    # the same without gravity and offset: the same estimate
    plain = equiroad.reconstruct(accel, FS, SUV, method=method, **_options(method))
    assert_allclose(plain.excitation, rec.excitation, atol=1e-6 * np.ptp(h))


@pytest.mark.parametrize("method", METHODS)
def test_a_sensor_drift_leaves_no_drift(mid_drive, method):
    """An offset drifting linearly (0.002 m/s^3, the noise study's): its double integral is
    a cubic, which the trend takes off. Measured in band: inverse 1.6 %, vrpc 2.5 %,
    kalman 1.2 %, rpc 7 %."""
    accel, h = mid_drive
    t = np.arange(accel.size) / FS
    rec = equiroad.reconstruct(accel + 0.05 + 0.002 * t, FS, SUV, method=method,
                               **_options(method))  # fmt: skip
    in_band = float(band_rms(rec.excitation - h, FS)) / float(band_rms(h, FS))
    assert in_band < {"rpc": 0.10, "vrpc": 0.04}.get(method, 0.02), in_band
    assert not implausibilities(rec.excitation, FS)


def test_without_conditioning_the_offset_drifts(mid_drive):
    """The oracle for the test above: as it is, the same record drifts by metres."""
    accel, _ = mid_drive
    raw = equiroad.reconstruct(accel + 0.1, FS, SUV, conditioning=Conditioning.as_measured())
    assert np.ptp(raw.excitation) > 50.0  # 0.5 * 0.1 * 40^2 = 80 m of parabola
    problems = implausibilities(raw.excitation, FS)
    assert any("peak to peak" in p for p in problems) and any("drifts" in p for p in problems)


@pytest.mark.parametrize("cutoff", [0.1, 0.2, 0.5])
def test_the_low_band_filter_has_no_end_transients(cutoff):
    """A sine at 20 f_c that stops mid-cycle at both ends, on a trend of metres: after the
    trend and the low band, within 3 % of its amplitude at the very ends (measured 2.6 %:
    the low band's ambiguity there) and 0.1 % from 3 / f_c in, the trend gone exactly.
    An odd reflection pins the ends to zero (the error there is the signal); sosfiltfilt's
    short padding leaves more than 5 times our error there."""
    fs = 500.0
    t = np.arange(round(max(17.3, 8 / cutoff) * fs)) / fs
    amplitude = 0.01
    wave = amplitude * np.sin(2 * np.pi * 20 * cutoff * t + 0.7)
    trend = 3.0 + 0.4 * t - 0.05 * t**2
    out = zero_phase_highpass(remove_trend(wave + trend, fs, 3), fs, cutoff)
    assert_allclose(out, zero_phase_highpass(remove_trend(wave, fs, 3), fs, cutoff), atol=1e-9)
    error = np.abs(out - wave)
    inner = round(3 / cutoff * fs)
    assert np.max(error) < 0.03 * amplitude
    assert np.max(error[inner:-inner]) < 1e-3 * amplitude
    from scipy import signal

    from equiroad.methods.conditioning.regularisation import apply_response, highpass_weight

    pinned = apply_response(remove_trend(wave, fs, 3), fs,
                            lambda f: highpass_weight(f, cutoff), 4 / cutoff)  # fmt: skip
    assert abs(pinned[-1]) < 1e-3 * amplitude  # the odd reflection's zero at the end
    sos = signal.butter(4, cutoff, btype="highpass", fs=fs, output="sos")
    old = np.abs(signal.sosfiltfilt(sos, wave) - wave)
    assert max(old[0], old[-1]) > 5 * max(error[0], error[-1])


@pytest.mark.parametrize("method", METHODS)
def test_the_ends_of_the_record_are_as_good_as_its_middle(mid_drive, method):
    """The first and the last second of the record: the in-band error there is no more
    than about that of the whole record (the body's unknown initial state costs the
    first second most)."""
    accel, h = mid_drive
    rec = equiroad.reconstruct(accel, FS, SUV, method=method, **_options(method))
    from equiroad.analysis.metrics import band_filter

    error, truth = band_filter(rec.excitation - h, FS), band_filter(h, FS)
    whole = np.sqrt(np.mean(error**2)) / np.sqrt(np.mean(truth**2))
    second = round(FS)
    last = np.sqrt(np.mean(error[-second:] ** 2)) / np.sqrt(np.mean(truth[-second:] ** 2))
    assert last < max(3 * whole, 0.02), (last, whole)
    assert np.max(np.abs(rec.excitation[-second:] - h[-second:])) < 0.2 * np.ptp(h)


@pytest.mark.parametrize("kind", ["bump", "pothole", "kerb"])
def test_events_from_rest_to_rest(vehicle, kind):
    """record="event": the mean (an offset) removed, nothing detrended, no low band. The
    causal inverse on 4 s at 2 kHz with a 0.05 m/s^2 offset: measured peak errors of
    0.02-0.4 % of the height at 10 m/s (the pothole's and kerb's 50 mm edges)."""
    fs = 2000.0
    _, h, rate = event_excitation(kind, 0.03, 0.5, 10.0, fs, 4.0, rounding_m=0.05)
    accel = equiroad.simulate(h, fs, vehicle, excitation_rate=rate).accel_unsprung
    event = Conditioning(record="event")
    rec = equiroad.reconstruct(accel + 0.05, fs, vehicle, conditioning=event)
    assert rec.conditioning["mean_removed_m_s2"] == pytest.approx(0.05 + np.mean(accel))
    assert np.max(np.abs(rec.excitation - h)) < 0.006 * 0.03
    # mid-drive conditioning would tilt a kerb: the step is not a trend to remove
    if kind == "kerb":
        tilted = equiroad.reconstruct(accel, fs, vehicle)
        assert np.max(np.abs(tilted.excitation - h)) > 0.1 * 0.03


@pytest.mark.parametrize("method", ["inverse", "rpc", "kalman"])
def test_a_kerb_keeps_its_step_for_every_offline_estimator(method):
    """A 30 mm kerb, 50 mm edge, 10 m/s, 2 kHz, record="event". Measured peak errors
    (compare's events table): inverse and rpc 0.44 %, kalman 0.39 %. Kalman's own level
    (level="prior") with the 0.1 Hz high-pass it had by default erased the step: 100 %."""
    fs = 2000.0
    _, h, rate = event_excitation("kerb", 0.03, 0.0, 10.0, fs, 4.0, rounding_m=0.05)
    accel = equiroad.simulate(h, fs, excitation_rate=rate).accel_unsprung
    event = Conditioning(record="event")
    options = {"noise": 0.0} if method == "kalman" else {}
    rec = equiroad.reconstruct(accel, fs, method=method, conditioning=event, **options)
    assert np.max(np.abs(rec.excitation - h)) < 0.006 * 0.03
    assert rec.excitation[-1] == pytest.approx(0.03, rel=0.006)
    if method == "kalman":
        own = equiroad.reconstruct(accel, fs, method=method, conditioning=event, noise=0.0,
                                   level="prior", highpass_hz=0.1)  # fmt: skip
        assert abs(own.excitation[-1]) < 0.1 * 0.03


def test_from_rest_keeps_the_mean_but_not_gravity():
    fs = 1000.0
    t = np.arange(4000) / fs
    h = fade_ends(t, 0.003 * np.sin(2 * np.pi * 3 * t), 0.5)
    accel = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    rest = Conditioning(record="from-rest")
    rec = equiroad.reconstruct(accel - G, fs, conditioning=rest)
    assert rec.conditioning["gravity"] and rec.conditioning["mean_removed_m_s2"] == -G
    same = equiroad.reconstruct(accel, fs, conditioning=rest)
    assert_allclose(rec.excitation, same.excitation, atol=1e-9)
    assert same.conditioning["mean_removed_m_s2"] == 0.0 and not same.conditioning["gravity"]
    assert np.max(np.abs(same.excitation - h)) < 1e-3 * 0.003


@pytest.mark.parametrize(
    ("mean", "gravity"), [(G, True), (-G, True), (1.04 * G, True), (1.06 * G, False), (0.1, False)]
)
def test_gravity_is_one_g_within_five_percent(mean, gravity):
    assert detect_gravity(mean) is gravity


@settings(max_examples=25, deadline=None)
@given(
    degree=st.integers(-1, 3),
    coefficients=st.lists(st.floats(-100, 100, allow_nan=False), min_size=4, max_size=4),
)
def test_remove_trend_removes_polynomials_up_to_its_degree(degree, coefficients):
    t = np.linspace(-1, 1, 501)
    poly = sum(c * t**k for k, c in enumerate(coefficients[: degree + 1]))
    assert np.max(np.abs(remove_trend(poly, 250.0, degree))) < 1e-9 * (1 + np.max(np.abs(poly)))


def test_conditioning_settings_and_errors():
    assert Conditioning().low_band_hz == DEFAULT_LOW_BAND_HZ
    assert Conditioning().trend_degree == 3 and Conditioning(keep_mean=True).trend_degree == 1
    assert Conditioning(record="event").low_band_hz is None
    assert Conditioning(record="from-rest", low_band_hz="0.3").low_band_hz == 0.3
    assert Conditioning(low_band_hz="off").low_band_hz is None
    assert Conditioning.as_measured().is_identity
    with pytest.raises(InputError, match="record: must be mid-drive, from-rest or event"):
        Conditioning(record="parked")
    with pytest.raises(InputError, match="low_band_hz: must be a frequency in Hz"):
        Conditioning(low_band_hz="low")
    with pytest.raises(InputError, match="low_band_hz: must be a frequency in Hz above 0"):
        Conditioning(low_band_hz=-0.2)


def test_plausibility_rule():
    fs = 100.0
    t = np.arange(3000) / fs
    road = 0.02 * np.sin(2 * np.pi * 1.3 * t)
    assert implausibilities(road, fs) == []
    assert "peak to peak" in implausibilities(road * 20 * MAX_ROAD_PTP_M / 0.04, fs)[0]
    assert "largest excursion" in implausibilities(road + 0.6, fs)[0]
    assert drifts(road + 0.01 * t, fs) and not drifts(road, fs)
    kerb = np.where(t > 10, 0.03, 0.0) + 0.01 * np.sin(2 * np.pi * 1.3 * t)
    assert not drifts(kerb, fs)
    assert implausibilities(np.full(10, np.nan), fs) == ["it is not finite"]


def test_vrpc_settings_choose_vrpc_and_the_default_is_the_inverse(mid_drive):
    accel, _ = mid_drive
    assert equiroad.reconstruct(accel[:3000], FS).method == "inverse"
    assert equiroad.reconstruct(accel[:3000], FS, kp=40.0).method == "vrpc"
    from equiroad.models.nonlinear import NonlinearQuarterCar

    nonlinear = NonlinearQuarterCar(equiroad.QuarterCar.paper(), tyre_lift_off=True)
    assert equiroad.reconstruct(accel[:3000], FS, nonlinear).method == "vrpc"


@pytest.mark.parametrize(
    ("method", "bound_pct"), [("inverse", 0.05), ("rpc", 0.05), ("kalman", 0.05), ("vrpc", 12.0)]
)
def test_a_bump_for_every_estimator(method, bound_pct):
    """A 30 mm raised-cosine bump, 0.5 m at 10 m/s, 4 s at 2 kHz from rest to rest, with a
    0.05 m/s^2 offset, record="event". Measured peak errors (compare's events table):
    inverse and rpc 0.023 %, kalman 0.011 %, vrpc 8.6 % (its loop's tracking)."""
    fs = 2000.0
    _, h, rate = event_excitation("bump", 0.03, 0.5, 10.0, fs, 4.0)
    accel = equiroad.simulate(h, fs, excitation_rate=rate).accel_unsprung
    options = {"noise": 0.0} if method == "kalman" else {}
    rec = equiroad.reconstruct(
        accel + 0.05, fs, method=method, conditioning=Conditioning(record="event"), **options
    )
    assert 100 * np.max(np.abs(rec.excitation - h)) / 0.03 < bound_pct


@pytest.mark.parametrize("degree", [0, 1, 2, 3])
def test_remove_trend_is_numpys_hann_weighted_least_squares(degree):
    """The one-pass Legendre fit is the weighted least-squares fit numpy computes through
    its Vandermonde matrix (the oracle), on a signal that is not a polynomial."""
    rng = np.random.default_rng(degree)
    x = np.cumsum(rng.normal(size=4001)) + 3.0 * np.sin(np.linspace(0, 40, 4001))
    t = np.linspace(-1.0, 1.0, x.size)
    weight = np.sqrt(0.5 + 0.5 * np.cos(np.pi * t))  # numpy squares the weights
    oracle = np.polynomial.Polynomial.fit(t, x, degree, w=weight, domain=[-1.0, 1.0])
    assert_allclose(remove_trend(x, 1000.0, degree), x - oracle(t), rtol=0, atol=1e-9)


@settings(max_examples=20, deadline=None)
@given(n=st.integers(3_000, 120_000), cutoff=st.sampled_from([0.1, 0.2, 0.5, 1.0, 4.0]),
       seed=st.integers(0, 2**31 - 1))  # fmt: skip
def test_the_high_pass_is_the_whole_spectrum_weighted(n, cutoff, seed):
    """The removed part inverted on a coarse grid and interpolated back (one FFT of the
    record) is the whole padded spectrum weighted and inverted, to rounding."""
    from equiroad.methods.conditioning.regularisation import apply_response, highpass_weight
    from equiroad.methods.conditioning.steps import PAD_PERIODS, zero_phase_highpass

    fs = 1000.0
    t = np.arange(n) / fs
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.standard_normal(n)) * 1e-3 + 0.01 * np.sin(2 * np.pi * 0.15 * t)
    whole = apply_response(x, fs, lambda f: highpass_weight(f, cutoff), PAD_PERIODS / cutoff,
                           reflection="even")  # fmt: skip
    assert_allclose(zero_phase_highpass(x, fs, cutoff), whole, rtol=0,
                    atol=1e-13 * np.max(np.abs(x)))  # fmt: skip


@pytest.mark.parametrize(("n", "lead", "tail"), [(10, 3, 4), (10, 10, 10), (10, 0, 2), (5, 7, 1)])
def test_the_mirror_is_numpys_symmetric_pad(n, lead, tail):
    from equiroad.methods.conditioning.steps import _mirrored

    x = np.arange(n, dtype=float)
    assert_allclose(_mirrored(x, lead, n + lead + tail), np.pad(x, (lead, tail), "symmetric"))
