import numpy as np
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.excitations import fade_ends, sine
from equiroad.methods.rpc.iterative import iterative_rpc
from equiroad.models.protocol import LinearQuarterCarModel, VehicleModel, simulate_model
from equiroad.studies.sampling import sampled_measurement
from tests.conftest import paper_reconstruct


class UserQuarterCar:
    """A user's model in plain Python: semi-implicit Euler, no wheel_motion()."""

    def __init__(self, params):
        self.p = params
        self.reset()

    def reset(self):
        self.s = np.zeros(4)

    def _acc(self, h, hd):
        p = self.p
        zs, vs, zu, vu = self.s
        fs_ = p.suspension_stiffness * (zs - zu) + p.suspension_damping * (vs - vu)
        ft = p.tyre_stiffness * (h - zu) + p.tyre_damping * (hd - vu)
        return -fs_ / p.sprung_mass, (fs_ + ft) / p.unsprung_mass

    def accel_unsprung(self, h, hd):
        return self._acc(h, hd)[1]

    def step(self, h, hd, dt):
        a_s, a_u = self._acc(h, hd)
        self.s[1] += a_s * dt
        self.s[3] += a_u * dt
        self.s[0] += self.s[1] * dt
        self.s[2] += self.s[3] * dt

    def get_state(self):
        return self.s.copy()

    def set_state(self, state):
        self.s = np.array(state, float)


def test_protocol_is_recognised():
    assert isinstance(LinearQuarterCarModel(), VehicleModel)
    assert isinstance(UserQuarterCar(equiroad.QuarterCar.paper()), VehicleModel)


def test_linear_protocol_model_equals_the_compiled_loop():
    fs = 1000.0
    t = np.arange(1500) / fs
    measured = equiroad.simulate(0.003 * np.sin(2 * np.pi * 7 * t), fs).accel_unsprung
    compiled = paper_reconstruct(measured, fs, dt=1e-4)
    python = paper_reconstruct(measured, fs, LinearQuarterCarModel(), dt=1e-4)
    assert_allclose(python.excitation, compiled.excitation, rtol=0, atol=1e-12)
    assert python.parameters["error_integral"].startswith("exact")


def test_user_python_model_in_vrpc_and_rpc():
    fs = 1000.0

    def faded(rate):  # from rest: an abrupt start would leave a ramp (see test_fmu)
        t, h, _ = sine(0.003, 4.0, 19.999, rate)
        h = fade_ends(t, h, 1.0)
        return t, h, np.gradient(h, t)

    t, h, measured = sampled_measurement(faded, fs)
    user = UserQuarterCar(equiroad.QuarterCar.paper())
    simulated = simulate_model(user, h[:3000], fs, steps_per_sample=100)
    assert_allclose(simulated, measured[:3000], atol=2e-3 * np.max(np.abs(measured)))
    rec = paper_reconstruct(measured[:2000], fs, user, dt=1e-4)
    assert rec.parameters["error_integral"] == "numerical"
    compiled = paper_reconstruct(measured[:2000], fs, dt=1e-4)
    assert np.max(np.abs(rec.excitation - compiled.excitation)[500:]) < 0.02 * 0.003
    rpc = iterative_rpc(measured, fs, user, max_iterations=6, update="frf")
    window = (t > 6) & (t < 14)
    # RPC inverts the user's model, whose Euler steps (10 per sample) differ from the
    # exact model that made the measurement by 0.7 %: the estimate carries that
    assert np.max(np.abs(rpc.excitation - h)[window]) < 0.02 * 0.003
    # the default update: the causal inverse of a quarter car fitted to the user model's
    # FRF, over the whole record (measured: 2 iterations, 0.69 % in the window and after
    # 1 s, the user model's Euler error, as for the FRF update's 0.68 % in the window)
    model_update = iterative_rpc(measured, fs, user, max_iterations=6)
    assert model_update.details["converged"] and model_update.parameters["update"] == "model"
    assert np.max(np.abs(model_update.excitation - h)[t > 1]) < 0.01 * 0.003
    # and through reconstruct: a protocol model is not re-simulated (no crash, no figure)
    rec = equiroad.reconstruct(measured[:4000], fs, user, method="rpc", max_iterations=3)
    assert rec.method == "rpc"
