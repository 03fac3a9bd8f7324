"""The whole car's check from the wheels alone: each corner's road carries a wrong
model's resonance (:class:`~equiroad.methods.vehicle_reconstruct.CornerView`), and a
right model's never fails it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from equiroad.methods.vehicle_reconstruct import CornerView, reconstruct_vehicle
from equiroad.models.vehicle import Corner
from equiroad.models.vehicle_simulate import simulate_vehicle
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import gaussian_road
from tests.models.test_vehicle import _full, _half

FS = 500.0


def _scaled(car, **factors):
    corners = {c: Corner(**{k: v * factors.get(k, 1.0) for k, v in vars(p).items()})
               for c, p in car.corners.items()}  # fmt: skip
    return dataclasses.replace(car, corners=corners)


def _wheels(car, road_class, speed, noise, waviness, seed):
    roads = {c: gaussian_road(speed, 60.0, FS, gd_of_class(road_class), waviness, seed + k)
             for k, c in enumerate(car.corner_names)}  # fmt: skip
    responses = simulate_vehicle(roads, FS, car)
    rng = np.random.default_rng(seed + 100)
    out = {}
    for c in car.corner_names:
        clean = responses[f"accel_unsprung_{c}"]
        out[f"accel_unsprung_{c}"] = clean + noise * np.std(clean) * rng.standard_normal(clean.size)
    return out


def test_a_corners_view_is_its_quarter_car_where_the_physics_reduces_to_it():
    """At dynamic index one the half car is two quarter cars carrying its axle loads, and
    the other axle does not move: a corner's view (its wheel's response to its own road,
    its natural frequencies) is that quarter car's."""
    car = _half(dynamic_index=1.0)
    view = CornerView(car, "F")
    quarter = car.quarter_cars()["F"]
    assert view.natural_frequencies_hz() == pytest.approx(quarter.natural_frequencies_hz(),
                                                           rel=1e-12)  # fmt: skip
    f = np.array([1.0, 10.0])
    expected = quarter.frequency_response(f)["accel_unsprung"]
    assert np.allclose(view.frequency_response(f)["accel_unsprung"], expected, rtol=1e-9)


CASES = [("B", 10.0, 0.005, 2.0, 1), ("C", 20.0, 0.02, 1.8, 2), ("D", 30.0, 0.05, 2.5, 3),
         ("C", 15.0, 0.01, 2.0, 4)]  # fmt: skip


@pytest.mark.parametrize("make", [lambda: _full(bars=(8000.0, 3000.0)), _half],
                         ids=["full", "half"])  # fmt: skip
def test_from_the_wheels_alone_a_wrong_car_is_suspect_and_a_right_one_never(make):
    """Classes B-D, 10-30 m/s, 0.5-5 % noise, waviness 1.8-2.5, 60 s at 500 Hz, the
    causal inverse. Measured: the right car's |t| at most 2.73 at any corner (|beta| up to
    0.20; checked every time); wheels twice as heavy beta -0.34 to -0.51 (t -4.65 to
    -8.2), half as heavy +0.38 to +1.33 (t +3.6 to +7.5), half the suspension damping
    -0.27 to -0.44 (t -6.1 to -14.4): suspect every time, most corners failing."""
    car = make()
    wrong = {"unsprung x2": _scaled(car, unsprung_mass=2.0),
             "unsprung x0.5": _scaled(car, unsprung_mass=0.5),
             "damping x0.5": _scaled(car, suspension_damping=0.5)}  # fmt: skip
    for case in CASES:
        wheels = _wheels(car, *case)
        right = reconstruct_vehicle(wheels, FS, car).evidence()
        assert right.verdict == "checked", (case, right.as_dict())
        resonance = [c for c in right.checks if "resonance" in c.name]
        assert len(resonance) == len(car.corner_names)
        assert all(c.passed for c in resonance), (case, right.as_dict())
        for name, model in wrong.items():
            got = reconstruct_vehicle(wheels, FS, model).evidence()
            assert got.verdict == "suspect", (case, name, got.as_dict())
