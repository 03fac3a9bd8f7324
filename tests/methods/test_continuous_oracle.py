"""Every offline estimator against an oracle that is not equiroad's simulator.

The "measurement" here is the continuous quarter car integrated by scipy's DOP853 (tight
tolerances) for an analytic input, a 3 mm sine faded in and out over 0.5 s (the car
starts at rest), sampled at 2 kHz: no first-order hold anywhere, so what is left is the
estimators' own sampling error. Judged at every sample after the first second of 8 s
records, the last second included, for three cars. Measured (max over 1-25 Hz and the
three cars): inverse and rpc 0.051 % of the amplitude (at 25 Hz; 0.012 % at 12 Hz),
kalman 0.024 %.

A sine that starts abruptly from rest (h' jumps at t = 0) is a different matter: the
tyre damper's force steps, the wheel's first milliseconds are not linear between samples
and the velocity error that leaves grows into a ramp (6.6 % of a 25 Hz sine after 8 s at
2 kHz for the causal inverse on this oracle; compare's sines, simulated with our own
first-order hold, are abrupt and judged at 10 kHz).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import equiroad
from equiroad.methods.conditioning.steps import Conditioning

FS = 2000.0
DURATION_S = 8.0
AMPLITUDE_M = 0.003
FADE_S = 0.5


def _faded_sine(t: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """h and h' of the faded sine, analytically."""
    ramp = np.clip(np.minimum(t, DURATION_S - t) / FADE_S, 0.0, 1.0)
    gain = 0.5 - 0.5 * np.cos(np.pi * ramp)
    slope = 0.5 * np.pi / FADE_S * np.sin(np.pi * ramp)
    gain_rate = np.where(t < FADE_S, slope, np.where(t > DURATION_S - FADE_S, -slope, 0.0))
    wave, wave_rate = AMPLITUDE_M * np.sin(omega * t), AMPLITUDE_M * omega * np.cos(omega * t)
    return gain * wave, gain_rate * wave + gain * wave_rate


def _measured(car: equiroad.QuarterCar, f_hz: float):
    a, b, c, d = car.state_space()
    omega = 2 * np.pi * f_hz

    def rhs(time, x):
        h, rate = _faded_sine(np.asarray(time), omega)
        return a @ x + b @ np.array([h, rate])

    t = np.arange(round(DURATION_S * FS) + 1) / FS
    sol = solve_ivp(rhs, (0.0, DURATION_S), np.zeros(4), method="DOP853", t_eval=t,
                    rtol=1e-11, atol=1e-13, max_step=1 / (20 * f_hz))  # fmt: skip
    assert sol.success
    h, rate = _faded_sine(t, omega)
    return t, h, sol.y.T @ c[0] + d[0, 0] * h + d[0, 1] * rate


@pytest.mark.slow
@pytest.mark.parametrize(("method", "bound_pct"), [("inverse", 0.06), ("rpc", 0.06),
                                                   ("kalman", 0.04)])  # fmt: skip
def test_sines_against_a_continuous_solution(vehicle, method, bound_pct):
    options = {"noise": 0.0} if method == "kalman" else {}
    from_rest = Conditioning(record="from-rest")
    worst = 0.0
    for f_hz in (1.0, 5.0, 12.0, 25.0):
        t, h, accel = _measured(vehicle, f_hz)
        rec = equiroad.reconstruct(accel, FS, vehicle, method=method, conditioning=from_rest,
                                   **options)  # fmt: skip
        worst = max(worst, 100 * float(np.max(np.abs(rec.excitation - h)[t >= 1.0])) / AMPLITUDE_M)
    assert worst < bound_pct, worst
