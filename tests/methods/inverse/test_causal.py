"""The causal inverse: the quarter car's inverse run forward in time, one compiled pass."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.inverse.causal import (
    causal_inverse,
    interpolation_corrected,
    inverse_state_space,
)
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate
from equiroad.studies.sampling import sampled_measurement

AMPLITUDE_M = 0.004


def _faded_sine(f_hz: float, fs: float, duration_s: float = 8.0):
    """A sine faded in and out over 0.5 s: the car starts and ends at rest."""
    t = np.arange(round(duration_s * fs) + 1) / fs
    return t, fade_ends(t, AMPLITUDE_M * np.sin(2 * np.pi * f_hz * t), 0.5)


@pytest.mark.parametrize("f_hz", [1.0, 2.0, 5.0, 12.0, 24.0])
def test_exact_over_the_whole_record_for_every_car(vehicle, f_hz):
    """Measured as a sensor samples the continuous car: at most 0.0008 % of the amplitude
    at 2 kHz, the worst of 1-24 Hz and three cars, every sample, the ends too. Against
    simulate's own interpolation of h and h' (its error, not the inverse's) 0.04 %."""
    fs = 2000.0

    def faded(rate):
        t, h = _faded_sine(f_hz, rate)
        return t, h, np.gradient(h, t)

    _, h, accel = sampled_measurement(faded, fs, vehicle)
    rec = causal_inverse(accel, fs, vehicle)
    assert np.max(np.abs(rec.excitation - h)) < 5e-5 * AMPLITUDE_M
    with_simulate = simulate(h, fs, vehicle, excitation_rate=np.gradient(h, 1 / fs))
    rec = causal_inverse(with_simulate.accel_unsprung, fs, vehicle)
    assert np.max(np.abs(rec.excitation - h)) < 1e-3 * AMPLITUDE_M


def test_the_interpolation_correction():
    """[-1, 14, -1] / 12 makes the straight lines between samples integrate like the
    sampled signal: the error of each step's integral falls from second to fourth order
    (here, 40 Hz at 1 kHz: from 0.53 % of the largest step integral to 0.006 %)."""
    fs, omega = 1000.0, 2 * np.pi * 40.0
    t = np.arange(1001) / fs
    x = np.cos(omega * t + 0.3)
    corrected = interpolation_corrected(x)
    assert corrected[0] == x[0] and corrected[-1] == x[-1]
    exact = np.diff(np.sin(omega * t + 0.3)) / omega

    def worst(y):
        steps = (y[1:] + y[:-1]) / (2 * fs)
        return np.max(np.abs(steps - exact)[1:-1]) / np.max(np.abs(exact))

    assert worst(x) > 5e-3 and worst(corrected) < 1e-4


def test_error_falls_as_the_square_of_the_step():
    """An interpolation error, not a model error: halving the step quarters it."""
    errors = []
    for fs in (1000.0, 2000.0, 4000.0):
        _, h = _faded_sine(12.0, fs)
        accel = simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
        errors.append(np.max(np.abs(causal_inverse(accel, fs).excitation - h)))
    assert_allclose(np.array(errors[:-1]) / np.array(errors[1:]), 4.0, rtol=0.15)


def test_no_tyre_damping_is_the_algebraic_case():
    car = QuarterCar(50.0, 400.0, 138200.0, 0.0, 19300.0, 2500.0)
    a, b = inverse_state_space(car)
    assert not np.any(a[4]) and b[4] == 0
    fs = 2000.0
    _, h = _faded_sine(5.0, fs)
    accel = simulate(h, fs, car, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    assert np.max(np.abs(causal_inverse(accel, fs, car).excitation - h)) < 1e-3 * AMPLITUDE_M


def test_a_one_second_record():
    fs = 2000.0
    _, h = _faded_sine(7.0, fs, duration_s=1.0)
    accel = simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    assert np.max(np.abs(causal_inverse(accel, fs).excitation - h)) < 1e-3 * AMPLITUDE_M


def test_its_inverse_is_the_model():
    """Re-simulating the estimate reproduces the measurement (to the interpolation)."""
    fs = 2000.0
    _, h = _faded_sine(10.0, fs)
    accel = simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    rec = causal_inverse(accel, fs)
    assert np.sqrt(np.mean((rec.accel_simulated - accel) ** 2)) < 2e-3 * np.std(accel)


@settings(max_examples=20, deadline=None)
@given(
    scale=st.floats(-10, 10, allow_nan=False),
    seed=st.integers(0, 2**16),
)
def test_linear_in_the_measurement(scale, seed):
    rng = np.random.default_rng(seed)
    a1, a2 = rng.standard_normal((2, 400))
    fs = 500.0
    combined = causal_inverse(a1 + scale * a2, fs).excitation
    parts = causal_inverse(a1, fs).excitation + scale * causal_inverse(a2, fs).excitation
    assert_allclose(combined, parts, rtol=1e-9, atol=1e-12 * (1 + abs(scale)))


def test_through_reconstruct_and_the_registry():
    fs = 2000.0
    _, h = _faded_sine(5.0, fs)
    accel = simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    as_it_is = Conditioning.as_measured()
    rec = equiroad.reconstruct(accel, fs, method="inverse", form="causal", conditioning=as_it_is)
    assert rec.parameters["form"] == "causal"
    assert_allclose(rec.excitation, causal_inverse(accel, fs).excitation)
    assert equiroad.reconstruct(accel, fs).parameters["form"] == "causal"  # the default
    with pytest.raises(equiroad.InputError, match="form: must be causal or spectral"):
        equiroad.reconstruct(accel, fs, method="inverse", form="magic")


def test_the_spectral_weights_are_refused_with_the_causal_form():
    accel = np.zeros(1000)
    for option in ({"pad_s": 2.0}, {"highpass_hz": 0.1}):
        with pytest.raises(equiroad.InputError, match="applies to the spectral form only"):
            equiroad.reconstruct(accel, 500.0, method="inverse", form="causal", **option)
    with pytest.raises(equiroad.InputError, match="lowpass_form: applies to the causal form"):
        equiroad.reconstruct(accel, 500.0, form="spectral", lowpass_form="causal")


@pytest.mark.parametrize("shape", ["zero-phase", "causal"])
def test_the_optional_lowpass(shape):
    """A 5 Hz sine with 40 Hz noise, the low-pass at 15 Hz: the noise in the estimate falls
    by more than 10x; the zero-phase form keeps the sine within 0.1 % at every sample,
    ends included (the causal form delays it)."""
    fs = 2000.0
    t, h = _faded_sine(5.0, fs)
    accel = simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    noise = fade_ends(t, 2.0 * np.sin(2 * np.pi * 40 * t), 0.5)
    as_it_is = Conditioning.as_measured()

    def run(a, **lowpass):
        return equiroad.reconstruct(a, fs, conditioning=as_it_is, **lowpass).excitation

    options = {"lowpass_hz": 15.0, "lowpass_form": shape}
    noise_in = np.std(run(accel + noise) - run(accel))
    noise_out = np.std(run(accel + noise, **options) - run(accel, **options))
    assert noise_out < 0.1 * noise_in
    if shape == "zero-phase":
        assert np.max(np.abs(run(accel, **options) - h)) < 1e-3 * AMPLITUDE_M


def test_the_cli_form_flag(tmp_path, capsys):
    import json

    from equiroad.cli.app import main
    from equiroad.io.csv import read_csv, write_csv

    fs = 2000.0
    t, h = _faded_sine(5.0, fs, duration_s=2.0)
    accel = simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    src = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": accel})
    out = tmp_path / "h.csv"
    args = ["reconstruct", str(src), "-o", str(out), "--method", "inverse", "--form", "causal",
            "--record", "from-rest", "--keep-mean"]  # fmt: skip
    assert main([*args, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["channels"][0]["parameters"]["form"] == "causal"
    as_read = read_csv(src).column("accel_unsprung")  # what the command saw (12 digits)
    expected = causal_inverse(as_read, fs).excitation
    assert_allclose(read_csv(out).column("excitation"), expected, rtol=1e-9, atol=1e-15)
    code = main(["reconstruct", str(src), "-o", str(tmp_path / "x.csv"), "--form", "causal",
                 "--method", "vrpc"])  # fmt: skip
    assert code == 2 and "--form: does not apply to method 'vrpc'" in capsys.readouterr().err


def test_an_event_edge_is_a_sampling_limit():
    """A 30 mm kerb with a 50 mm rounded edge at 20 m/s (2.5 ms), measured from the
    continuous car: the edge's acceleration is not linear between samples, and the
    velocity error it leaves grows into a ramp after it. The peak error falls as the step
    squared: measured 14.6 / 3.8 / 1.0 % of the height at 2 / 4 / 8 kHz (against
    simulate's own interpolation it looked 2.0 / 0.51 / 0.13 %)."""
    from equiroad.analysis.excitations import event_excitation
    from equiroad.studies.sampling import sampled_measurement

    errors = []
    for fs in (2000.0, 4000.0, 8000.0):
        _, h, accel = sampled_measurement(
            lambda rate: event_excitation("kerb", 0.03, 0.0, 20.0, rate, 4.0, rounding_m=0.05),
            fs,
        )
        rec = equiroad.reconstruct(accel, fs, conditioning=Conditioning(record="event"))
        errors.append(np.max(np.abs(rec.excitation - h)) / 0.03)
    assert_allclose(np.array(errors[:-1]) / np.array(errors[1:]), 4.0, rtol=0.1)
    assert errors[-1] < 0.012


@pytest.mark.parametrize("f_hz", [2.0, 5.0, 12.0, 24.0])
def test_the_spectral_form_against_the_causal_one(f_hz):
    """Mid-record (5-15 s of 20 s, 2 kHz, measured from the continuous car) the two forms
    agree to the spectral form's own error: it integrates the samples as straight lines,
    (w dt)^2 / 12 of the amplitude, and its weights and padding leave about 0.015 %
    (measured 0.015 / 0.0045 / 0.015 / 0.048 % at 2 / 5 / 12 / 24 Hz); the causal form is
    within 0.0002 % of the truth there."""
    fs = 2000.0

    def faded(rate):
        t = np.arange(round(20 * rate) + 1) / rate
        h = fade_ends(t, AMPLITUDE_M * np.sin(2 * np.pi * f_hz * t), 1.0)
        return t, h, np.gradient(h, t)

    t, h, accel = sampled_measurement(faded, fs)
    causal = causal_inverse(accel, fs).excitation
    spectral = equiroad.reconstruct(accel, fs, form="spectral",
                                    conditioning=Conditioning.as_measured()).excitation  # fmt: skip
    middle = (t > 5) & (t < 15)
    interpolation = (2 * np.pi * f_hz / fs) ** 2 / 12
    assert np.max(np.abs(spectral - causal)[middle]) < (1.2 * interpolation + 2e-4) * AMPLITUDE_M
    assert np.max(np.abs(causal - h)[middle]) < 5e-6 * AMPLITUDE_M
