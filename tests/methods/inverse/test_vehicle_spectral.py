"""The whole car's spectral inverse from any responses: noise-free on an ISO road
mid-drive, from the wheels or from body points and travels alone."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.methods.inverse.vehicle_spectral import (
    least_squares_inverse,
    vehicle_spectral_inverse,
)
from equiroad.methods.vehicle_reconstruct import reconstruct_vehicle
from equiroad.studies.whole_car import COMPARE_CAR, WHOLE_CAR_CASE, _drive

WHEELS = tuple(f"accel_unsprung_{c}" for c in COMPARE_CAR.corner_names)
TRAVELS = tuple(f"suspension_deflection_{c}" for c in COMPARE_CAR.corner_names)
BODY_AND_TRAVELS = ("body_FL", "body_RR", "seat", *TRAVELS)


@pytest.fixture(scope="module")
def drive():
    return _drive(dict(WHOLE_CAR_CASE), COMPARE_CAR, 40.0)


@pytest.mark.parametrize("targets", [WHEELS, BODY_AND_TRAVELS], ids=["wheels", "body-travels"])
def test_the_roads_come_back_from_any_responses(drive, targets):
    """Class C at 20 m/s, mid-drive, noise-free, conditioned as a mid-drive record: in
    0.5-25 Hz past 5 s of each end within 0.5 % of each road's RMS (measured 0.17-0.18
    %, the causal inverse 0.14-0.17 %); over the whole record the ends cost it (2-7 %)."""
    truth, responses = drive
    result = reconstruct_vehicle(responses, 1000.0, COMPARE_CAR, "inverse", targets)
    assert result.parameters["form"] == ("causal" if targets == WHEELS else "spectral")
    if targets == WHEELS:  # the spectral form on the wheels too
        result = reconstruct_vehicle(responses, 1000.0, COMPARE_CAR, "inverse", targets,
                                     form="spectral")  # fmt: skip
    middle = slice(5000, -5000)
    for corner, road in truth.items():
        error = band_rms((result.excitations[corner] - road)[middle], 1000.0, (0.5, 25.0))
        assert error < 5e-3 * band_rms(road[middle], 1000.0, (0.5, 25.0)), corner


def test_the_least_squares_inverse_inverts_a_well_conditioned_car():
    f = np.array([0.5, 2.0, 12.0])
    response = COMPARE_CAR.frequency_response(f)
    frf = np.stack([response[n] for n in WHEELS], axis=1)
    inverse = least_squares_inverse(frf, None, np.ones(4), 1e-6)
    product = np.einsum("fij,fjk->fik", inverse, frf)
    np.testing.assert_allclose(product, np.broadcast_to(np.eye(4), product.shape), atol=1e-5)


def test_bad_options_are_named(drive):
    _, responses = drive
    short = {n: responses[n][:5000] for n in (*WHEELS, "body_FL")}
    with pytest.raises(InputError, match="regularisation"):
        vehicle_spectral_inverse(short, 1000.0, COMPARE_CAR, regularisation=0.0)
    with pytest.raises(InputError, match="form"):
        reconstruct_vehicle(short, 1000.0, COMPARE_CAR, "inverse", WHEELS, form="fast")
    with pytest.raises(InputError, match="form=spectral takes any targets"):
        reconstruct_vehicle(short, 1000.0, COMPARE_CAR, "inverse", (*WHEELS[:3], "body_FL"),
                            form="causal")  # fmt: skip


def test_the_whole_cars_evidence_rests_on_its_held_out_responses(drive):
    """The wheels as targets, the body points and travels held out: the right car is
    checked by them, a car with half the suspension damping is suspect; with nothing
    held out the verdict is unchecked."""
    from dataclasses import replace

    _, responses = drive
    held = (*WHEELS, "body_FL", "seat")
    wanted = {n: responses[n] for n in held}
    right = reconstruct_vehicle(wanted, 1000.0, COMPARE_CAR, "inverse", WHEELS)
    assert right.summary()["evidence"]["verdict"] == "checked"
    soft = replace(COMPARE_CAR, corners={
        name: replace(c, suspension_damping=0.5 * c.suspension_damping)
        for name, c in COMPARE_CAR.corners.items()})  # fmt: skip
    wrong = reconstruct_vehicle(wanted, 1000.0, soft, "inverse", WHEELS)
    assert wrong.evidence().verdict == "suspect"
    alone = reconstruct_vehicle({n: responses[n] for n in WHEELS}, 1000.0, COMPARE_CAR,
                                "inverse", WHEELS)  # fmt: skip
    # the wheels alone: each corner's resonance check (tests/methods/test_vehicle_verdict.py)
    assert alone.evidence().verdict == "checked"
    assert all("resonance" in c.name for c in alone.evidence().checks if c.tests_model)
    short = {n: responses[n][:5000] for n in WHEELS}
    brief = reconstruct_vehicle(short, 1000.0, COMPARE_CAR, "inverse", WHEELS)
    assert brief.evidence().verdict == "unchecked"
