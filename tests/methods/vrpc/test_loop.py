import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy import signal

import equiroad
from equiroad.analysis.excitations import sine
from equiroad.analysis.integration import double_integrate
from equiroad.errors import InputError, ReconstructionDiverged
from equiroad.methods.vrpc import loop as vrpc
from equiroad.methods.vrpc.loop import internal_steps_per_sample, virtual_rpc
from equiroad.methods.vrpc.response import (
    closed_loop_response,
    derivative_gain_bound,
    discrete_closed_loop_response,
    discrete_loop,
    spectral_radius,
)
from equiroad.models.quarter_car import QuarterCar
from tests.conftest import OTHER_VEHICLES, paper_reconstruct

GAIN_SETS = [(25.0, 0.0, 0.194), (10.0, 30.0, 0.05), (60.0, 5.0, 0.0)]


def _random_accel(n, fs, seed=0):
    rng = np.random.default_rng(seed)
    b, a = signal.butter(4, [0.5, 25.0], btype="band", fs=fs)
    return signal.lfilter(b, a, rng.standard_normal(n)) * 5.0


@pytest.mark.parametrize(("kp", "ki", "kd"), GAIN_SETS)
def test_kernel_is_the_documented_recurrence(vehicle, kp, ki, kd):
    # one internal step per sample: the kernel must equal the state-space form exactly
    fs = 10_000.0
    assert spectral_radius(vehicle, 1 / fs, kp, ki, kd) < 1.0
    accel = _random_accel(5000, fs)
    z_pre, v_pre = double_integrate(accel, fs)
    rec = virtual_rpc(accel, fs, vehicle, kp=kp, ki=ki, kd=kd, dt=1 / fs)
    a, b, c, d = discrete_loop(vehicle, 1 / fs, kp, ki, kd)
    _, y, _ = signal.dlsim((a, b, c, d, 1 / fs), np.column_stack([z_pre, v_pre, accel]))
    assert_allclose(rec.excitation, y[:, 0], rtol=0, atol=1e-10 * np.max(np.abs(y[:, 0])))
    assert_allclose(rec.accel_simulated, y[:, 1], rtol=0, atol=1e-10 * np.max(np.abs(y[:, 1])))


def test_interpolation_onto_internal_grid_is_linear():
    fs, n_sub = 500.0, 20
    accel = _random_accel(800, fs, seed=3)
    coarse = virtual_rpc(accel, fs, dt=1 / (fs * n_sub))
    fine_t = np.arange((accel.size - 1) * n_sub + 1) / (fs * n_sub)
    fine_accel = np.interp(fine_t, np.arange(accel.size) / fs, accel)
    fine = virtual_rpc(fine_accel, fs * n_sub, dt=1 / (fs * n_sub))
    scale = np.max(np.abs(fine.excitation))
    assert_allclose(coarse.excitation, fine.excitation[::n_sub], rtol=0, atol=1e-9 * scale)
    assert coarse.parameters["steps_per_sample"] == n_sub


@pytest.mark.parametrize(("kp", "ki", "kd"), GAIN_SETS)
def test_discrete_loop_tends_to_continuous_oracle(vehicle, kp, ki, kd):
    f = np.linspace(0.5, 30.0, 40)
    exact = closed_loop_response(vehicle, f, kp, ki, kd)
    gap_1 = np.max(np.abs(discrete_closed_loop_response(vehicle, f, kp, ki, kd, 1e-5) - exact))
    gap_2 = np.max(np.abs(discrete_closed_loop_response(vehicle, f, kp, ki, kd, 5e-6) - exact))
    assert gap_1 < 3e-3
    assert_allclose(gap_2 / gap_1, 0.5, atol=0.05)  # first order in the step


@pytest.mark.parametrize("frequency_hz", [0.5, 1.0, 2.5, 5.0, 9.0, 12.0, 18.0, 25.0, 30.0])
def test_steady_state_sine_matches_closed_loop_oracle(vehicle, frequency_hz):
    kp, ki, kd = 25.0, 0.0, 0.194
    fs, amplitude, duration = 10_000.0, 0.003, 10.0
    t, h, hd = sine(amplitude, frequency_hz, duration, fs)
    measured = equiroad.simulate(h, fs, vehicle, excitation_rate=hd).accel_unsprung
    rec = paper_reconstruct(measured, fs, vehicle, kp=kp, ki=ki, kd=kd)
    big_t = closed_loop_response(vehicle, frequency_hz, kp, ki, kd)
    w = 2 * np.pi * frequency_hz
    predicted = amplitude * np.abs(big_t) * np.sin(w * t + np.angle(big_t))
    steady = t >= duration - 2.0
    # the estimate follows T(jw) to 0.25 % of the amplitude (the loop's step, dt = 1e-5 s)
    assert np.max(np.abs(rec.excitation[steady] - predicted[steady])) < 2.5e-3 * amplitude
    max_error_pct = np.max(np.abs(rec.excitation[steady] - h[steady])) / amplitude * 100
    assert_allclose(max_error_pct, 100 * abs(1 - big_t), atol=0.25)


