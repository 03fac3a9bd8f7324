import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy import signal

from equiroad.analysis.excitations import sine
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar
from equiroad.models.simulate import simulate


@pytest.mark.parametrize("frequency_hz", [0.5, 1.0, 3.0, 8.5, 12.0, 20.0, 30.0])
def test_steady_state_sine_matches_analytic_response(vehicle, frequency_hz):
    fs = 5000.0
    amplitude = 0.003
    duration = 12.0
    t, h, hd = sine(amplitude, frequency_hz, duration, fs)
    out = simulate(h, fs, vehicle, excitation_rate=hd)
    response = vehicle.frequency_response(frequency_hz)
    steady = t > duration - 2.0
    w = 2 * np.pi * frequency_hz
    for name in RESPONSE_NAMES:
        expected = amplitude * np.abs(response[name]) * np.sin(w * t + np.angle(response[name]))
        got = getattr(out, name)
        scale = amplitude * np.abs(response[name])
        # amplitude and phase: the residual is below 0.1 % of the response amplitude
        assert np.max(np.abs(got[steady] - expected[steady])) < 1e-3 * scale, name


def test_matches_scipy_lsim_on_random_input(vehicle):
    rng = np.random.default_rng(7)
    fs = 500.0
    n = 4000
    h = signal.lfilter(*signal.butter(2, 25.0, fs=fs), rng.standard_normal(n)) * 0.01
    hd = np.gradient(h, 1 / fs)
    out = simulate(h, fs, vehicle, excitation_rate=hd)
    a, b, c, d = vehicle.state_space()
    t = np.arange(n) / fs
    _, y, _ = signal.lsim((a, b, c, d), np.column_stack([h, hd]), t)
    for j, name in enumerate(RESPONSE_NAMES):
        got = getattr(out, name)
        assert_allclose(got, y[:, j], rtol=0, atol=1e-9 * np.max(np.abs(y[:, j])))


def test_default_rate_is_central_difference():
    fs = 1000.0
    h = np.sin(np.arange(200) / 20) * 0.01
    a = simulate(h, fs)
    b = simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs, edge_order=2))
    assert_allclose(a.accel_unsprung, b.accel_unsprung, rtol=0, atol=1e-12)
    assert_allclose(a.excitation_rate, np.gradient(h, 1 / fs, edge_order=2))


@settings(max_examples=20, deadline=None)
@given(
    scale=st.floats(-5, 5).filter(lambda v: abs(v) > 1e-3),
    seed=st.integers(0, 2**16),
)
def test_linearity(scale, seed):
    rng = np.random.default_rng(seed)
    fs = 200.0
    h1, h2 = rng.standard_normal((2, 300)) * 1e-3
    r1, r2 = simulate(h1, fs), simulate(h2, fs)
    r = simulate(scale * h1 + h2, fs)
    for name in RESPONSE_NAMES:
        combined = scale * getattr(r1, name) + getattr(r2, name)
        assert_allclose(getattr(r, name), combined, rtol=1e-9, atol=1e-9 * np.max(np.abs(combined)))


def test_columns_are_the_stable_surface():
    out = simulate(np.zeros(10), 100.0, QuarterCar.paper())
    assert list(out.columns()) == ["time", *RESPONSE_NAMES]


def test_accel_only_equals_the_full_simulation():
    from equiroad.models.nonlinear import NonlinearQuarterCar
    from equiroad.models.simulate import simulate_accel_unsprung

    fs = 1000.0
    t = np.arange(5000) / fs
    h = 0.01 * np.sin(2 * np.pi * 1.7 * t) * np.clip(t, 0, 1)
    base = QuarterCar.paper()
    nonlinear = NonlinearQuarterCar(base, bump_stop_clearance=0.005, bump_stop_stiffness=2e5)
    for model in (base, nonlinear):
        full = simulate(h, fs, model).accel_unsprung
        assert_allclose(simulate_accel_unsprung(h, fs, model), full, rtol=0, atol=1e-12)


def test_blocked_propagation_equals_one_pass():
    """Records longer than a block: the block boundaries leave no trace."""
    from equiroad.models import simulate as simulate_module
    from equiroad.models.discretize import foh
    from equiroad.models.kernels import propagate_foh

    fs = 2000.0
    n = 3 * simulate_module._BLOCK + 17
    t = np.arange(n) / fs
    h = 0.004 * np.sin(2 * np.pi * 3.1 * t) + 0.001 * np.sin(2 * np.pi * 17.0 * t)
    model = QuarterCar.paper()
    a, b, c, d = model.state_space()
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    u = np.column_stack([h, np.gradient(h, 1.0 / fs, edge_order=2)])
    x = np.empty((n, 4))
    propagate_foh(phi, gam0, gam1, u, np.zeros(4), x)
    expected = x @ c.T + u @ d.T
    got = simulate(h, fs, model)
    for i, name in enumerate(RESPONSE_NAMES):
        assert_allclose(
            getattr(got, name), expected[:, i], rtol=0, atol=1e-12 * np.abs(expected[:, i]).max()
        )


