"""Virtual RPC on the whole car: the per-sample map against every internal step, the
quarter cars' own loop where the full car is them, a noise-free round trip, and what the
coupling does to stability (measured: nothing to the derivative gain's bound)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.errors import ReconstructionDiverged
from equiroad.methods.vrpc.kernels import MAP_MM, MAP_MN
from equiroad.methods.vrpc.lanes import _lane_params, sample_maps
from equiroad.methods.vrpc.loop import virtual_rpc
from equiroad.methods.vrpc.vehicle import (
    coupled_sample_map,
    loop_radius,
    spectral_radius,
    vehicle_vrpc,
)
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.vehicle_simulate import simulate_vehicle
from tests.methods.inverse.test_vehicle import _roads
from tests.models.test_vehicle import FRONT, REAR, _full, _half

FS = 500.0


def _accels(corners, n=1500, seed=0):
    rng = np.random.default_rng(seed)
    return {c: np.cumsum(rng.normal(size=n)) * 0.01 for c in corners}


@pytest.mark.parametrize("loop", ["explicit", "implicit"])
@pytest.mark.parametrize("make", [lambda: _full(bars=(8000.0, 3000.0)), _half],
                         ids=["full", "half"])  # fmt: skip
def test_the_sample_map_is_every_internal_step(make, loop):
    car = make()
    accels = _accels(car.corner_names)
    mapped = vehicle_vrpc(accels, FS, car, kd=0.1, dt=1e-4, loop=loop)
    stepped = vehicle_vrpc(accels, FS, car, kd=0.1, dt=1e-4, loop=loop, kernel="steps")
    for key, values in stepped.items():
        assert_allclose(mapped[key], values, rtol=0, atol=1e-8 * np.max(np.abs(values)),
                        err_msg=key)  # fmt: skip


def test_the_full_car_loop_is_the_quarter_cars_where_it_is_them():
    """Dynamic index one, no bars, the same measurement under both wheels of an axle:
    each wheel's loop is the quarter car's (measured: 3e-14 of the excitation)."""
    car = _full(dynamic_index=1.0)
    length, a = car.wheelbase, car.cg_to_front_axle
    loads = {"F": car.sprung_mass * (length - a) / length / 2,
             "R": car.sprung_mass * a / length / 2}  # fmt: skip
    axles = _accels("FR", n=2000, seed=4)
    accels = {c: axles[c[0]] for c in car.corner_names}
    coupled = vehicle_vrpc(accels, FS, car, kd=0.1, dt=1e-4)
    for corner in car.corner_names:
        quarter = QuarterCar(sprung_mass=loads[corner[0]],
                             **vars(FRONT if corner[0] == "F" else REAR))  # fmt: skip
        alone = virtual_rpc(accels[corner], FS, quarter, kd=0.1, dt=1e-4)
        assert_allclose(coupled[f"excitation_{corner}"], alone.excitation, rtol=0,
                        atol=1e-10 * np.max(np.abs(alone.excitation)))  # fmt: skip
        assert_allclose(coupled[f"accel_simulated_{corner}"], alone.accel_simulated, rtol=0,
                        atol=1e-9 * np.max(np.abs(alone.accel_simulated)))  # fmt: skip


def test_the_roads_come_back_through_the_coupled_loop():
    """Noise-free, from rest, kp = 25, kd = 0.1 at dt = 1e-5 s: within 1 % of each road's
    RMS after the loop's first second, and in 0.5-25 Hz (measured: 0.57-0.79 % and
    0.63-0.73 %). That is Virtual RPC's own tracking at these gains: the front quarter
    car's loop on its own simulated wheel reads 0.49 % and 0.66 %."""
    from equiroad.analysis.metrics import band_rms

    car = _full(bars=(8000.0, 3000.0))
    fs = 1000.0
    roads = _roads(car.corner_names, seconds=10.0, seed=2)
    responses = simulate_vehicle(roads, fs, car)
    estimate = vehicle_vrpc({c: responses[f"accel_unsprung_{c}"] for c in car.corner_names},
                            fs, car, kd=0.1)  # fmt: skip
    for corner, road in roads.items():
        error = estimate[f"excitation_{corner}"] - road
        assert np.sqrt(np.mean(error[1000:] ** 2)) < 1e-2 * np.sqrt(np.mean(road[1000:] ** 2))
        band = band_rms(error, fs, (0.5, 25.0), settle_s=1.0)
        assert band < 1e-2 * band_rms(road, fs, (0.5, 25.0), settle_s=1.0), corner


def _quarter_radius(car, gains, fs, dt):
    from equiroad.methods.vrpc.common import internal_steps_per_sample

    n_sub = internal_steps_per_sample(fs, dt)
    params = _lane_params([car], [gains], 1 / (fs * n_sub), fs, False)
    return spectral_radius(sample_maps(params, 1 / fs, n_sub, False)[0, MAP_MM:MAP_MN]
                           .reshape(7, 7))  # fmt: skip


def _largest_stable_kd(radius, low=0.001, high=1.0):
    for _ in range(40):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if radius(middle) < 1.0 else (low, middle)
    return low


