import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from equiroad.analysis.integration import double_integrate


def test_exact_for_linear_acceleration():
    fs = 100.0
    t = np.arange(500) / fs
    a = 0.3 + 2.0 * t  # linear: the integrals are exact polynomials
    z, v = double_integrate(a, fs)
    assert_allclose(v, 0.3 * t + t**2, rtol=1e-12, atol=1e-12)
    assert_allclose(z, 0.15 * t**2 + t**3 / 3, rtol=1e-12, atol=1e-12)


def test_sine_converges_to_analytic_at_second_order():
    w = 2 * np.pi * 3.0
    errors = []
    for fs in (1000.0, 2000.0):
        t = np.arange(int(2 * fs) + 1) / fs
        z, _ = double_integrate(-(w**2) * np.sin(w * t), fs)
        # from rest: z = sin(wt) - w t (the integration constant of the velocity)
        errors.append(np.max(np.abs(z - (np.sin(w * t) - w * t))))
    assert errors[1] < 1e-3
    assert_allclose(errors[0] / errors[1], 4.0, rtol=0.02)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), scale=st.floats(-10, 10))
def test_linear_in_the_input(seed, scale):
    rng = np.random.default_rng(seed)
    a1, a2 = rng.standard_normal((2, 64))
    z1, v1 = double_integrate(a1, 50.0)
    z2, v2 = double_integrate(a2, 50.0)
    z, v = double_integrate(scale * a1 + a2, 50.0)
    assert_allclose(z, scale * z1 + z2, atol=1e-9)
    assert_allclose(v, scale * v1 + v2, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(2, 5000), block=st.integers(1, 700), seed=st.integers(0, 2**16))
def test_the_double_integral_in_blocks_is_the_whole_ones_bit_for_bit(n, block, seed):
    """Each block's running sums continued from the last values: the same numbers as
    one pass, any length and block (a long record's loop inputs are made so)."""
    from equiroad.analysis.integration import double_integrate, double_integrate_into

    a = np.random.default_rng(seed).standard_normal(n)
    z, v = np.empty(n), np.empty(n)
    double_integrate_into(a, 250.0, z, v, block)
    whole = double_integrate(a, 250.0)
    np.testing.assert_array_equal(z, whole[0])
    np.testing.assert_array_equal(v, whole[1])