def test_the_discrete_frequency_response_is_simulate_s():
    """An impulse through simulate, transformed, is discrete_frequency_response (to the
    truncation of a 16 s record), and both tend to the continuous response at low f."""
    from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar
    from equiroad.models.simulate import discrete_frequency_response, simulate

    car, fs, n, at = QuarterCar.paper(), 1000.0, 16384, 100
    h = np.zeros(n)
    h[at] = 1.0
    responses = simulate(h, fs, car)
    f = np.fft.rfftfreq(n, 1 / fs)
    pick = np.searchsorted(f, [0.5, 5.0, 50.0, 250.0, 450.0])
    exact = discrete_frequency_response(car, fs, f[pick])
    continuous = car.frequency_response(f[pick[:2]])
    for name in RESPONSE_NAMES:
        measured = np.fft.rfft(getattr(responses, name))[pick] * np.exp(
            2j * np.pi * f[pick] * at / fs
        )
        np.testing.assert_allclose(measured, exact[name], rtol=1e-4)
        np.testing.assert_allclose(exact[name][:2], continuous[name], rtol=1e-3)


@pytest.mark.parametrize("n", [2, 3, 1000, 3 * (1 << 16) + 7])
@pytest.mark.parametrize("given_rate", [False, True])
def test_the_responses_block_by_block_are_simulates(n, given_rate):
    """Blocks of 65 536 samples, h' by central differences a block at a time with one
    sample either side: the same numbers as the whole record's simulate, exactly."""
    from equiroad.models.quarter_car import RESPONSE_NAMES
    from equiroad.models.simulate import simulate_in_blocks

    fs = 1000.0
    rng = np.random.default_rng(n)
    h = np.cumsum(rng.standard_normal(n)) * 1e-4
    rate = np.gradient(h, 1 / fs) * 1.1 if given_rate else None
    whole = simulate(h, fs, excitation_rate=rate)
    parts = list(simulate_in_blocks(h, fs, excitation_rate=rate))
    y = np.concatenate([block for _, block in parts])
    assert [start for start, _ in parts] == sorted(start for start, _ in parts)
    for k, name in enumerate(RESPONSE_NAMES):
        assert np.array_equal(y[:, k], getattr(whole, name)), name


@pytest.mark.parametrize("n", [3, 1000, 2 * (1 << 16) + 5])
def test_a_model_from_data_block_by_block_is_simulates(n):
    """A model from data (its own order, one response mapped) in blocks: the same numbers
    as the whole record's simulate, exactly, and NaN for the responses it does not map."""
    from equiroad.models.quarter_car import RESPONSE_NAMES
    from equiroad.models.simulate import simulate_in_blocks
    from equiroad.models.state_space import StateSpaceModel

    model = StateSpaceModel(np.array([[-2.0, 1.0], [-30.0, -3.0]]), [0.0, 30.0], [[1.0, 0.2]],
                            [0.1], ("accel_sprung",), (0.5, 30.0), e=[0.01])  # fmt: skip
    h = np.cumsum(np.random.default_rng(n).standard_normal(n)) * 1e-4
    whole = simulate(h, 500.0, model)
    parts = list(simulate_in_blocks(h, 500.0, model))
    y = np.concatenate([block for _, block in parts])
    assert len(parts) == -(-n // (1 << 16))
    for k, name in enumerate(RESPONSE_NAMES):
        expected = getattr(whole, name)
        if name == "accel_sprung":
            assert np.array_equal(y[:, k], expected)
        else:
            assert np.isnan(y[:, k]).all() and np.isnan(expected).all(), name


def test_a_nonlinear_car_block_by_block_is_one_block():
    from equiroad.models.nonlinear import NonlinearQuarterCar
    from equiroad.models.simulate import simulate_in_blocks

    car = NonlinearQuarterCar(QuarterCar.paper(), bump_stop_clearance=0.005,
                              bump_stop_stiffness=2e5)  # fmt: skip
    h = 0.01 * np.sin(np.arange(500) / 50.0)
    parts = list(simulate_in_blocks(h, 500.0, car))
    assert len(parts) == 1 and np.array_equal(parts[0][1][:, 0],
                                              simulate(h, 500.0, car).accel_unsprung)  # fmt: skip


def test_the_virtual_rpc_kernels_old_spelling_warns_and_is_the_new_one():
    """The Virtual RPC kernels moved to methods.vrpc.kernels (issue 32): the old names
    still resolve, with a DeprecationWarning; an unknown name is still an error."""
    import pytest

    import equiroad.methods.vrpc.kernels as moved
    import equiroad.models.kernels as kernels

    with pytest.warns(DeprecationWarning, match="methods.vrpc.kernels"):
        assert kernels.vrpc_chunk is moved.vrpc_chunk
    with pytest.warns(DeprecationWarning):
        assert kernels.LANE_PHI == moved.LANE_PHI
    with pytest.raises(AttributeError):
        _ = kernels.no_such_kernel