def test_oracle_with_integral_gain_in_time_domain():
    vehicle = OTHER_VEHICLES["suv"]
    kp, ki, kd, f = 10.0, 30.0, 0.05, 4.0
    fs, amplitude, duration = 5000.0, 0.005, 12.0
    t, h, hd = sine(amplitude, f, duration, fs)
    measured = equiroad.simulate(h, fs, vehicle, excitation_rate=hd).accel_unsprung
    rec = paper_reconstruct(measured, fs, vehicle, kp=kp, ki=ki, kd=kd)
    big_t = closed_loop_response(vehicle, f, kp, ki, kd)
    predicted = amplitude * np.abs(big_t) * np.sin(2 * np.pi * f * t + np.angle(big_t))
    steady = t >= duration - 2.0
    assert np.max(np.abs(rec.excitation[steady] - predicted[steady])) < 2.5e-3 * amplitude


@pytest.mark.parametrize("name", ["paper", "suv"])
def test_derivative_gain_bound_by_simulation(name):
    vehicle = QuarterCar.paper() if name == "paper" else OTHER_VEHICLES[name]
    bound = derivative_gain_bound(vehicle)
    fs = 1000.0
    accel = _random_accel(1000, fs)
    assert spectral_radius(vehicle, 1e-5, 25.0, 0.0, 0.9 * bound) < 1.0
    assert spectral_radius(vehicle, 1e-5, 25.0, 0.0, 1.02 * bound) > 1.0
    virtual_rpc(accel, fs, vehicle, kd=0.9 * bound)  # stable: returns
    with pytest.raises(ReconstructionDiverged) as info:
        virtual_rpc(accel, fs, vehicle, kd=1.02 * bound)
    err = info.value
    assert err.kd == pytest.approx(1.02 * bound)
    assert 0.0 <= err.time_s < accel.size / fs
    assert "kd=" in str(err) and "diverged at t =" in str(err)


def test_unstable_gains_never_return_nan():
    with pytest.raises(ReconstructionDiverged, match=r"kp=25, ki=0, kd=0\.5"):
        paper_reconstruct(_random_accel(500, 1000.0), 1000.0, kd=0.5)


def test_result_is_at_measured_samples_and_memory_scales_with_samples():
    fs = 1000.0
    accel = _random_accel(5000, fs)  # 5 s: 500 000 internal steps
    tracemalloc.start()
    rec = paper_reconstruct(accel, fs)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert rec.excitation.shape == accel.shape
    assert_allclose(rec.time, np.arange(accel.size) / fs)
    assert_allclose(rec.accel_measured, accel)
    # a few arrays of N samples, far from one value per internal step (4 MB)
    assert peak < 12 * accel.nbytes


def test_progress_and_chunking_do_not_change_the_result(monkeypatch):
    fs = 1000.0
    accel = _random_accel(3000, fs)
    whole = paper_reconstruct(accel, fs)
    monkeypatch.setattr(vrpc, "_STEPS_PER_CHUNK", 7 * 100)
    calls = []
    chunked = paper_reconstruct(accel, fs, progress=lambda done, total: calls.append(done))
    assert_allclose(chunked.excitation, whole.excitation, rtol=0, atol=0)
    assert calls == sorted(calls) and calls[-1] == accel.size and len(calls) > 10


@settings(max_examples=10, deadline=None)
@given(scale=st.floats(-3, 3).filter(lambda v: abs(v) > 1e-2), seed=st.integers(0, 1000))
def test_reconstruction_is_linear(scale, seed):
    fs = 500.0
    a1 = _random_accel(400, fs, seed)
    a2 = _random_accel(400, fs, seed + 1)
    r1 = virtual_rpc(a1, fs, dt=1e-4)
    r2 = virtual_rpc(a2, fs, dt=1e-4)
    r = virtual_rpc(scale * a1 + a2, fs, dt=1e-4)
    combined = scale * r1.excitation + r2.excitation
    assert_allclose(r.excitation, combined, rtol=0, atol=1e-9 * np.max(np.abs(combined)))


@pytest.mark.parametrize(
    ("fs", "dt", "expected"), [(1000.0, 1e-5, 100), (1024.0, 1e-5, 98), (1000.0, 1e-3, 1)]
)
def test_internal_step_divides_sample_interval(fs, dt, expected):
    n = internal_steps_per_sample(fs, dt)
    assert n == expected
    assert 1 / (fs * n) <= dt * (1 + 1e-12)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"accel": np.r_[np.zeros(20), np.nan]}, "sample 20 is nan"),
        ({"accel": np.zeros(5)}, "5 samples, at least 8"),
        ({"fs": 40.0}, "too low for the 0.5-25 Hz band"),
        ({"fs": -1.0}, "sample rate must be a positive number"),
        ({"dt": 0.0}, "dt: must be a number above 0, got 0.0"),
        ({"kp": float("nan")}, "kp: must be a finite number, got nan"),
        ({"method": "magic"}, "unknown method 'magic'; available: vrpc"),
        ({"accel": np.zeros((10, 2))}, r"has shape \(10, 2\): expected one column per target"),
    ],
)
def test_bad_input_is_a_clear_error(kwargs, message):
    args = {"accel": np.zeros(100), "fs": 1000.0} | kwargs
    with pytest.raises(InputError, match=message):
        paper_reconstruct(**args)