def test_the_coupling_leaves_the_derivative_gains_bound_where_its_corners_have_it():
    """The explicit loop's kd is bounded by each wheel's m / c_t (the derivative reaching
    the tyre damper a step late). Measured at 1 kHz and dt = 1e-5 s: the coupled car's
    largest stable kd is 0.19855, its front quarter car's 0.19855 (m/c_t = 0.2) and its
    rear's 0.29721 (0.3); at the paper's gains the slowest mode decays by 0.99634 per
    sample coupled, 0.99643 for the front quarter car alone."""
    car = _full(bars=(8000.0, 3000.0))
    fs, dt = 1000.0, 1e-5
    coupled = _largest_stable_kd(lambda kd: loop_radius(car, (25.0, 0.0, kd), fs, dt))
    length, a = car.wheelbase, car.cg_to_front_axle
    front = QuarterCar(sprung_mass=car.sprung_mass * (length - a) / length / 2, **vars(FRONT))
    alone = _largest_stable_kd(lambda kd: _quarter_radius(front, (25.0, 0.0, kd), fs, dt))
    assert coupled == pytest.approx(alone, rel=1e-6)
    assert 0.19 < coupled < 0.2
    assert loop_radius(car, (25.0, 0.0, 0.194), fs, dt) < 1.0
    assert loop_radius(car, (25.0, 0.0, 0.194), fs, dt, loop="implicit") < 1.0
    assert loop_radius(car, (25.0, 0.0, 0.5), fs, dt, loop="implicit") < 1.0  # no bound


def test_an_unstable_loop_raises_naming_the_bound():
    car = _full()
    with pytest.raises(ReconstructionDiverged, match=r"smallest m/c_t = 0\.2"):
        vehicle_vrpc(_accels(car.corner_names), FS, car, kd=0.4, dt=1e-4)


def test_the_map_has_the_shapes_of_its_state_and_inputs():
    car = _full()
    m, n, c, d = coupled_sample_map(car, (25.0, 0.0, 0.194), FS, 1e-4)
    assert m.shape == (14 + 12, 14 + 12) and n.shape == (26, 16)
    assert c.shape == (8, 26) and d.shape == (8, 16)


@pytest.mark.parametrize("kind", ["accel_sprung", "suspension_deflection"])
def test_a_loop_per_corner_on_the_body_or_the_travel(kind):
    """Each corner's loop on the body over it or its travel: the sample map is every
    internal step. As the quarter car's other targets, the body's default gains are
    Table 2's halved until the loop is stable with twice them (6.25, 0, 0.0485, as for
    the quarter car); at them the loop follows the body's acceleration loosely (its
    error 0.38 of the body's RMS over this 3 s record): the body barely sees the road."""
    from equiroad.methods.vrpc.vehicle import _default_gains, tracked_rows

    car = _full(bars=(8000.0, 3000.0))
    roads = _roads(car.corner_names, seconds=3.0)
    fs = 1000.0
    responses = simulate_vehicle(roads, fs, car)
    measured = {c: responses[f"{kind}_{c}"] for c in car.corner_names}
    tracked = dict.fromkeys(car.corner_names, kind)
    mapped = vehicle_vrpc(measured, fs, car, dt=1e-4, tracked=tracked)
    stepped = vehicle_vrpc(measured, fs, car, dt=1e-4, tracked=tracked, kernel="steps")
    for corner in car.corner_names:
        assert_allclose(mapped[f"excitation_{corner}"], stepped[f"excitation_{corner}"],
                        rtol=1e-9, atol=1e-12)  # fmt: skip
    rows = tracked_rows(car, (kind,) * 4)
    assert rows.shape == (4, 7)
    if kind == "accel_sprung":
        gains = _default_gains((None, None, None), car, fs, 1e-5, "explicit", (kind,) * 4)
        assert_allclose(gains, (6.25, 0.0, 0.0485))
        simulated = mapped["accel_simulated_FL"]
        error = np.sqrt(np.mean((simulated - measured["FL"])[500:] ** 2))
        assert error < 0.5 * np.sqrt(np.mean(measured["FL"][500:] ** 2))


def test_vrpc_targets_must_be_one_per_corner():
    from equiroad.errors import InputError
    from equiroad.methods.vehicle_reconstruct import reconstruct_vehicle

    car = _full()
    data = {f"accel_unsprung_{c}": np.zeros(2000) for c in car.corner_names}
    data["body_FL"] = np.zeros(2000)
    with pytest.raises(InputError, match="a loop per corner on one response"):
        targets = ("body_FL", "accel_unsprung_FR", "accel_unsprung_RL", "accel_unsprung_RR")
        reconstruct_vehicle(data, 1000.0, car, "vrpc", targets)
    with pytest.raises(InputError, match="none at FL"):
        reconstruct_vehicle(data, 1000.0, car, "vrpc", ("accel_unsprung_FR",))


@pytest.mark.parametrize("tracked", [None, {"FL": "suspension_deflection", "RR": "accel_sprung"}],
                         ids=["wheels", "travel-and-body"])  # fmt: skip
def test_a_long_records_loops_on_working_files_are_the_same_numbers(monkeypatch, tracked):
    """The loops' inputs and outputs in tables a long record keeps on working files
    (four wheels of an hour: 1535 MB -> see docs/guide/long-records.md), written where
    they go and never concatenated or copied: the in-memory run's numbers bit for bit,
    and the first guesses copies, not views of the inputs' table."""
    from equiroad import working_arrays
    from equiroad.methods.vrpc import vehicle

    car = _full()
    accels = _accels(car.corner_names, n=4001)
    if tracked:
        accels["FL"] = accels["FL"] * 1e-3  # a travel (m)
    plain = vehicle_vrpc(accels, FS, car, tracked=tracked)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 16)
    monkeypatch.setattr(vehicle, "SERIES_MAPPED_FROM", 16)
    mapped = vehicle_vrpc(accels, FS, car, tracked=tracked)
    assert list(plain) == list(mapped)
    for name, values in plain.items():
        assert np.array_equal(mapped[name], values), name
        assert type(mapped[name]) is np.ndarray and mapped[name].flags.c_contiguous
        if name.startswith("preliminary"):  # its own n values, not the inputs' table's
            root = mapped[name]
            while isinstance(root.base, np.ndarray):
                root = root.base
            assert root.size == values.size, name
