"""The filter's Riccati equation: the doubling algorithm against scipy where scipy is
accurate, the problems scipy refuses solved all the same, and the likelihood search that
no longer ends in the wrong valley when a level cannot be evaluated."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import linalg

from equiroad.methods.kalman import smoother as kalman
from equiroad.methods.kalman.riccati import doubling_dare, filter_riccati, riccati_residual
from equiroad.models.quarter_car import QuarterCar

FS = 1000.0


def _problem(target: str, log_q: float, noise_rms: float):
    model = QuarterCar.paper()
    beta = 2 * np.pi * kalman.SHAPING_CORNER_HZ
    f, l_vec, _ = kalman.augmented_model(model, beta)
    hm = kalman.measurement_rows(model, (target,))
    phi, qd = kalman.discretise(f, np.outer(l_vec, l_vec), math.exp(log_q), 1 / FS)
    return phi, hm, qd, np.array([[noise_rms**2]])


@pytest.mark.parametrize("log_q", [-10.0, -4.0, 0.0, 4.0])
def test_doubling_agrees_with_scipy_where_scipy_is_accurate(log_q):
    phi, hm, qd, r = _problem("accel_unsprung", log_q, 0.05)
    expected = linalg.solve_discrete_are(phi.T, hm.T, qd, r)
    assert riccati_residual(expected, phi, hm, qd, r) < 1e-9  # the oracle is good here
    found = doubling_dare(phi, hm, qd, r)
    assert_allclose(found, expected, rtol=0, atol=1e-8 * np.max(np.abs(expected)))


@pytest.mark.parametrize("log_q", np.linspace(-8.0, 12.0, 41))
def test_suspension_travel_solved_at_every_level(log_q):
    """The travel target at 0.01 % noise: scipy's Schur method refused some of these
    levels on one machine (q = 0.07, 4.0, 10.8); every one is solved to 1e-6."""
    phi, hm, qd, r = _problem("suspension_deflection", log_q, 9.2e-5)
    p = filter_riccati(phi, hm, qd, r)
    assert riccati_residual(p, phi, hm, qd, r) < 1e-6
    assert_allclose(p, p.T, rtol=0, atol=0)
    assert np.min(np.linalg.eigvalsh(p)) > -1e-9 * np.max(np.abs(p))


def test_residual_judges_a_wrong_solution():
    phi, hm, qd, r = _problem("accel_unsprung", 0.0, 0.05)
    p = filter_riccati(phi, hm, qd, r)
    assert riccati_residual(p, phi, hm, qd, r) < 1e-9
    assert riccati_residual(1.01 * p, phi, hm, qd, r) > 1e-4
    assert riccati_residual(np.full_like(p, np.nan), phi, hm, qd, r) == math.inf


def test_no_solution_is_an_error():
    """An unstable mode the measurement cannot see has no stabilising solution."""
    phi = np.diag([1.5, 0.5])
    hm = np.array([[0.0, 1.0]])
    qd = np.eye(2)
    with pytest.raises(np.linalg.LinAlgError, match="no accurate solution"):
        filter_riccati(phi, hm, qd, np.eye(1))


def test_search_finds_the_deeper_valley_past_a_wall():
    """Two valleys, the deeper one behind unevaluable levels (1e300): the scan first."""
    calls = []

    def cost(x: float) -> float:
        calls.append(x)
        if 1.0 < x < 3.5:
            return 1e300
        return min((x + 6.0) ** 2 + 5.0, (x - 5.3) ** 2)

    found = kalman._likelihood_search(cost, 0.0)
    assert_allclose(found, 5.3, atol=2e-3)
    assert len(calls) < 40
