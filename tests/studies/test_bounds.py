"""Wiener bounds and useful bands of every target, and Kalman against them."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.analysis.metrics import band_rms
from equiroad.road.iso8608 import displacement_psd, gd_of_class, road_excitation
from equiroad.studies.bounds import road_psd, useful_band, wiener_bound_for, wiener_error_psd

CAR = equiroad.QuarterCar.paper()
GD = gd_of_class("C")
FS = 1000.0


def test_one_channel_is_the_textbook_formula():
    """S_e = S_h S_n / (S_h |H|^2 + S_n), written out here independently."""
    f = np.linspace(0.5, 30.0, 200)
    s_h = displacement_psd(f / 20.0, GD) / 20.0
    sigma = 0.1
    s_n = 2 * sigma**2 / FS
    gain = np.abs(CAR.frequency_response(f)["accel_sprung"]) ** 2
    expected = s_h * s_n / (s_h * gain + s_n)
    got = wiener_error_psd(CAR, ["accel_sprung"], [sigma], FS, f, road_psd(f, GD, 20.0))
    assert_allclose(got, expected, rtol=1e-12)


def test_more_channels_never_know_less():
    one = wiener_bound_for(CAR, ["accel_unsprung"], [0.1], FS, GD, 20.0)
    other = wiener_bound_for(CAR, ["accel_sprung"], [0.01], FS, GD, 20.0)
    both = wiener_bound_for(CAR, ["accel_unsprung", "accel_sprung"], [0.1, 0.01], FS, GD, 20.0)
    assert both < min(one, other)
    noisier = wiener_bound_for(CAR, ["accel_unsprung"], [0.2], FS, GD, 20.0)
    assert noisier > one


def test_what_each_target_can_see():
    """The physics of the targets: relative to the wheel, the body sees the road 20 times
    less at 30 Hz than at 2 Hz (above the wheel hop, about 10 Hz for Table 1), so at the
    same noise (2 m/s^2) its useful band ends at 15.7 Hz where the wheel's reaches the
    road's own limit (56.5 Hz, the ISO band at 20 m/s); the suspension travel does not see
    the road at 0 Hz."""
    r = CAR.frequency_response(np.array([2.0, 30.0]))
    seen = np.abs(r["accel_sprung"]) / np.abs(r["accel_unsprung"])
    assert seen[1] < 0.05 * seen[0]
    body = useful_band(CAR, ["accel_sprung"], [2.0], FS, GD, 20.0, within_hz=(0.1, 100.0))
    wheel = useful_band(CAR, ["accel_unsprung"], [2.0], FS, GD, 20.0, within_hz=(0.1, 100.0))
    assert body is not None and wheel is not None
    assert body[1] == pytest.approx(15.7, abs=0.3) and wheel[1] > 50.0
    f = np.array([1e-3, 1.0])
    travel = np.abs(CAR.frequency_response(f)["suspension_deflection"])
    assert travel[0] < 1e-4 * travel[1]


@pytest.fixture(scope="module")
def drive():
    """120 s of class C at 20 m/s on Table 1, from rest, 1 % noise on each channel."""
    t, h = road_excitation(20.0, 120.0, FS, GD, seed=3)
    h = fade_ends(t, h)
    clean = equiroad.simulate(h, FS, excitation_rate=np.gradient(h, 1 / FS))
    rng = np.random.default_rng(3)
    sigma = {k: 0.01 * float(np.std(getattr(clean, k))) for k in ("accel_unsprung",
                                                                  "accel_sprung")}  # fmt: skip
    measured = {k: getattr(clean, k) + s * rng.standard_normal(h.size) for k, s in sigma.items()}
    return h, measured, sigma


@pytest.mark.slow
def test_kalman_on_the_body_and_on_both_near_their_bounds(drive):
    """Issue 14's targets: the body acceleration alone within 1.10x of its Wiener bound in
    its useful band, wheel and body together strictly better than either and within
    1.10x of the joint bound. Measured (seeds 3 / 4): body 1.00 / 1.04, both 1.01 /
    1.09, the wheel alone 0.99 / 1.05; in band 0.122 (wheel), 0.0176 (body), 0.0147 mm
    (both)."""
    h, measured, sigma = drive
    errors = {}
    for targets in (("accel_unsprung",), ("accel_sprung",), ("accel_unsprung", "accel_sprung")):
        noise = [sigma[k] for k in targets]
        band = useful_band(CAR, targets, noise, FS, GD, 20.0)
        assert band is not None
        rec = equiroad.reconstruct(measured, FS, method="kalman", target=targets, noise=noise,
                                   conditioning=equiroad.Conditioning("from-rest"))  # fmt: skip
        error = float(band_rms(rec.excitation - h, FS, band_hz=band, settle_s=1.0))
        bound = wiener_bound_for(CAR, targets, noise, FS, GD, 20.0, band_hz=band)
        assert error < 1.10 * bound, (targets, error / bound)
        errors[targets] = error
    both = errors[("accel_unsprung", "accel_sprung")]
    assert both < errors[("accel_sprung",)] and both < errors[("accel_unsprung",)]


@pytest.mark.slow
def test_compare_s_table_of_targets():
    """compare's per-target table (class C, 20 m/s, 120 s at 1 kHz, 1 % noise, seed 3).
    Measured kalman / bound: wheel 0.99, body 1.00, travel 1.23, tyre force 1.00, wheel
    and body 1.01; the spectral inverse, with no road prior and its 0.3 Hz weight,
    1.00 for the wheel (the causal form) and 4.6-6.8 for the others."""
    from equiroad.studies.compare import target_comparison

    rows = {" + ".join(r["targets"]): r for r in target_comparison()}
    for name in ("accel_unsprung", "accel_sprung", "tyre_force",
                 "accel_unsprung + accel_sprung"):  # fmt: skip
        assert rows[name]["kalman_over_bound"] < 1.10, name
    assert rows["suspension_deflection"]["kalman_over_bound"] < 1.35
    assert rows["accel_unsprung"]["inverse_over_bound"] < 1.10
    assert all(r["kalman_mm"] >= 0.9 * r["wiener_bound_mm"] for r in rows.values())
