"""The whole car's Kalman smoother: noise-free it is the inverse's equal; with noise
the coupled model and the body's accelerometers beat four quarter cars; the wheelbase
fusion keeps true roads and halves independent errors' variance."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.methods.kalman.smoother import kalman_smoother
from equiroad.methods.kalman.vehicle import (
    fuse_wheelbase_delay,
    vehicle_augmented_model,
    vehicle_kalman,
    vehicle_measurement_rows,
)
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.vehicle_simulate import simulate_vehicle
from equiroad.road.car_roads import vehicle_roads
from equiroad.road.iso8608 import gd_of_class
from tests.methods.inverse.test_vehicle import _roads
from tests.models.test_vehicle import _full, _half

FS = 1000.0
SPEED = 20.0


def _wheels(car):
    return [f"accel_unsprung_{c}" for c in car.corner_names]


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


@pytest.mark.parametrize("make", [lambda: _full(bars=(8000.0, 3000.0)), _half],
                         ids=["full", "half"])  # fmt: skip
def test_noise_free_the_roads_come_back_over_the_whole_record(make):
    """From rest, the wheels' accelerations only (level measured): within 0.1 % of each
    road's RMS over the whole record (measured 0.05 %, the inverse's own)."""
    car = make()
    roads = _roads(car.corner_names, seconds=15.0)
    responses = simulate_vehicle(roads, FS, car)
    out = vehicle_kalman({n: responses[n] for n in _wheels(car)}, FS, car, start="rest")
    assert out["parameters"]["level"] == "measured"
    for corner, road in roads.items():
        assert _rms(out[f"excitation_{corner}"] - road) < 1e-3 * _rms(road), corner


def test_the_measurement_rows_are_the_cars_outputs():
    """With no leak the augmented state [x, (h, h') per corner] gives C x + D [h, h']."""
    car = _full(bars=(8000.0, 3000.0))
    _, _, c, d = car.state_space()
    names = car.response_names()
    rows = vehicle_measurement_rows(car, names, alpha=0.0)
    rng = np.random.default_rng(0)
    x, h, hd = rng.normal(size=c.shape[1]), rng.normal(size=4), rng.normal(size=4)
    state = np.concatenate([x, np.column_stack([h, hd]).ravel()])
    assert_allclose(rows @ state, c @ x + d @ np.concatenate([h, hd]), rtol=1e-12, atol=1e-9)


def test_the_lateral_prior_correlates_each_axles_road_inputs_only():
    car = _full()
    _, shape = vehicle_augmented_model(car, 2 * np.pi * 60.0, lateral_correlation=0.4)
    rates = shape[np.ix_(range(15, 22, 2), range(15, 22, 2))]
    assert_allclose(rates, [[1, 0.4, 0, 0], [0.4, 1, 0, 0], [0, 0, 1, 0.4], [0, 0, 0.4, 1]])
    assert np.count_nonzero(shape) == 8


def _noisy_drive(car, seconds=60.0, lead=10.0, seed=1):
    roads = vehicle_roads(SPEED, seconds + lead, FS, gd_of_class("C"), car.track_front,
                          car.wheelbase, seed=seed)  # fmt: skip
    responses = simulate_vehicle(roads, FS, car)
    k0 = round(lead * FS)  # mid-drive: the car is moving when the record starts
    rng = np.random.default_rng(seed + 10)
    names = _wheels(car) + [a.name for a in car.accelerometers]
    measured = {}
    for name in names:
        x = responses[name][k0:]
        measured[name] = x + 0.01 * np.std(x) * rng.normal(size=x.size)
    return {c: r[k0:] for c, r in roads.items()}, measured


def _in_band(estimate, truth):
    return band_rms(estimate - truth, FS, (0.5, 25.0)) / band_rms(truth, FS, (0.5, 25.0))


def test_the_coupled_car_with_body_points_beats_four_quarter_cars():
    """Class C, 20 m/s, 1 % noise, mid-drive, 60 s: in band (0.5-25 Hz) the coupled
    smoother on four wheels and two body points has at most half the error of four
    quarter cars on their own wheels (measured: 0.19-0.27 times in compare's case)."""
    car = _full(bars=(8000.0, 3000.0))
    truth, measured = _noisy_drive(car)
    out = vehicle_kalman(measured, FS, car, noise="1%")
    length, a = car.wheelbase, car.cg_to_front_axle
    for corner in car.corner_names:
        load = car.sprung_mass * ((length - a) if corner[0] == "F" else a) / length / 2
        quarter = QuarterCar(sprung_mass=load, **vars(car.corners[corner]))
        alone = kalman_smoother(measured[f"accel_unsprung_{corner}"], FS, quarter, noise="1%")
        coupled = _in_band(out[f"excitation_{corner}"], truth[corner])
        assert coupled < 0.5 * _in_band(alone.excitation, truth[corner]), corner
    # its estimate of each measured channel is close to the measurement
    for name, values in measured.items():
        assert _rms(out["simulated"][name] - values) < 0.05 * _rms(values), name


def test_the_wheelbase_fusion_keeps_true_roads_and_halves_independent_errors():
    car = _full()
    truth, _ = _noisy_drive(car, seconds=30.0)
    kept = fuse_wheelbase_delay(truth, FS, car, SPEED)
    for corner, road in truth.items():  # the spline's fractional delay only
        assert _rms(kept[corner] - road) < 1e-4 * _rms(road), corner
    rng = np.random.default_rng(4)
    noisy = {c: r + 1e-3 * rng.normal(size=r.size) for c, r in truth.items()}
    fused = fuse_wheelbase_delay(noisy, FS, car, SPEED)
    middle = slice(round(2 * FS), -round(2 * FS))  # past the fades at the ends
    for corner, road in truth.items():
        ratio = _rms((fused[corner] - road)[middle]) / _rms((noisy[corner] - road)[middle])
        assert 0.65 < ratio < 0.76, corner  # 1 / sqrt(2) = 0.707


def test_the_speed_prior_lowers_the_coupled_error():
    car = _full(bars=(8000.0, 3000.0))
    truth, measured = _noisy_drive(car, seconds=40.0)
    plain = vehicle_kalman(measured, FS, car, noise="1%")
    fused = vehicle_kalman(measured, FS, car, noise="1%", speed_m_s=SPEED)
    before = np.mean([_in_band(plain[f"excitation_{c}"], truth[c]) for c in car.corner_names])
    after = np.mean([_in_band(fused[f"excitation_{c}"], truth[c]) for c in car.corner_names])
    assert after < 0.85 * before


@pytest.mark.parametrize("kwargs, field", [
    ({"lateral_correlation": 1.0}, "lateral_correlation"),
    ({"level": "guess"}, "level"),
    ({"speed_m_s": 0.0}, "speed_m_s"),
])  # fmt: skip
def test_bad_options_are_named(kwargs, field):
    car = _full()
    measured = {n: np.random.default_rng(0).normal(size=4000) for n in _wheels(car)}
    with pytest.raises(InputError) as info:
        vehicle_kalman(measured, FS, car, **kwargs)
    assert field in str(info.value)


def test_an_unknown_response_or_a_measured_level_without_the_wheels_is_refused():
    car = _full()
    noise = np.random.default_rng(0).normal(size=4000)
    with pytest.raises(InputError, match="unknown response 'accel_FL'"):
        vehicle_kalman({"accel_FL": noise}, FS, car)
    with pytest.raises(InputError, match="every wheel"):
        vehicle_kalman({"body_FL": noise}, FS, car, level="measured")


@pytest.mark.parametrize("level", ["measured", "prior"])
def test_the_kept_rows_are_the_smoothed_states_numbers(monkeypatch, level):
    """The smoother keeps the measured responses' rows (and each road's with the level
    from the prior), not the car's 22 states (as many copies of the record: 1270 MB for
    an hour of four wheels): the same numbers as the whole states' product to rounding,
    measured 6e-13 of the responses' peaks and 4e-11 of the roads' through the inverse."""
    from equiroad.methods.kalman import smoother, vehicle

    car = _full()
    _, measured = _noisy_drive(car, seconds=20.0)
    wheels = {name: measured[name] for name in _wheels(car)}
    kept = vehicle_kalman(wheels, FS, car, level=level)
    original = smoother.smooth_state_model

    def whole_states(*args, outputs=None, **kwargs):
        x, q, variance = original(*args, **kwargs)  # every state, then through the rows
        return x @ outputs.T, q, variance

    monkeypatch.setattr(vehicle, "smooth_state_model", whole_states)
    whole = vehicle_kalman(wheels, FS, car, level=level)
    for name, values in whole["simulated"].items():
        assert_allclose(kept["simulated"][name], values, rtol=0,
                        atol=1e-11 * np.max(np.abs(values)), err_msg=name)  # fmt: skip
    for key in (k for k in whole if k.startswith("excitation")):
        assert_allclose(kept[key], whole[key], rtol=0, atol=1e-9 * np.max(np.abs(whole[key])),
                        err_msg=key)  # fmt: skip
    assert kept["parameters"] == whole["parameters"]


@pytest.mark.parametrize("level", ["measured", "prior"])
def test_a_long_records_smoother_runs_in_blocks_on_working_files(monkeypatch, level):
    """A long record (forced: blocks of 3001 samples, working files from 1000 values):
    the measured rows C-ordered on a working table, each channel's variance summed a
    block at a time, the filter and the smoother over blocks with their state carried,
    the first guess's velocity a running sum over blocks: the in-memory numbers to
    rounding (the variances' sums are Chan's, not numpy's pairwise ones)."""
    from equiroad import working_arrays
    from equiroad.methods.kalman import smoother, vehicle

    car = _full()
    _, measured = _noisy_drive(car, seconds=20.0)
    wheels = {name: measured[name] for name in _wheels(car)}
    plain = vehicle_kalman(wheels, FS, car, level=level)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    for module in (smoother, vehicle):
        monkeypatch.setattr(module, "BLOCK_ROWS", 3001)
        monkeypatch.setattr(module, "SERIES_MAPPED_FROM", 1000)
    monkeypatch.setattr(vehicle, "_BLOCKWISE_FROM", 1000)
    long = vehicle_kalman(wheels, FS, car, level=level)
    for key in (k for k in plain if k.startswith("excitation")):
        assert_allclose(long[key], plain[key], rtol=0, atol=1e-9 * np.max(np.abs(plain[key])),
                        err_msg=key)  # fmt: skip
    for name, values in plain["simulated"].items():
        assert_allclose(long["simulated"][name], values, rtol=0,
                        atol=1e-9 * np.max(np.abs(values)), err_msg=name)  # fmt: skip
    assert long["parameters"]["q"] == pytest.approx(plain["parameters"]["q"], rel=1e-9)
