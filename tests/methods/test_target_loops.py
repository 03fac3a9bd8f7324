"""Iterative RPC and Virtual RPC on other targets than the wheel acceleration: rpc on one
or several (noise-weighted), vrpc on one, the paper's black box."""

from __future__ import annotations

import numpy as np
import pytest

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.vrpc.targets import closed_loop_stable, target_coordinates, target_gains
from equiroad.models.nonlinear import NonlinearQuarterCar
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 1000.0
FROM_REST = Conditioning(record="from-rest")
BUMP_STOP = NonlinearQuarterCar(QuarterCar.paper(), bump_stop_clearance=0.01,
                                bump_stop_stiffness=2e5)  # fmt: skip


def _drive(model, seconds=30.0, noise=0.01):
    t, h = road_excitation(20.0, seconds, FS, gd_of_class("C"), seed=3)
    h = fade_ends(t, h)
    clean = equiroad.simulate(h, FS, model, excitation_rate=np.gradient(h, 1 / FS))
    rng = np.random.default_rng(0)
    measured = {}
    for name in RESPONSE_NAMES:
        y = getattr(clean, name)
        measured[name] = y + noise * np.std(y) * rng.standard_normal(y.size)
    return h, measured


def _in_band_mm(rec, h):
    return 1e3 * float(band_rms(rec.excitation - h, FS, band_hz=(0.5, 30.0), settle_s=2.0))


@pytest.fixture(scope="module")
def bump_drive():
    return _drive(BUMP_STOP)


@pytest.mark.parametrize(
    ("targets", "bound_mm"),
    [(("tyre_force",), 0.08), (("accel_sprung",), 0.1), (("accel_unsprung", "accel_sprung"), 0.1)],
)  # fmt: skip
def test_rpc_iterates_a_nonlinear_car_to_the_noise(bump_drive, targets, bound_mm):
    """Table 1 with a bump stop at 10 mm, class C at 20 m/s, 1 % noise: the linear part's
    inverse alone is 3.4-3.6 mm off in band; rpc iterates to the noise (measured 0.043,
    0.055, 0.053 mm) and stops there, by the discrepancy principle."""
    h, measured = bump_drive
    rec = equiroad.reconstruct(measured, FS, BUMP_STOP, "rpc", target=targets,
                               conditioning=FROM_REST, noise="1%")  # fmt: skip
    linear = equiroad.reconstruct(measured, FS, BUMP_STOP.base, "inverse", target=targets,
                                  conditioning=FROM_REST, noise="1%")  # fmt: skip
    assert _in_band_mm(rec, h) < bound_mm < _in_band_mm(linear, h) / 10
    details = rec.details
    assert details["iterations"] > 3 and not details["diverged"]
    assert details["history"][-1]["rms_error_pct"] < 1.5 * details["noise_floor_pct"]
    assert rec.parameters["targets"] == list(targets) and rec.parameters["gain"] == 0.5
    assert set(details["target_rms_error"]) == set(targets)


def test_rpc_on_the_linear_car_is_its_weighted_inverse():
    """For the linear car the first drive is the noise-weighted inverse: rpc stops there
    and equals the inverse up to the discrete responses it inverts."""
    h, measured = _drive(QuarterCar.paper(), seconds=20.0)
    targets = ("accel_unsprung", "accel_sprung")
    rpc = equiroad.reconstruct(measured, FS, None, "rpc", target=targets,
                               conditioning=FROM_REST, noise="1%")  # fmt: skip
    inverse = equiroad.reconstruct(measured, FS, None, "inverse", target=targets,
                                   conditioning=FROM_REST, noise="1%")  # fmt: skip
    assert rpc.details["iterations"] == 1 and "weighted inverse" in rpc.details["message"]
    assert _in_band_mm(rpc, h) == pytest.approx(_in_band_mm(inverse, h), rel=0.05)


def test_rpc_target_options_are_checked():
    accel = np.zeros(4000)
    with pytest.raises(
        InputError, match="update: is the wheel acceleration's on a quarter car only"
    ):
        equiroad.reconstruct(accel, FS, method="rpc", target="accel_sprung", update="frf")
    with pytest.raises(InputError, match="noise: weighs several targets"):
        equiroad.reconstruct(accel, FS, method="rpc", noise="1%")


