"""Measurements as a sensor samples the continuous car, for judging estimators.

``simulate`` is exact for inputs that are linear between samples. An estimator that
assumes the same of the measurement is then judged against its own assumption, and the
two interpolations' errors partly cancel: on a sine that starts abruptly from rest the
causal inverse looked 0.096 % right at 25 Hz and 10 kHz against ``simulate``, while
against the closed-form continuous response it was off by a ramp. Here the car is
simulated at ``oversample`` times the measurement's rate and every ``oversample``-th
sample kept: the continuous response, sampled without an anti-aliasing filter. At 16x
its error is second order in the fine step: on a kerb at 20 m/s (50 mm edge, 2 kHz) it
is within 7e-6 of the acceleration's peak of scipy's DOP853 solution, where simulate at
2 kHz is 0.19 % off (tests/studies/test_sampling.py); the inverse's error on that kerb
was 14.59 % from 16x, 14.63 % from 32x and 14.64 % from DOP853.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate

__all__ = ["OVERSAMPLE", "sampled_measurement"]

#: How much finer than the measurement the car is simulated.
OVERSAMPLE = 16


def sampled_measurement(
    excitation_at: Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]],
    fs: float,
    model: QuarterCar | None = None,
    oversample: int = OVERSAMPLE,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The wheel acceleration sampled at ``fs`` from a simulation ``oversample`` x finer.

    Parameters
    ----------
    excitation_at : callable
        ``excitation_at(rate_hz) -> (time, h, h')`` at that sample rate, on a grid from
        t = 0 whose every ``oversample``-th point is a measurement instant.
    fs : float
        The measurement's sample rate (Hz).
    model : QuarterCar, optional
        The car (Table 1 by default).
    oversample : int
        The simulation's rate over ``fs``.

    Returns
    -------
    time, h, accel : ndarray
        At ``fs``: time (s), the true excitation (m) and the wheel acceleration (m/s^2).
    """
    step = int(oversample)
    t, h, rate = excitation_at(fs * step)
    accel = simulate(h, fs * step, model, excitation_rate=rate).accel_unsprung
    return t[::step], h[::step], accel[::step]
