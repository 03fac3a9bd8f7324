import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.errors import InputError
from equiroad.road.envelope import envelope_lowpass, envelope_moving_average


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
    assert_allclose(abs(np.sinc(cutoff * length)), 1 / np.sqrt(2), atol=0.005)


def test_bad_length():
    with pytest.raises(InputError, match="contact length must be positive"):
        envelope_moving_average(np.zeros(10), 0.1, 0.0)
