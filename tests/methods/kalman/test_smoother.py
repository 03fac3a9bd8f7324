"""The Kalman smoother: its compiled passes against a textbook one, its start and level."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy import linalg, signal

import equiroad
from equiroad.analysis.checks import USEFUL_BAND_HZ
from equiroad.analysis.excitations import fade_ends
from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.kalman import smoother as kalman
from equiroad.road.iso8608 import gd_of_class, road_excitation
from tests.conftest import OTHER_VEHICLES


def _textbook_rts(phi, qd, hm, r, p0, y):
    """Time-varying Kalman filter and Rauch-Tung-Striebel smoother, covariance form."""
    n, dim = y.shape[0], phi.shape[0]
    x_f, p_f = np.zeros((n, dim)), np.zeros((n, dim, dim))
    x_p, p_p = np.zeros((n, dim)), np.zeros((n, dim, dim))
    x, p = np.zeros(dim), p0.copy()
    for k in range(n):
        if k:
            x, p = phi @ x_f[k - 1], phi @ p_f[k - 1] @ phi.T + qd
        x_p[k], p_p[k] = x, p
        gain = p @ hm.T @ linalg.inv(hm @ p @ hm.T + r)
        x_f[k] = x + gain @ (y[k] - hm @ x)
        p_f[k] = p - gain @ hm @ p
    x_s = x_f.copy()
    for k in range(n - 2, -1, -1):
        c = p_f[k] @ phi.T @ linalg.inv(p_p[k + 1])
        x_s[k] = x_f[k] + c @ (x_s[k + 1] - x_p[k + 1])
    return x_s


def _road_accel(fs, seconds, car=None, seed=2):
    t, h = road_excitation(20.0, seconds, fs, gd_of_class("C"), seed=seed)
    h = fade_ends(t, h)
    rate = np.gradient(h, 1 / fs)
    return h, equiroad.simulate(h, fs, car, excitation_rate=rate).accel_unsprung


def test_the_compiled_start_and_smoother_are_the_textbook_ones(monkeypatch):
    """The whole record in the time-varying start (START_S longer than it): the compiled
    Bryson-Frazier passes give the covariance-form RTS smoother's states."""
    fs = 200.0
    _, accel = _road_accel(fs, 3.0)
    accel = accel + 0.01 * np.std(accel) * np.random.default_rng(0).standard_normal(accel.size)
    monkeypatch.setattr(kalman, "START_S", 10.0)
    monkeypatch.setattr(kalman, "START_TOLERANCE", 0.0)
    rec = kalman.kalman_smoother(accel, fs, noise="1%", level="prior", start="moving")
    f, l_vec, h = kalman.augmented_model(equiroad.QuarterCar.paper(), 2 * np.pi * 60.0)
    phi, qd = kalman.discretise(f, l_vec, rec.parameters["q"], 1 / fs)
    r = rec.parameters["noise_rms"] ** 2
    x_s = _textbook_rts(phi, qd, h[None, :], np.array([[r]]), kalman._stationary(phi, qd),
                        accel[:, None])  # fmt: skip
    assert_allclose(rec.excitation, x_s[:, 4], rtol=0, atol=1e-9 * np.ptp(x_s[:, 4]))
    assert_allclose(rec.accel_simulated, x_s @ h, rtol=0, atol=1e-8 * np.ptp(accel))


