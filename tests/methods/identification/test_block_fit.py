"""Nonlinear least squares with the residual summed a block at a time, against scipy's
``least_squares`` on the whole residual."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import optimize

from equiroad.methods.identification.block_fit import least_squares_in_blocks

T = np.linspace(0.0, 10.0, 20_001)
TRUE = np.array([np.log(2.0), np.log(0.7), np.log(3.1)])


def _model(logs: np.ndarray) -> np.ndarray:
    """A damped sine: amplitude, decay rate and frequency, in logs."""
    amplitude, rate, omega = np.exp(logs)
    return amplitude * np.exp(-rate * T) * np.sin(omega * T)


MEASURED = _model(TRUE) + 0.01 * np.random.default_rng(0).standard_normal(T.size)


def _blocks(block: int):
    def residual_blocks(points):
        models = [_model(p) for p in points]  # a test's record: made whole, given in blocks
        for start in range(0, T.size, block):
            yield [m[start : start + block] - MEASURED[start : start + block] for m in models]

    return residual_blocks


LOWER, UPPER = np.log([0.1, 0.01, 0.5]), np.log([10.0, 5.0, 10.0])
START = np.log([1.0, 0.3, 2.9])


@pytest.mark.parametrize("block", [997, 20_001, 65_536])
def test_the_fit_is_scipys_in_any_blocks(block):
    scipy_fit = optimize.least_squares(lambda x: _model(x) - MEASURED, START,
                                       bounds=(LOWER, UPPER), x_scale="jac", xtol=1e-12,
                                       ftol=1e-12, gtol=1e-12)  # fmt: skip
    fit = least_squares_in_blocks(_blocks(block), START, LOWER, UPPER)
    assert_allclose(fit.x, scipy_fit.x, rtol=0, atol=1e-7)
    assert fit.cost == pytest.approx(float(np.sum(scipy_fit.fun**2)), rel=1e-9)
    assert fit.size == T.size
    assert list(fit.active_mask) == [0, 0, 0]
    # J^T J from the blocks' R, against scipy's Jacobian at its solution
    jtj = scipy_fit.jac.T @ scipy_fit.jac
    assert_allclose(fit.jacobian_r.T @ fit.jacobian_r, jtj, rtol=1e-5, atol=1e-6 * jtj.max())
    assert fit.passes < 30


def test_a_parameter_beyond_its_bound_ends_on_it_flagged():
    """The decay's true 0.7 /s above a bound of 0.5: held there, flagged +1 as scipy's
    active_mask flags it; the others fitted on."""
    upper = UPPER.copy()
    upper[1] = np.log(0.5)
    scipy_fit = optimize.least_squares(lambda x: _model(x) - MEASURED, START,
                                       bounds=(LOWER, upper), x_scale="jac")  # fmt: skip
    fit = least_squares_in_blocks(_blocks(5000), START, LOWER, upper)
    assert list(fit.active_mask) == list(scipy_fit.active_mask) == [0, 1, 0]
    assert fit.x[1] == upper[1]
    assert_allclose(fit.x, scipy_fit.x, rtol=0, atol=1e-5)


def test_a_residual_that_cannot_fall_stops_at_once():
    fit = least_squares_in_blocks(lambda points: iter([[np.ones(10) for _ in points]]),
                                  np.zeros(2), -np.ones(2), np.ones(2))  # fmt: skip
    assert fit.cost == pytest.approx(10.0, rel=1e-12) and fit.passes <= 2
    assert_allclose(fit.jacobian_r, 0.0)
