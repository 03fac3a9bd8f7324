"""Iterative MIMO RPC on the whole car: the identified FRF matrix against the car's
own frequency response, the causal-inverse update exact over the whole record, and the
rig's FRF update from the wheels, or from body, travel and force channels alone."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.methods.rpc.vehicle import identify_vehicle_frf, vehicle_rpc
from equiroad.models.vehicle_simulate import simulate_vehicle
from tests.methods.inverse.test_vehicle import _roads
from tests.models.test_vehicle import _full

FS = 1000.0
WHEELS = tuple(f"accel_unsprung_{c}" for c in ("FL", "FR", "RL", "RR"))


@pytest.fixture(scope="module")
def drive():
    car = _full(bars=(8000.0, 3000.0))
    roads = _roads(car.corner_names, seconds=30.0)
    return car, roads, simulate_vehicle(roads, FS, car)


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def test_the_identified_frf_matrix_is_the_cars_frequency_response(drive):
    """From four uncorrelated random drives at once, against the second-order
    equations' response: in 0.5-20 Hz within 2 % of each response's largest for the
    wheel and the tyre force, 6 % for the body and a travel (measured 0.6, 0.6, 4.1,
    4.1 %: the low bins, where the body's response is largest), with a multiple
    coherence near one."""
    car = drive[0]
    names = ("accel_unsprung_FL", "body_FL", "suspension_deflection_RR", "tyre_force_FR")
    f, frf, coherence = identify_vehicle_frf(car, FS, names)
    band = (f > 0.5) & (f < 20.0)
    expected = car.frequency_response(f[band])
    for k, (name, tolerance) in enumerate(zip(names, (0.02, 0.06, 0.06, 0.02), strict=True)):
        reference = expected[name]
        if name.startswith("accel") or name == "body_FL":  # in the displacement domain
            reference = reference / ((2j * np.pi * f[band]) ** 2)[:, None]
        gap = np.max(np.abs(frf[band][:, k, :] - reference)) / np.max(np.abs(reference))
        assert gap < tolerance, name
        assert coherence[band][:, k].min() > 0.95, name


def test_the_causal_inverse_update_is_exact_over_the_whole_record(drive):
    car, roads, responses = drive
    out = vehicle_rpc({n: responses[n] for n in WHEELS}, FS, car)
    assert out["details"]["update"] == "model" and out["details"]["iterations"] == 1
    assert out["details"]["message"].startswith("exact for the linear car")
    for corner, road in roads.items():  # measured 0.05-0.07 %
        assert _rms(out[f"excitation_{corner}"] - road) < 1e-3 * _rms(road), corner


@pytest.mark.parametrize("targets", [
    WHEELS,
    ("body_FL", "seat", "suspension_deflection_FL", "suspension_deflection_RR",
     "tyre_force_FR", "tyre_force_RL"),
], ids=["wheels", "body-travel-force"])  # fmt: skip
def test_the_rigs_frf_update_converges_on_every_channel(drive, targets):
    """Noise-free: the iteration meets a 0.1 % tolerance (the default 0.02 %: from the
    wheels in 2 iterations; from the others 0.041 % after 20), and in 0.5-25 Hz, away
    from the tapered ends (5 s each), every road is within 0.1 % of its RMS (measured:
    from the wheels 0.008-0.014 %; from body, travels and forces without a wheel,
    0.002-0.008 %)."""
    car, roads, responses = drive
    out = vehicle_rpc({n: responses[n] for n in targets}, FS, car, update="frf",
                      tolerance_pct=0.1)  # fmt: skip
    assert out["details"]["converged"], out["details"]["message"]
    middle = slice(5000, -5000)
    for corner, road in roads.items():
        error = band_rms((out[f"excitation_{corner}"] - road)[middle], FS, (0.5, 25.0))
        assert error < 1e-3 * band_rms(road[middle], FS, (0.5, 25.0)), corner
    for name in targets:
        gap = (out["simulated"][name] - responses[name])[middle]
        # a static travel or load, from the roads' different levels, is beyond the
        # high-passed drive: the iteration judges the error less its line, as here
        gap -= np.polyval(np.polyfit(np.arange(gap.size), gap, 1), np.arange(gap.size))
        # the tolerance is the channels' RMS: one of six may have up to sqrt(6) times it
        assert _rms(gap) < 3e-3 * _rms(responses[name]), name


def test_fewer_responses_than_drives_is_the_least_norm_drive(drive):
    """Two body accelerometers for four roads: the roads are not determined, and the
    least-norm correction still matches both responses."""
    car, _, responses = drive
    targets = ("body_FL", "seat")
    out = vehicle_rpc({n: responses[n] for n in targets}, FS, car, update="frf",
                      max_iterations=8)  # fmt: skip
    middle = slice(5000, -5000)
    for name in targets:
        gap = out["simulated"][name] - responses[name]
        assert _rms(gap[middle]) < 0.01 * _rms(responses[name]), name


@pytest.mark.parametrize("kwargs, field", [
    ({"gain": 0.0}, "gain"), ({"update": "newton"}, "update"),
    ({"max_iterations": 0}, "max_iterations"), ({"regularisation": -1.0}, "regularisation"),
])  # fmt: skip
def test_bad_options_are_named(drive, kwargs, field):
    car, _, responses = drive
    with pytest.raises(InputError) as info:
        vehicle_rpc({n: responses[n][:4000] for n in WHEELS}, FS, car, **kwargs)
    assert field in str(info.value)


def test_the_model_update_needs_the_wheels(drive):
    car, _, responses = drive
    with pytest.raises(InputError, match="update=model"):
        vehicle_rpc({"body_FL": responses["body_FL"][:4000]}, FS, car, update="model")