def test_a_start_from_the_steady_state_covariance_is_the_steady_filter():
    """The time-varying start with P0 = the filter's own steady state stays there (one
    channel and two)."""
    fs = 500.0
    h, accel = _road_accel(fs, 4.0)
    body = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_sprung
    f, l_vec, _ = kalman.augmented_model(equiroad.QuarterCar.paper(), 2 * np.pi * 60.0)
    phi, qd = kalman.discretise(f, l_vec, 0.05, 1 / fs)
    for names, y in (
        (("accel_unsprung",), accel[:, None]),
        (("accel_unsprung", "accel_sprung"), np.column_stack([accel, body])),
    ):
        hm = kalman.measurement_rows(equiroad.QuarterCar.paper(), names)
        r = np.full(len(names), 1e-4)
        gain, _, s_inv, p_pred, _ = kalman._steady_state(phi, qd, hm, r)
        n, m, p = y.shape[0], 300, len(names)
        steady_pred, steady_innov = np.empty((n, 6)), np.empty((n, p))
        kalman.filter_steady(phi, gain, hm, y, steady_pred, steady_innov, np.zeros(6), 0,
                             np.eye(6))  # fmt: skip
        pred, innov = np.empty((n, 6)), np.empty((n, p))
        stores = np.empty((m, 6, 6)), np.empty((m, 6, p)), np.empty((m, p, p))
        _, ran = kalman.filter_start(phi, qd, hm, r, p_pred, y, pred, innov, *stores, p_pred,
                                     0.0, np.eye(6))  # fmt: skip
        assert ran == m  # (a zero tolerance: it runs its whole length)
        assert_allclose(pred[:m], steady_pred[:m], atol=1e-10 * np.ptp(steady_pred))
        assert_allclose(stores[1], np.broadcast_to(gain, (m, 6, p)), rtol=1e-6, atol=1e-12)
        assert_allclose(stores[2], np.broadcast_to(s_inv, (m, p, p)), rtol=1e-6)


@settings(max_examples=15, deadline=None)
@given(
    cuts=st.lists(st.integers(1, 2999), max_size=6, unique=True),
    start=st.sampled_from(kalman.STARTS),
    channels=st.sampled_from([1, 2]),
)
def test_the_passes_over_blocks_are_the_passes_over_the_whole_record(cuts, start, channels):
    """Filter forwards and smoother backwards over any cut of the record, each carrying
    its state (a long record streamed): the same smoothed states and variance, bit for
    bit, as one block; the time-varying start (0.6 s) held by the first block."""
    fs = 500.0
    h, accel = _road_accel(fs, 6.0)
    accel = accel[:3000]
    body = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_sprung[:3000]
    names = ("accel_unsprung", "accel_sprung")[:channels]
    y = np.column_stack([accel, body][:channels])
    car = equiroad.QuarterCar.paper()
    f, l_vec, _ = kalman.augmented_model(car, 2 * np.pi * 60.0)
    hm = kalman.measurement_rows(car, names)
    r = np.full(channels, 1e-3)
    args = (f, np.outer(l_vec, l_vec), 0.05, fs, hm, r, start, y.shape[0])
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(kalman, "START_S", 0.6)
        whole, blocks = kalman.KalmanPasses.of(*args), kalman.KalmanPasses.of(*args)
    n = y.shape[0]
    x_whole, innov_whole, var_whole = np.empty((n, 6)), np.empty((n, channels)), np.empty(n)
    whole.filter(y, x_whole, innov_whole, 0)
    whole.smooth(x_whole, innov_whole, x_whole, 0)
    whole.variance(4, var_whole, 0)
    edges = sorted({0, n, *(c for c in cuts if c >= blocks.start_samples)})
    spans = list(itertools.pairwise(edges))
    x, innov, var = np.empty((n, 6)), np.empty((n, channels)), np.empty(n)
    for s, e in spans:
        blocks.filter(y[s:e], x[s:e], innov[s:e], s)
    for s, e in reversed(spans):
        blocks.smooth(x[s:e], innov[s:e], x[s:e], s)
        blocks.variance(4, var[s:e], s)
    assert blocks.start_samples == (0 if start == "rest" else 300)
    assert_allclose(x, x_whole, rtol=0, atol=0)
    assert_allclose(var, var_whole, rtol=0, atol=0)


def test_a_first_block_shorter_than_the_start_is_refused():
    fs = 500.0
    _, accel = _road_accel(fs, 2.0)
    car = equiroad.QuarterCar.paper()
    f, l_vec, _ = kalman.augmented_model(car, 2 * np.pi * 60.0)
    hm = kalman.measurement_rows(car, ("accel_unsprung",))
    passes = kalman.KalmanPasses.of(f, np.outer(l_vec, l_vec), 0.05, fs, hm, np.full(1, 1e-3),
                                    "moving", accel.size)  # fmt: skip
    y = accel[:, None]
    with pytest.raises(ValueError, match="start needs"):
        passes.filter(y[:10], np.empty((10, 6)), np.empty((10, 1)), 0)


