import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.analysis.excitations import event_excitation, event_profile, linear_chirp, sine
from equiroad.errors import InputError


def test_rates_are_derivatives():
    for t, h, hd in (sine(0.003, 5.0, 2.0, 5000.0), linear_chirp(0.003, 0.1, 30.0, 5.0, 5000.0)):
        assert_allclose(np.gradient(h, t)[2:-2], hd[2:-2], atol=2e-3 * np.max(np.abs(hd)))


def test_chirp_instantaneous_frequency():
    fs = 10_000.0
    t, h, _ = linear_chirp(1.0, 0.1, 30.0, 30.0, fs)
    # zero crossings half a period apart give the local frequency
    i = np.flatnonzero(np.diff(np.signbit(h)))
    crossings = t[i] - h[i] * (t[i + 1] - t[i]) / (h[i + 1] - h[i])
    mid = 0.5 * (crossings[1:] + crossings[:-1])
    local = 0.5 / np.diff(crossings)
    late = mid > 5
    assert_allclose(local[late], 0.1 + 29.9 / 30 * mid[late], rtol=2e-3)


@pytest.mark.parametrize(
    ("kind", "height", "length", "rounding"),
    [("bump", 0.03, 0.5, 0.0), ("pothole", 0.02, 0.6, 0.1), ("kerb", 0.05, 0.0, 0.08)],
)
def test_event_shapes_and_exact_rates(kind, height, length, rounding):
    fs, speed = 20_000.0, 10.0
    t, h, rate = event_excitation(kind, height, length, speed, fs, 2.0, 0.5, rounding)
    assert h[0] == 0 and np.all(rate[t < 0.5] == 0)  # at rest before the event
    extreme = {"bump": np.max(h), "pothole": -np.min(h), "kerb": h[-1]}[kind]
    assert_allclose(extreme, height, rtol=1e-6)
    # the rate is h's derivative: integrated (trapezoid) it gives h back
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) / fs)])
    assert_allclose(integral, h, atol=1e-4 * height)  # within the trapezoid rule's error
    if kind == "pothole":  # flat bottom between the rounded edges
        bottom = (t > 0.5 + rounding / speed) & (t < 0.5 + (length - rounding) / speed)
        assert_allclose(h[bottom], -height, atol=1e-15)


def test_enveloping_lowers_a_bump_shorter_than_the_contact_patch():
    t, h, rate = event_excitation("bump", 0.03, 0.1, 10.0, 10_000.0, 1.0, 0.3, envelope_m=0.2)
    assert np.max(h) < 0.6 * 0.03
    assert_allclose(np.gradient(h, t), rate, atol=0.02 * np.max(np.abs(rate)))


def test_unknown_event_and_bad_envelope():
    with pytest.raises(InputError, match="unknown event 'ramp'"):
        event_profile("ramp", np.zeros(3), 0.01, 1.0)
    with pytest.raises(InputError, match="envelope_m: must be a positive length"):
        event_excitation("bump", 0.01, 0.5, 10.0, 1000.0, 1.0, envelope_m=-1.0)


def test_the_causal_inverse_on_a_bump(vehicle):
    """A 30 mm, 0.5 m bump at 10 and 20 m/s, 2 kHz: measured at most 0.076 % of its
    height over the whole record (the forward simulation's interpolation included)."""
    from equiroad.methods.inverse.causal import causal_inverse
    from equiroad.models.simulate import simulate

    for speed in (10.0, 20.0):
        _, h, rate = event_excitation("bump", 0.03, 0.5, speed, 2000.0, 4.0, 1.0)
        accel = simulate(h, 2000.0, vehicle, excitation_rate=rate).accel_unsprung
        error = causal_inverse(accel, 2000.0, vehicle).excitation - h
        assert np.max(np.abs(error)) < 1e-3 * 0.03
