import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

import equiroad
from equiroad.constants import STANDARD_GRAVITY_M_S2 as GRAVITY
from equiroad.errors import ConfigError, InputError
from equiroad.io.model_file import load_model
from equiroad.models.nonlinear import NonlinearQuarterCar
from tests.conftest import paper_reconstruct

BASE = equiroad.QuarterCar.paper()
SPRING = ((-0.1, -2500.0), (0.0, 0.0), (0.05, 900.0), (0.1, 2600.0))
DAMPER = ((-1.0, -900.0), (0.0, 0.0), (1.0, 3000.0))
FULL = NonlinearQuarterCar(
    BASE, spring_table=SPRING, damper_table=DAMPER, bump_stop_clearance=0.01,
    bump_stop_stiffness=2e5, rebound_stop_clearance=0.012, rebound_stop_stiffness=3e5,
    tyre_lift_off=True,
)  # fmt: skip


def extrapolating_interp(x, table):
    xs, ys = (np.array(c, dtype=float) for c in zip(*table, strict=True))
    i = int(np.clip(np.searchsorted(xs, x) - 1, 0, xs.size - 2))
    return ys[i] + (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]) * (x - xs[i])


def reference_rhs(t, y, h_of_t, hd_of_t):
    """The equations of motion written again, independently, for solve_ivp."""
    zs, vs, zu, vu = y
    x, v = zs - zu, vs - vu
    fs_ = extrapolating_interp(x, SPRING)
    fd = extrapolating_interp(v, DAMPER)
    stop = 2e5 * max(-x - 0.01, 0.0) - 3e5 * max(x - 0.012, 0.0)
    ft = BASE.tyre_stiffness * (h_of_t(t) - zu) + BASE.tyre_damping * (hd_of_t(t) - vu)
    ft = max(ft, -(BASE.sprung_mass + BASE.unsprung_mass) * GRAVITY)
    return [
        vs,
        (-fs_ - fd + stop) / BASE.sprung_mass,
        vu,
        (fs_ + fd - stop + ft) / BASE.unsprung_mass,
    ]


def test_forward_simulation_matches_solve_ivp():
    fs = 2000.0
    t = np.arange(4000) / fs
    w = 2 * np.pi * 11.0
    h = 0.05 * np.sin(w * t) * np.minimum(t, 1.0)  # large enough to lift the wheel off
    hd = np.gradient(h, 1 / fs)
    out = equiroad.simulate(h, fs, FULL, excitation_rate=hd)
    assert np.min(out.tyre_force) == pytest.approx(
        -(BASE.sprung_mass + BASE.unsprung_mass) * GRAVITY
    )
    sol = solve_ivp(
        reference_rhs, (0, t[-1]), [0, 0, 0, 0], t_eval=t, max_step=2e-4, rtol=1e-8, atol=1e-10,
        args=(lambda s: np.interp(s, t, h), lambda s: np.interp(s, t, hd)),
    )  # fmt: skip
    deflection = sol.y[0] - sol.y[2]
    assert_allclose(out.suspension_deflection, deflection, atol=2e-3 * np.max(np.abs(deflection)))
    assert np.max(np.abs(deflection)) > 0.012  # the stops were reached


def test_linear_characteristics_reduce_to_the_linear_model():
    fs = 1000.0
    t = np.arange(3000) / fs
    h = 0.003 * np.sin(2 * np.pi * 5 * t)
    lin = equiroad.simulate(h, fs, BASE).accel_unsprung
    nl = equiroad.simulate(h, fs, NonlinearQuarterCar(BASE)).accel_unsprung
    assert_allclose(nl, lin, atol=1e-3 * np.max(np.abs(lin)))


@pytest.mark.parametrize("loop", ["explicit", "implicit"])
def test_virtual_rpc_through_the_nonlinear_model(loop):
    # measured at 10 kHz: at 1 kHz the stop impacts are under-resolved and the twice-
    # integrated measurement drifts (measured: 2 mm after 6 s, against 0.3 mm here)
    fs = 10_000.0
    t = np.arange(60_000) / fs
    h = 0.02 * np.sin(2 * np.pi * 3 * t) * np.minimum(t, 1.0)
    measured = equiroad.simulate(h, fs, FULL, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    kd = 0.6 if loop == "implicit" else 0.194
    rec = paper_reconstruct(measured, fs, FULL, kp=200, kd=kd, loop=loop)
    steady = t > 2.0
    # the same model in the loop: the estimate follows the truth closely
    assert np.max(np.abs(rec.excitation - h)[steady]) < 0.03 * 0.02
    linear = paper_reconstruct(measured, fs, BASE, kp=200, kd=kd, loop=loop)
    assert np.max(np.abs(linear.excitation - h)[steady]) > 3 * np.max(
        np.abs(rec.excitation - h)[steady]
    )


def test_model_file_nonlinear_table(tmp_path):
    path = tmp_path / "car.toml"
    path.write_text(
        "[quarter_car]\nunsprung_mass = 50\nsprung_mass = 400\ntyre_stiffness = 138200\n"
        "tyre_damping = 220\nsuspension_stiffness = 19300\nsuspension_damping = 2500\n"
        "[nonlinear]\nspring_polynomial = [19300.0, 0.0, 4.0e6]\n"
        "damper_table = [[-1.0, -900.0], [0.0, 0.0], [1.0, 3000.0]]\n"
        "bump_stop_clearance = 0.05\nbump_stop_stiffness = 2e5\ntyre_lift_off = true\n"
    )
    model = load_model(path)
    assert isinstance(model, NonlinearQuarterCar) and model.tyre_lift_off
    assert model.spring_polynomial == (19300.0, 0.0, 4.0e6)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("spring_table = [[0.1, 1.0], [0.0, 0.0]]\n", "strictly increasing"),
        ("spring_table = [[0.0, 1.0]]\n", "at least two"),
        ("stiffness = 1\n", "unknown key 'stiffness'"),
        ("bump_stop_clearance = -1\n", "bump_stop_clearance' must be a positive"),
        ("tyre_lift_off = 1\n", "tyre_lift_off' must be true or false"),
        ("spring_table = [[0.0, 0.0], [1.0, 1.0]]\nspring_polynomial = [1.0]\n", "not both"),
    ],
)
def test_bad_nonlinear_tables(tmp_path, extra, message):
    path = tmp_path / "car.toml"
    path.write_text(
        "[quarter_car]\nunsprung_mass = 50\nsprung_mass = 400\ntyre_stiffness = 138200\n"
        "tyre_damping = 220\nsuspension_stiffness = 19300\nsuspension_damping = 2500\n"
        "[nonlinear]\n" + extra
    )
    with pytest.raises(ConfigError, match=message) as info:
        load_model(path)
    assert "car.toml" in str(info.value) and "[nonlinear]" in str(info.value)


def test_linear_only_methods_refuse_the_nonlinear_model():
    with pytest.raises(
        InputError, match="method 'inverse' needs a linear model; for this model use: vrpc, rpc"
    ):
        paper_reconstruct(np.zeros(100), 1000.0, FULL, method="inverse")


def test_highpass_with_nonlinear_model_is_refused():
    with pytest.raises(InputError, match="highpass_hz: not supported with a nonlinear model"):
        paper_reconstruct(np.zeros(100), 1000.0, FULL, highpass_hz=0.3)