def _first_seconds_error(rec, h, fs, seconds=2.0):
    sos = signal.butter(4, USEFUL_BAND_HZ, btype="bandpass", fs=fs, output="sos")
    error = signal.sosfiltfilt(sos, rec.excitation - h)[: round(seconds * fs)]
    truth = signal.sosfiltfilt(sos, h)[: round(seconds * fs)]
    return math.sqrt(np.mean(error**2) / np.mean(truth**2))


def test_two_channels_are_the_textbook_smoother(monkeypatch):
    """Wheel and body accelerations, the whole record time-varying: the compiled passes
    give the covariance-form RTS smoother's states."""
    fs = 200.0
    h, accel = _road_accel(fs, 3.0)
    body = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_sprung
    rng = np.random.default_rng(1)
    y = np.column_stack([accel, body]) + 0.02 * rng.standard_normal((accel.size, 2))
    monkeypatch.setattr(kalman, "START_S", 10.0)
    monkeypatch.setattr(kalman, "START_TOLERANCE", 0.0)
    names = ("accel_unsprung", "accel_sprung")
    rec = kalman.kalman_smoother(y, fs, noise=[0.02, 0.02], level="prior", target=names)
    f, l_vec, _ = kalman.augmented_model(equiroad.QuarterCar.paper(), 2 * np.pi * 60.0)
    phi, qd = kalman.discretise(f, l_vec, rec.parameters["q"], 1 / fs)
    hm = kalman.measurement_rows(equiroad.QuarterCar.paper(), names)
    x_s = _textbook_rts(phi, qd, hm, np.diag([0.02**2] * 2), kalman._stationary(phi, qd), y)
    # (the textbook form inverts P_pred, whose condition number is about 4e8 here)
    assert_allclose(rec.excitation, x_s[:, 4], rtol=0, atol=1e-7 * np.ptp(x_s[:, 4]))
    assert np.max(np.abs(rec.excitation - h)) < 0.05 * np.ptp(h)
    assert rec.parameters["targets"] == list(names)


def test_a_mid_drive_start_is_taken_as_moving():
    """10 s cut off a drive on the SUV, 0.5 % noise: the start "moving" (the unknown state a
    draw from the motion's covariance) beats a start from rest over the first 2 s
    (measured on compare's 5 min record: 3.9 % against 9.7 % in band; the causal inverse
    4.7 %), and equiroad.reconstruct chooses it for a mid-drive record."""
    fs, suv = 1000.0, OTHER_VEHICLES["suv"]
    h, accel = _road_accel(fs, 40.0, suv, seed=5)
    cut = round(10 * fs)
    accel, h = accel[cut:], h[cut:]
    accel = accel + 0.005 * np.std(accel) * np.random.default_rng(3).standard_normal(accel.size)
    moving = equiroad.reconstruct(accel, fs, suv, method="kalman")
    assert moving.parameters["start"] == "moving"
    rest = equiroad.reconstruct(accel, fs, suv, method="kalman", start="rest")
    first_moving = _first_seconds_error(moving, h, fs)
    first_rest = _first_seconds_error(rest, h, fs)
    assert first_moving < 0.8 * first_rest, (first_moving, first_rest)


def test_records_from_rest_start_at_rest():
    fs = 1000.0
    h, accel = _road_accel(fs, 5.0)
    for record in ("from-rest", "event"):
        rec = equiroad.reconstruct(accel, fs, method="kalman", noise=0.0,
                                   conditioning=Conditioning(record=record))  # fmt: skip
        assert rec.parameters["start"] == "rest"
        if record == "from-rest":  # (an event's mean is removed: this road is none)
            assert np.max(np.abs(rec.excitation - h)) < 2e-3 * np.ptp(h)


def test_bad_options_are_named():
    with pytest.raises(InputError, match="moving or rest") as err:
        equiroad.reconstruct(np.zeros(1000), 1000.0, method="kalman", start="later")
    assert err.value.parameter == "start"
    with pytest.raises(InputError, match="level=prior") as err:
        equiroad.reconstruct(np.zeros(1000), 1000.0, method="kalman", highpass_hz=0.1)
    assert err.value.parameter == "highpass_hz"
    with pytest.raises(InputError, match="measured or prior"):
        equiroad.reconstruct(np.zeros(1000), 1000.0, method="kalman", level="both")


