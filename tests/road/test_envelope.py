import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import optimize

from equiroad.errors import InputError
from equiroad.road.envelope import (
    MOVING_AVERAGE_CUTOFF,
    envelope_lowpass,
    envelope_moving_average,
)


@pytest.mark.parametrize("wavelength", [2.0, 0.8, 0.5])
def test_moving_average_is_a_sinc(wavelength):
    dx, length = 0.005, 0.25
    x = np.arange(0, 40.0, dx)
    z = np.sin(2 * np.pi * x / wavelength)
    out = envelope_moving_average(z, dx, length)
    inner = slice(200, -200)
    gain = np.max(np.abs(out[inner])) / np.max(np.abs(z[inner]))
    n = 1 / wavelength
    assert_allclose(gain, abs(np.sinc(n * (round(length / dx) * dx))), atol=0.01)


def test_lowpass_has_the_moving_average_cutoff():
    dx, length = 0.005, 0.25
    x = np.arange(0, 100.0, dx)
    cutoff = 0.4429 / length
    z = np.sin(2 * np.pi * cutoff * x)
    out = envelope_lowpass(z, dx, length)
    inner = slice(2000, -2000)
    assert_allclose(np.max(np.abs(out[inner])), 1 / np.sqrt(2), atol=0.01)
    # and the moving average itself, run on the same sine, is at -3 dB there too
    averaged = envelope_moving_average(z, dx, length)
    assert_allclose(np.max(np.abs(averaged[inner])), 1 / np.sqrt(2), atol=0.01)


def test_cutoff_constant_is_the_sinc_half_power_point():
    # independent of the module's constant: the root of sinc(x) = 1/sqrt(2)
    root = optimize.brentq(lambda x: np.sinc(x) - 1 / np.sqrt(2), 0.1, 0.9, xtol=1e-12)
    assert_allclose(MOVING_AVERAGE_CUTOFF, root, atol=1e-4)


def test_bad_length():
    with pytest.raises(InputError, match="contact length must be positive"):
        envelope_moving_average(np.zeros(10), 0.1, 0.0)


def test_the_moving_average_is_inverted_within_its_band():
    """0.5 and 2 cycles/m through a 0.25 m average (n L = 0.125, 0.5: responses 0.97 and
    0.64) come back within 2.4e-6 m of 10 mm (measured; the discrete average is not
    quite the continuous sinc); 4 cycles/m (n L = 1, the first zero) stays gone."""
    from equiroad.road.envelope import deenvelope_moving_average

    dx, length = 0.01, 0.25
    x = np.arange(0.0, 200.0, dx)
    z = 0.01 * np.sin(2 * np.pi * 0.5 * x) + 0.003 * np.sin(2 * np.pi * 2.0 * x)
    enveloped = envelope_moving_average(z + 0.002 * np.sin(2 * np.pi * 4.0 * x), dx, length)
    back = deenvelope_moving_average(enveloped, dx, length)
    inner = slice(1000, -1000)
    assert np.max(np.abs(enveloped - z)[inner]) > 1e-3
    np.testing.assert_allclose(back[inner], z[inner], atol=1e-5)
