import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

import equiroad
from equiroad.analysis.integration import double_integrate
from equiroad.analysis.metrics import band_rms
from equiroad.constants import SETTLE_S
from equiroad.methods.vrpc.loop import virtual_rpc
from equiroad.methods.vrpc.response import (
    closed_loop_response,
    derivative_gain_bound,
    discrete_closed_loop_response,
    discrete_loop,
    spectral_radius,
)
from equiroad.tuning import analytic_error, analytic_tune, default_training_case
from tests.conftest import OTHER_VEHICLES


@pytest.fixture(scope="module")
def case():
    # sampled at 4 kHz: at 1 kHz the sampled "measurement" itself (h' by differences,
    # linear interpolation) departs from G(jw) by more than the high-gain loop's error
    return default_training_case(duration_s=6.0, fs=4000.0, seed=5)


@pytest.mark.parametrize("gains", [(25.0, 0.0, 0.194), (60.0, 20.0, 0.1), (1000.0, 0.0, 2.0)])
def test_analytic_error_matches_simulation(case, gains):
    loop = "implicit" if gains[2] > 0.2 else "explicit"
    rec = virtual_rpc(case.accel, case.fs, kp=gains[0], ki=gains[1], kd=gains[2], loop=loop)
    simulated = band_rms(rec.excitation - case.excitation, case.fs, settle_s=SETTLE_S)
    model = equiroad.QuarterCar.paper()
    predicted = analytic_error(model, case, *gains, loop=loop)[0]
    # transients and the measurement's interpolation are not in the analytic figure
    assert_allclose(predicted, simulated, rtol=0.15)


def test_continuous_and_discrete_analytic_agree_at_paper_gains(case):
    model = equiroad.QuarterCar.paper()
    discrete = analytic_error(model, case, 25.0, 0.0, 0.194)[0]
    continuous = analytic_error(model, case, 25.0, 0.0, 0.194, dt=None)[0]
    assert_allclose(discrete, continuous, rtol=0.01)


def test_analytic_tune_beats_the_grid(case):
    result = analytic_tune(case, kp_range="1:91:4", ki_range="0:100:3", kd_range="0:0.2:3")
    summary = result.summary()
    assert summary["best"]["error"] <= summary["grid_best"]["error"] * (1 + 1e-12)
    margins = summary["margins"]
    assert margins["stable"] and margins["spectral_radius"] < 1
    assert margins["kd_over_bound"] < 1 and margins["phase_margin_deg"] > 0
    assert_allclose(result.simulated_error, result.error, rtol=0.15)


@pytest.mark.parametrize("name", ["paper", "city"])
def test_implicit_loop_is_the_documented_recurrence(name):
    model = equiroad.QuarterCar.paper() if name == "paper" else OTHER_VEHICLES[name]
    fs = 10_000.0
    rng = np.random.default_rng(2)
    accel = signal.lfilter(
        *signal.butter(2, [0.5, 25], btype="band", fs=fs), rng.standard_normal(4000)
    )
    kp, ki, kd = 200.0, 10.0, 3.0 * derivative_gain_bound(model)
    assert spectral_radius(model, 1 / fs, kp, ki, kd, "implicit") < 1
    assert spectral_radius(model, 1 / fs, kp, ki, kd, "explicit") > 1
    rec = virtual_rpc(accel, fs, model, kp=kp, ki=ki, kd=kd, dt=1 / fs, loop="implicit")
    z_pre, v_pre = double_integrate(accel, fs)
    a, b, c, d = discrete_loop(model, 1 / fs, kp, ki, kd, "implicit")
    _, y, _ = signal.dlsim((a, b, c, d, 1 / fs), np.column_stack([z_pre, v_pre, accel]))
    assert_allclose(rec.excitation, y[:, 0], rtol=0, atol=1e-10 * np.max(np.abs(y[:, 0])))


def test_implicit_loop_removes_the_kd_bound():
    model = OTHER_VEHICLES["suv"]
    fs = 1000.0
    accel = equiroad.simulate(
        0.003 * np.sin(2 * np.pi * 6 * np.arange(5000) / fs), fs, model
    ).accel_unsprung
    kd = 4 * derivative_gain_bound(model)
    with pytest.raises(equiroad.ReconstructionDiverged):
        virtual_rpc(accel, fs, model, kd=kd)
    rec = virtual_rpc(accel, fs, model, kd=kd, loop="implicit")
    assert np.all(np.isfinite(rec.excitation))
    f = np.linspace(0.5, 30, 30)
    gap = np.abs(
        discrete_closed_loop_response(model, f, 25, 0, kd, 1e-5, "implicit")
        - closed_loop_response(model, f, 25, 0, kd)
    )
    assert np.max(gap) < 5e-3
