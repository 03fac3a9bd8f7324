"""The sampled measurement (the car simulated 16x finer, every 16th sample kept) against
scipy's DOP853 on the continuous car: the oracle the compare tables rest on."""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import equiroad
from equiroad.analysis.excitations import event_excitation, event_profile, sine
from equiroad.studies.sampling import sampled_measurement

FS = 2000.0


def _continuous(h_and_rate, duration_s, model, max_step):
    a, b, c, d = model.state_space()

    def rhs(time, x):
        h, rate = h_and_rate(np.atleast_1d(time))
        return a @ x + b @ np.array([h[0], rate[0]])

    t = np.arange(round(duration_s * FS) + 1) / FS
    sol = solve_ivp(rhs, (0.0, duration_s), np.zeros(4), method="DOP853", t_eval=t,
                    rtol=1e-11, atol=1e-14, max_step=max_step)  # fmt: skip
    h, rate = h_and_rate(t)
    return sol.y.T @ c[0] + d[0, 0] * h + d[0, 1] * rate


@pytest.mark.slow
def test_a_kerb_sampled_as_the_continuous_car():
    """A 30 mm kerb, 50 mm edge, 20 m/s: the sharpest event compare has. Measured: the
    two agree to 7e-6 of the acceleration's peak; simulate at the measurement's own rate
    is off by 0.19 % of it (its straight lines between samples)."""
    model, speed, start = equiroad.QuarterCar.paper(), 20.0, 0.3

    def kerb(t):
        h, slope = event_profile("kerb", speed * (t - start), 0.03, 0.0, 0.05)
        return h, speed * slope

    exact = _continuous(kerb, 0.8, model, 2e-5)
    drive_over = partial(event_excitation, "kerb", 0.03, 0.0, speed, duration_s=0.8,
                         start_s=start, rounding_m=0.05)  # fmt: skip
    _, _, sampled = sampled_measurement(drive_over, FS, model)
    peak = np.max(np.abs(exact))
    assert np.max(np.abs(sampled - exact)) < 3e-5 * peak
    _, h_coarse, rate = drive_over(FS)
    coarse = equiroad.simulate(h_coarse, FS, model, excitation_rate=rate).accel_unsprung
    assert np.max(np.abs(coarse - exact)) > 1e-3 * peak  # the interpolation it avoids


def test_every_sample_is_a_fine_sample():
    _, h, accel = sampled_measurement(partial(sine, 0.003, 5.0, 1.0), FS, oversample=4)
    t_fine, h_fine, _ = sine(0.003, 5.0, 1.0, 4 * FS)
    assert h.size == accel.size == round(FS) + 1
    np.testing.assert_array_equal(h, h_fine[::4])
    assert t_fine[4] == pytest.approx(1 / FS)
