"""The whole car's causal inverse: a noise-free round trip through the simulation, and
the quarter cars' own inverse where the full car is two quarter cars (dynamic index
one, no bars, the same road under both wheels of an axle)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.errors import InputError
from equiroad.methods.inverse.causal import causal_inverse
from equiroad.methods.inverse.vehicle import vehicle_inverse
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.vehicle_simulate import simulate_vehicle
from tests.models.test_vehicle import FRONT, REAR, _full, _half

FS = 1000.0


def _roads(corners, seconds=20.0, seed=0):
    """Sums of sines from 0.7 to 31 Hz, faded in from rest."""
    t = np.arange(int(seconds * FS)) / FS
    rng = np.random.default_rng(seed)
    out = {}
    for corner in corners:
        h = sum(rng.uniform(0.5, 1.0) * 3e-3 / f * np.sin(2 * np.pi * f * t + rng.uniform(0, 6))
                for f in (0.7, 1.9, 4.3, 9.0, 17.0, 31.0))  # fmt: skip
        out[corner] = (h - h[0]) * np.minimum(t / 0.5, 1.0) ** 3
    return out


@pytest.mark.parametrize("make", [lambda: _full(bars=(8000.0, 3000.0)), _half],
                         ids=["full", "half"])  # fmt: skip
def test_the_roads_come_back_from_the_wheels_accelerations(make):
    """Noise-free, from rest: within 0.1 % of each road's RMS over the whole record
    (measured: 0.046-0.055 %; what is left is the simulation's own h' by differences
    and its accelerations not being straight between samples)."""
    car = make()
    roads = _roads(car.corner_names)
    responses = simulate_vehicle(roads, FS, car)
    estimate = vehicle_inverse({c: responses[f"accel_unsprung_{c}"] for c in car.corner_names},
                               FS, car)  # fmt: skip
    for corner, road in roads.items():
        error = estimate[f"excitation_{corner}"] - road
        assert np.sqrt(np.mean(error**2)) < 1e-3 * np.sqrt(np.mean(road**2)), corner


def test_the_full_car_inverse_is_the_quarter_cars_where_it_is_them():
    car = _full(dynamic_index=1.0)
    length, a = car.wheelbase, car.cg_to_front_axle
    loads = {"F": car.sprung_mass * (length - a) / length / 2,
             "R": car.sprung_mass * a / length / 2}  # fmt: skip
    rng = np.random.default_rng(3)
    axle_accel = {axle: np.cumsum(rng.normal(size=8000)) * 0.01 for axle in "FR"}
    accels = {c: axle_accel[c[0]] for c in car.corner_names}
    estimate = vehicle_inverse(accels, FS, car)
    for corner in car.corner_names:
        quarter = QuarterCar(sprung_mass=loads[corner[0]],
                             **vars(FRONT if corner[0] == "F" else REAR))  # fmt: skip
        alone = causal_inverse(accels[corner], FS, quarter).excitation
        assert_allclose(estimate[f"excitation_{corner}"], alone, rtol=0,
                        atol=1e-9 * np.max(np.abs(alone)))  # fmt: skip


def test_an_undamped_tyre_gives_its_road_algebraically():
    corners = {"F": dataclasses.replace(FRONT, tyre_damping=0.0), "R": REAR}
    car = dataclasses.replace(_half(), corners=corners)
    roads = _roads(car.corner_names, seconds=10.0, seed=1)
    responses = simulate_vehicle(roads, FS, car)
    estimate = vehicle_inverse({c: responses[f"accel_unsprung_{c}"] for c in car.corner_names},
                               FS, car)  # fmt: skip
    for corner, road in roads.items():
        error = estimate[f"excitation_{corner}"] - road
        assert np.sqrt(np.mean(error**2)) < 2e-3 * np.sqrt(np.mean(road**2)), corner


def test_every_corner_is_needed():
    with pytest.raises(InputError, match="no acceleration for 'RR'"):
        vehicle_inverse({c: np.zeros(500) for c in ("FL", "FR", "RL")}, FS, _full())


@pytest.mark.parametrize("n", [8, 9, 65_537, 65_538, 140_003])
def test_the_inverse_a_block_at_a_time_is_the_whole_records_bit_for_bit(n):
    """Its interpolation correction read a block at a time with a sample either side,
    and only the series asked for: the whole record's one kernel call, exactly."""
    from equiroad.methods.inverse.causal import interpolation_corrected
    from equiroad.methods.inverse.vehicle import vehicle_inverse_system
    from equiroad.models.discretize import foh
    from equiroad.models.kernels import propagate_foh_outputs

    car = _full(bars=(8000.0, 3000.0))
    rng = np.random.default_rng(n)
    accels = {c: rng.normal(size=n) for c in car.corner_names}
    columns = np.column_stack([accels[c] for c in car.corner_names])
    a, b, c, d, x_rest = vehicle_inverse_system(car)
    phi, gam0, gam1 = foh(a, b, 1.0 / FS)
    u = np.column_stack([interpolation_corrected(x) for x in columns.T])
    expected = np.empty((n, c.shape[0]))
    propagate_foh_outputs(phi, gam0, gam1, c, d, u, x_rest(columns[0]), expected)
    got = vehicle_inverse(accels, FS, car)
    nc = len(car.corner_names)
    for i, corner in enumerate(car.corner_names):
        for k, kind in enumerate(("excitation", "excitation_rate", "wheel")):
            assert_allclose(got[f"{kind}_{corner}"], expected[:, k * nc + i], rtol=0, atol=0)
    only = vehicle_inverse(accels, FS, car, outputs=("excitation",))
    assert sorted(only) == sorted(f"excitation_{c}" for c in car.corner_names)
    for name, values in only.items():
        assert_allclose(values, got[name], rtol=0, atol=0)
    with pytest.raises(InputError, match="outputs: must be among"):
        vehicle_inverse(accels, FS, car, outputs=("road",))
