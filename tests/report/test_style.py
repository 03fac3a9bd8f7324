"""Peak-preserving decimation of long records for plotting."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from equiroad.report.style import envelope

finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(arrays(float, st.integers(1, 20_000), elements=finite), st.integers(2, 500))
def test_envelope_keeps_the_extremes_and_the_order_of_time(x, bins):
    t = np.arange(x.size) * 0.001
    tt, xx = envelope(t, x, bins=bins)
    if x.size <= 2 * bins:
        assert tt is t and xx is x
        return
    assert xx.size == 2 * bins
    n = (x.size // bins) * bins  # the tail beyond whole bins is dropped
    assert xx.max() == x[:n].max() and xx.min() == x[:n].min()
    assert np.all(np.diff(tt) >= 0)
    # every point drawn is a sample of the record
    idx = np.rint(tt / 0.001).astype(int)
    assert np.array_equal(x[idx], xx)


def test_titles_carry_each_methods_own_settings():
    from equiroad.report.figures import method_title

    vrpc = {"kp": 25.0, "ki": 0.0, "kd": 0.194, "dt": 1e-5, "steps_per_sample": 100,
            "loop": "explicit", "highpass_hz": None}  # fmt: skip
    assert method_title("vrpc", vrpc) == "vrpc: kp=25, ki=0, kd=0.194, dt=1e-05, loop=explicit"
    kalman = {"noise_rms": 0.01, "shaping_corner_hz": 60.0, "highpass_hz": 0.1}
    title = method_title("kalman", kalman)
    assert "kp" not in title and "None" not in title and "shaping_corner_hz=60" in title
