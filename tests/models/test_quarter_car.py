import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.errors import ConfigError
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar


def test_paper_is_table_1():
    qc = QuarterCar.paper()
    assert qc.to_dict() == {
        "unsprung_mass": 50.0,
        "sprung_mass": 400.0,
        "tyre_stiffness": 138200.0,
        "tyre_damping": 220.0,
        "suspension_stiffness": 19300.0,
        "suspension_damping": 2500.0,
    }


def test_state_space_matches_closed_form(vehicle):
    f = np.linspace(0.1, 40, 57)
    a, b, c, d = vehicle.state_space()
    expected = vehicle.frequency_response(f)
    for i, freq in enumerate(f):
        s = 2j * np.pi * freq
        x = np.linalg.solve(s * np.eye(4) - a, b @ np.array([1.0, s]))
        y = c @ x + d @ np.array([1.0, s])
        for j, name in enumerate(RESPONSE_NAMES):
            assert_allclose(y[j], expected[name][i], rtol=1e-9, atol=1e-12)


def test_static_limits():
    # at very low frequency the car follows the road: z_m = z_M = h, no tyre force
    r = QuarterCar.paper().frequency_response(1e-4)
    assert_allclose(r["unsprung_displacement"], 1.0, atol=1e-6)
    assert_allclose(r["sprung_displacement"], 1.0, atol=1e-6)
    assert_allclose(abs(r["tyre_force"]), 0.0, atol=1e-2)


def test_undamped_natural_frequencies_match_two_dof_formula(vehicle):
    undamped = QuarterCar.from_mapping(
        vehicle.to_dict() | {"tyre_damping": 0.0, "suspension_damping": 0.0}
    )
    m, big_m = vehicle.unsprung_mass, vehicle.sprung_mass
    km, k_big = vehicle.tyre_stiffness, vehicle.suspension_stiffness
    # m M w^4 - (m k_M + M (k_M + k_m)) w^2 + k_M k_m = 0
    w2 = np.roots([m * big_m, -(m * k_big + big_m * (k_big + km)), k_big * km])
    expected = np.sort(np.sqrt(w2.real)) / (2 * np.pi)
    assert_allclose(undamped.natural_frequencies_hz(), expected, rtol=1e-9)


def test_paper_car_damped_modes():
    body, wheel = QuarterCar.paper().natural_frequencies_hz()
    assert 0.9 < body < 1.2  # the usual ~1 Hz body bounce
    assert 7.0 < wheel < 8.0  # heavily damped wheel hop (undamped: 8.9 Hz)


def test_from_mapping_roundtrip():
    qc = QuarterCar.paper()
    assert QuarterCar.from_mapping(qc.to_dict()) == qc


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"tyre_damping": None}, "missing key 'tyre_damping'"),
        ({"wheel_mass": 40.0}, "unknown key 'wheel_mass'"),
        ({"sprung_mass": "heavy"}, "key 'sprung_mass' must be a number"),
        ({"sprung_mass": True}, "key 'sprung_mass' must be a number"),
        ({"unsprung_mass": 0.0}, "key 'unsprung_mass' must be positive"),
        ({"tyre_stiffness": -1.0}, "key 'tyre_stiffness' must be positive"),
        ({"suspension_damping": -5.0}, "key 'suspension_damping' must not be negative"),
        ({"suspension_stiffness": float("inf")}, "key 'suspension_stiffness' must be finite"),
    ],
)
def test_from_mapping_errors_name_the_key(change, message):
    table = QuarterCar.paper().to_dict()
    for key, value in change.items():
        if value is None:
            del table[key]
        else:
            table[key] = value
    with pytest.raises(ConfigError, match=message):
        QuarterCar.from_mapping(table, source="car.toml")


def test_zero_damping_is_allowed():
    table = QuarterCar.paper().to_dict() | {"tyre_damping": 0.0}
    assert QuarterCar.from_mapping(table).tyre_damping == 0.0
