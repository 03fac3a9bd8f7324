import numpy as np
import pytest

from equiroad.analysis.checks import check_sample_rate, check_signal
from equiroad.errors import InputError


def test_valid_signal_passes_unchanged():
    x = np.arange(10.0)
    out = check_signal(x, 100.0)
    assert out.dtype == np.float64 and np.array_equal(out, x)


@pytest.mark.parametrize("value", [np.inf, -np.inf, np.nan])
def test_non_finite_named_with_index(value):
    x = np.zeros(12)
    x[7] = value
    with pytest.raises(InputError, match="accel: sample 7"):
        check_signal(x, 100.0, "accel")


def test_rate_band_limit():
    assert check_sample_rate(50.0) == 50.0
    with pytest.raises(InputError, match=r"49\.9 Hz is too low"):
        check_sample_rate(49.9)