@pytest.mark.slow
def test_the_excitation_std_is_calibrated():
    """Monte Carlo: 20 records of 30 s at 500 Hz drawn from the smoother's own road and
    car model (wheel and body, 2 % noise, q estimated): the share of samples whose error
    is within 1 and 2 of the reported standard deviations. Measured 71.1 % and 98.7 %
    (68.3 % and 95.4 % for a Gaussian)."""
    fs, car = 500.0, equiroad.QuarterCar.paper()
    n = round(30 * fs)
    f, l_vec, _ = kalman.augmented_model(car, 2 * np.pi * 60.0)
    phi, qd = kalman.discretise(f, l_vec, 1.0, 1 / fs)
    names = ("accel_unsprung", "accel_sprung")
    hm = kalman.measurement_rows(car, names)
    root, start = np.linalg.cholesky(qd), np.linalg.cholesky(kalman._stationary(phi, qd))
    within = []
    for seed in range(20):
        rng = np.random.default_rng(seed)
        x, states = start @ rng.standard_normal(6), np.empty((n, 6))
        for k in range(n):
            states[k] = x
            x = phi @ x + root @ rng.standard_normal(6)
        clean = states @ hm.T
        sigma = 0.02 * np.std(clean, axis=0)
        y = clean + sigma * rng.standard_normal(clean.shape)
        rec = kalman.kalman_smoother(y, fs, car, noise=list(sigma), target=names, level="prior")
        ratio = np.abs(rec.excitation - states[:, 4]) / rec.details["excitation_std"]
        within.append((np.mean(ratio < 1.0), np.mean(ratio < 2.0)))
    one, two = np.mean(within, axis=0)
    assert 0.63 < one < 0.75 and 0.92 < two < 0.99, (one, two)


@settings(max_examples=50, deadline=None)
@given(
    n=st.integers(min_value=2, max_value=3000),
    block=st.integers(min_value=1, max_value=500),
    seed=st.integers(min_value=0, max_value=2**31),
    drift=st.floats(min_value=-10.0, max_value=10.0),
)  # fmt: skip
def test_the_first_guess_variance_is_polyfits(n, block, seed, drift):
    """The variance about the least-squares line, a block at a time, against numpy's
    polyfit and the residual's variance (the first guess of q)."""
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.standard_normal(n)) * 1e-3 + drift * np.arange(n) + 3.0
    k = np.arange(n)
    expected = np.var(x - np.polyval(np.polyfit(k, x, 1), k))
    got = kalman._variance_about_line(x, block)
    assert got == pytest.approx(expected, rel=1e-6, abs=1e-12 * max(1.0, np.var(x)))


@pytest.mark.parametrize("level", ["measured", "prior"])
def test_the_filter_and_smoother_in_blocks_are_one_passes_numbers(monkeypatch, level):
    """The passes over blocks of 1001 samples (the time-varying start in the first, its
    state carried), on working files, and the first guess's velocity a running sum over
    blocks: the single pass's numbers bit for bit (the estimate and its band)."""
    from equiroad import working_arrays
    from equiroad.analysis.integration import double_integrate
    from equiroad.methods.kalman import smoother

    rng = np.random.default_rng(4)
    t, h = road_excitation(20.0, 30.0, 500.0, gd_of_class("C"), seed=3)
    accel = equiroad.simulate(h, 500.0).accel_unsprung + 0.01 * rng.standard_normal(t.size)
    whole = equiroad.reconstruct(accel, 500.0, method="kalman", level=level)
    monkeypatch.setattr(smoother, "BLOCK_ROWS", 1001)
    monkeypatch.setattr(smoother, "SERIES_MAPPED_FROM", 1000)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    blocks = equiroad.reconstruct(accel, 500.0, method="kalman", level=level)
    np.testing.assert_array_equal(blocks.excitation, whole.excitation)
    if level == "prior":
        np.testing.assert_array_equal(blocks.details["excitation_std"],
                                      whole.details["excitation_std"])  # fmt: skip
    np.testing.assert_array_equal(smoother._velocity(accel, 500.0),
                                  double_integrate(accel - np.mean(accel), 500.0)[1])  # fmt: skip