def test_the_target_coordinates_are_an_exact_change_of_basis():
    """phi' = T phi T^-1 has phi's eigenvalues, and P'' from the new coordinates equals
    the combination of the two accelerations from the old ones."""
    car = QuarterCar.paper()
    a, b, c, d = car.state_space()
    from equiroad.models.discretize import zoh

    phi, gam = zoh(a, b, 1e-4)
    x = np.array([0.01, -0.2, 0.003, 0.5])
    u = np.array([0.004, 0.1])
    for target in ("accel_sprung", "tyre_force", "suspension_deflection"):
        phi_t, _, c_acc, d_acc = target_coordinates(phi, gam, c, d, car, target)
        assert_eig = np.sort_complex(np.linalg.eigvals(phi_t))
        np.testing.assert_allclose(assert_eig, np.sort_complex(np.linalg.eigvals(phi)),
                                   rtol=1e-10)  # fmt: skip
        big, small = car.sprung_mass, car.unsprung_mass
        wheel, body = c[0] @ x + d[0] @ u, c[1] @ x + d[1] @ u
        centre = (big * body + small * wheel) / (big + small)
        expected = {"accel_sprung": body, "tyre_force": centre,
                    "suspension_deflection": wheel - body}[target]  # fmt: skip
        basis_x = {"accel_sprung": [x[2], x[3], x[0], x[1]]}.get(target)
        if basis_x is None:
            p_body, p_wheel = (-1.0, 1.0) if target == "suspension_deflection" else (
                big / (big + small), small / (big + small))  # fmt: skip
            basis_x = [x[0], x[1], p_body * x[0] + p_wheel * x[2], p_body * x[1] + p_wheel * x[3]]
        np.testing.assert_allclose(c_acc @ np.array(basis_x) + d_acc @ u, expected, rtol=1e-10)


def test_the_default_gains_for_a_target():
    """Table 2's gains make the body's loop unstable (a pole at +1.4 1/s); halved twice
    the loop is stable with twice them. The wheel, tyre force and travel keep them."""
    car = QuarterCar.paper()
    assert not closed_loop_stable(car, "accel_sprung", 25.0, 0.0, 0.194)
    assert closed_loop_stable(car, "accel_sprung", 12.5, 0.0, 0.097)
    assert target_gains(car, "accel_sprung", 25.0, 0.0, 0.194) == ((6.25, 0.0, 0.0485), 2)
    for target in ("accel_unsprung", "tyre_force", "suspension_deflection"):
        assert target_gains(car, target, 25.0, 0.0, 0.194)[1] == 0


@pytest.mark.parametrize(
    ("target", "bound_mm"),
    [("accel_sprung", 6.0), ("tyre_force", 2.0), ("suspension_deflection", 1.3)],
)
def test_vrpc_tracks_one_target(target, bound_mm):
    """The paper's loop on another target, noise-free, class C at 20 m/s. Measured in band
    (wheel acceleration 0.27 mm): body 5.1 mm, tyre force 1.7 mm, travel 1.0 mm. What
    the loop tracks well is its own target: the tyre force's in-loop response is the
    measured one within 54 % (RMS), the body's 125 %: a stable loop on the body has a
    low gain, and the body barely sees the road above the wheel hop."""
    h, measured = _drive(QuarterCar.paper(), noise=0.0)
    rec = equiroad.reconstruct(measured[target], FS, None, "vrpc", target=target,
                               conditioning=FROM_REST)  # fmt: skip
    assert rec.target == target and rec.parameters["targets"] == [target]
    assert _in_band_mm(rec, h) < bound_mm
    gains_note = rec.parameters["gains_from"]
    assert ("halved 2 times" in gains_note) == (target == "accel_sprung")


def test_vrpc_targets_need_the_linear_car():
    with pytest.raises(InputError, match="tracks 'accel_sprung' for the linear quarter car only"):
        equiroad.reconstruct(np.zeros(2000), FS, BUMP_STOP, "vrpc", target="accel_sprung")
