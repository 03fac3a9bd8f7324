import numpy as np
import pytest

import equiroad
from equiroad.analysis.excitations import fade_ends, sine
from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.methods.inverse.causal import model_inverse
from equiroad.methods.kalman.smoother import kalman_smoother, parse_noise
from equiroad.methods.rpc.iterative import iterative_rpc
from equiroad.road.iso8608 import gd_of_class, road_excitation
from equiroad.studies.compare import wiener_bound
from equiroad.studies.sampling import sampled_measurement


@pytest.fixture(scope="module")
def sines():
    fs = 5000.0
    out = {}
    for f in (1.0, 12.0, 25.0):
        # measured as a sensor samples the continuous car (the sine starts abruptly)
        t, h, accel = sampled_measurement(lambda rate, f=f: sine(0.003, f, 30.0, rate), fs)
        out[f] = (t, h, accel, fs)
    return out


@pytest.mark.parametrize("f", [1.0, 12.0, 25.0])
def test_inverse_rpc_kalman_reach_a_tenth_of_a_percent(sines, f):
    t, h, accel, fs = sines[f]
    window = (t >= 12.0) & (t <= 18.0)
    for rec in (
        model_inverse(accel, fs),
        iterative_rpc(accel, fs, update="frf"),  # the model update: see below
        # the smoother's own level, high-passed: right mid-record; the default takes the level
        # and ramp from the double integral, which an abrupt start from rest tilts at
        # 5 kHz (see test_continuous_oracle)
        kalman_smoother(accel, fs, noise=0.0, level="prior", highpass_hz=0.1, start="rest"),
    ):
        assert np.max(np.abs(rec.excitation - h)[window]) < 1e-3 * 0.003, rec.method


def test_rpc_history_and_convergence(sines):
    _, _, accel, fs = sines[12.0]
    rec = iterative_rpc(accel, fs, update="frf")
    history = rec.details["history"]
    assert rec.details["converged"] and history[-1]["rms_error_pct"] <= 0.02
    assert [e["iteration"] for e in history] == list(range(1, len(history) + 1))
    stuck = iterative_rpc(accel, fs, max_iterations=1, tolerance_pct=1e-9, update="frf")
    assert not stuck.details["converged"]
    assert "did not converge in 1 iterations" in stuck.details["message"]


def test_rpc_works_with_any_simulator():
    """A black-box simulator (simulate, which differs from the continuous car that made
    the measurement by its interpolation): the sine faded in from rest, as an abrupt start
    leaves a velocity error from the simulator's first steps, a ramp that no response
    shows (measured 0.065 % per second on the abrupt 12 Hz sine)."""
    fs = 5000.0

    def faded(rate):
        t, h, _ = sine(0.003, 12.0, 30.0, rate)
        h = fade_ends(t, h, 1.0)
        return t, h, np.gradient(h, t)

    t, h, accel = sampled_measurement(faded, fs)
    model = equiroad.QuarterCar.paper()

    def black_box(excitation):
        return equiroad.simulate(excitation, fs, model).accel_unsprung

    rec = iterative_rpc(accel, fs, simulator=black_box)
    window = (t >= 12.0) & (t <= 18.0)
    assert np.max(np.abs(rec.excitation - h)[window]) < 1e-3 * 0.003


def test_kalman_near_the_wiener_bound():
    fs, speed, gd = 1000.0, 20.0, gd_of_class("C")
    t, h = road_excitation(speed, 60.0, fs, gd, seed=4)
    h = h * (0.5 - 0.5 * np.cos(np.pi * np.clip(np.minimum(t, t[-1] - t), 0, 1)))
    clean = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    noise = 0.05 * np.std(clean)
    accel = clean + np.random.default_rng(1).standard_normal(clean.size) * noise
    rec = kalman_smoother(accel, fs, noise=noise)
    err = band_rms(rec.excitation - h, fs, settle_s=1.0)
    bound = wiener_bound(equiroad.QuarterCar.paper(), gd, speed, noise, fs)
    assert err / bound < 1.2  # compare's 4 seeds of 200 s: 1.05
    estimated = kalman_smoother(accel, fs)
    assert estimated.parameters["noise_estimated"]
    assert estimated.parameters["noise_rms"] == pytest.approx(noise, rel=0.2)


def _noisy_road(seconds, noise_pct, offset=0.0, drift=0.0, seed=4):
    fs, speed, gd = 1000.0, 20.0, gd_of_class("C")
    t, h = road_excitation(speed, seconds, fs, gd, seed=seed)
    h = h * (0.5 - 0.5 * np.cos(np.pi * np.clip(np.minimum(t, t[-1] - t), 0, 1)))
    clean = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    noise = noise_pct / 100 * np.std(clean)
    accel = clean + np.random.default_rng(1).standard_normal(clean.size) * noise
    return fs, speed, gd, h, accel + offset + drift * t, noise


