import numpy as np
from numpy.testing import assert_allclose

from equiroad.analysis.excitations import linear_chirp, sine


def test_rates_are_derivatives():
    for t, h, hd in (sine(0.003, 5.0, 2.0, 5000.0), linear_chirp(0.003, 0.1, 30.0, 5.0, 5000.0)):
        assert_allclose(np.gradient(h, t)[2:-2], hd[2:-2], atol=2e-3 * np.max(np.abs(hd)))


def test_chirp_instantaneous_frequency():
    fs = 10_000.0
    t, h, _ = linear_chirp(1.0, 0.1, 30.0, 30.0, fs)
    # zero crossings half a period apart give the local frequency
    i = np.flatnonzero(np.diff(np.signbit(h)))
    crossings = t[i] - h[i] * (t[i + 1] - t[i]) / (h[i + 1] - h[i])
    mid = 0.5 * (crossings[1:] + crossings[:-1])
    local = 0.5 / np.diff(crossings)
    late = mid > 5
    assert_allclose(local[late], 0.1 + 29.9 / 30 * mid[late], rtol=2e-3)