def test_rpc_ignores_a_sensor_offset_and_drift():
    """The noise study's offset (0.05 m/s^2) and drift (0.002 m/s^3): before the error's
    line was taken off, the corrections integrated it into a parabola (54 % in band)."""
    fs, _, _, h, accel, _ = _noisy_road(30.0, 0.0, offset=0.05, drift=0.002)
    rec = iterative_rpc(accel, fs)
    clean = iterative_rpc(_noisy_road(30.0, 0.0)[4], fs)  # same road, no offset or drift
    err = band_rms(rec.excitation - h, fs, settle_s=1.0) / band_rms(h, fs, settle_s=1.0)
    err_clean = band_rms(clean.excitation - h, fs, settle_s=1.0) / band_rms(h, fs, settle_s=1.0)
    assert err_clean < 0.03, err_clean  # measured 1.9 %
    assert err < 0.08, (err, err_clean)


def test_rpc_near_the_wiener_bound_with_noise():
    """The mean of white noise over the record, integrated twice, was 'fixed' by the
    drive and overfitted the noise (1.74x the bound in compare, now 0.99x)."""
    fs, speed, gd, h, accel, noise = _noisy_road(60.0, 5.0)
    rec = iterative_rpc(accel, fs)
    err = band_rms(rec.excitation - h, fs, settle_s=1.0)
    bound = wiener_bound(equiroad.QuarterCar.paper(), gd, speed, noise, fs)
    assert err / bound < 1.2


def test_wiener_bound_falls_with_noise():
    model = equiroad.QuarterCar.paper()
    gd = 256e-6
    low, high = (wiener_bound(model, gd, 20.0, s, 1000.0) for s in (0.01, 0.1))
    assert 0 < low < high


@pytest.mark.parametrize(("text", "expected"), [("0.2", 0.2), ("10%", 0.1 * 2.0), (None, None)])
def test_parse_noise(text, expected):
    accel = np.full(10, 2.0)
    assert parse_noise(text, accel) == expected


def test_parse_noise_errors():
    with pytest.raises(InputError, match="noise: expected an RMS"):
        parse_noise("lots", np.ones(10))
    with pytest.raises(InputError, match="noise: must be a non-negative"):
        parse_noise("-1", np.ones(10))


def test_linear_only_methods_refuse_a_black_box():
    class BlackBox:
        pass

    for method in ("inverse", "kalman"):
        with pytest.raises(
            InputError,
            match=f"method '{method}' needs a linear model; for this model use: vrpc, rpc",
        ):
            equiroad.reconstruct(np.zeros(100), 1000.0, BlackBox(), method=method)


def test_rpc_corrected_by_the_model_judges_the_whole_record(sines):
    """update="model" (the default for a quarter car): the linear model's first drive is
    its exact causal inverse, so the whole record is right, its ends too (the FRF update
    tapers them to rest: 100 % there). On this 30 s record at 5 kHz that starts with
    h' != 0, measured from the continuous car, the error is at most 0.0052 % after 1 s
    (measured; against simulate's own interpolation it grew as a ramp to 0.18 %)."""
    t, h, accel, fs = sines[12.0]
    rec = iterative_rpc(accel, fs)
    assert rec.parameters["update"] == "model" and rec.details["converged"]
    assert "exact for the linear model" in rec.details["message"]
    judged = t >= 1.0
    assert np.max(np.abs(rec.excitation - h)[judged]) < 1e-4 * 0.003
    frf = iterative_rpc(accel, fs, update="frf")
    assert np.max(np.abs(frf.excitation - h)[judged]) > 0.5 * 0.003


def test_rpc_corrected_by_the_model_converges_on_a_nonlinear_car():
    """Bump stops 10 mm away: Newton steps with the linear part's inverse converge
    (measured 19 iterations, 0.075 % of the amplitude after 1 s); the FRF update diverged
    (57 %)."""
    from equiroad.analysis.excitations import fade_ends
    from equiroad.models.nonlinear import NonlinearQuarterCar

    fs = 2000.0
    t = np.arange(16001) / fs
    h = fade_ends(t, 0.02 * np.sin(2 * np.pi * 3 * t) + 0.005 * np.sin(2 * np.pi * 11 * t), 0.5)
    car = NonlinearQuarterCar(
        equiroad.QuarterCar.paper(), bump_stop_clearance=0.01, bump_stop_stiffness=2e5
    )
    accel = equiroad.simulate(h, fs, car, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    rec = iterative_rpc(accel, fs, car)
    assert rec.details["converged"] and rec.details["iterations"] > 1
    assert np.max(np.abs(rec.excitation - h)[t >= 1.0]) < 2e-3 * 0.025
    with pytest.raises(InputError, match="update: must be auto, model or frf"):
        iterative_rpc(accel, fs, car, update="guess")
