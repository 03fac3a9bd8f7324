"""The band a result trusts, read from the measurement, against the useful band that the
model and the road's class give (studies.bounds): two independent routes."""

from __future__ import annotations

import numpy as np
import pytest

import equiroad
from equiroad.methods.evidence.assessment import open_loop_responses
from equiroad.methods.evidence.band import trusted_band
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar
from equiroad.road.iso8608 import gd_of_class, road_excitation
from equiroad.studies.bounds import useful_band

FS = 1000.0
CAR = QuarterCar.paper()


@pytest.fixture(scope="module")
def responses():
    """60 s of class C at 20 m/s, mid-drive, noise-free."""
    _, h = road_excitation(20.0, 60.0, FS, gd_of_class("C"), seed=3)
    return dict(zip(RESPONSE_NAMES, open_loop_responses(h, FS, CAR, True, RESPONSE_NAMES),
                    strict=True))  # fmt: skip


@pytest.mark.parametrize("noise_pct", [1.0, 10.0])
@pytest.mark.parametrize(
    "targets",
    [("accel_unsprung",), ("accel_sprung",), ("suspension_deflection",), ("tyre_force",),
     ("accel_unsprung", "accel_sprung")],
)  # fmt: skip
def test_the_measured_band_is_the_model_s(responses, targets, noise_pct):
    """Edges within 0.06 Hz below and 5 % above of the model's (the
    road's band ends at 2.83 cycles/m, 56.6 Hz at 20 m/s; the travel's at 10 % noise at
    23.4 Hz, 24.0 Hz read from the data)."""
    rng = np.random.default_rng(7)
    sigma = [noise_pct / 100 * float(np.std(responses[n])) for n in targets]
    columns = [responses[n] + s * rng.standard_normal(responses[n].size)
               for n, s in zip(targets, sigma, strict=True)]  # fmt: skip
    band = trusted_band(columns, sigma, FS, low_cut_hz=0.2)
    expected = useful_band(CAR, targets, sigma, FS, gd_of_class("C"), 20.0, within_hz=(0.1, 450))
    assert band is not None and expected is not None
    assert band[0] == pytest.approx(max(expected[0], 0.2), abs=0.06)
    assert band[1] == pytest.approx(expected[1], rel=0.05)


def test_noise_above_the_signal_trusts_nothing(responses):
    y = responses["accel_sprung"]
    sigma = 100.0 * float(np.std(y))
    noisy = y + sigma * np.random.default_rng(1).standard_normal(y.size)
    assert trusted_band([noisy], [sigma], FS) is None


def test_every_result_states_its_band(responses):
    """The noise estimated from the spectral floor, as the estimators do."""
    y = responses["accel_unsprung"]
    noisy = y + 0.01 * np.std(y) * np.random.default_rng(2).standard_normal(y.size)
    rec = equiroad.reconstruct(noisy, FS)
    low, high = rec.details["trusted_band_hz"]
    assert 0.2 <= low < 0.5 and 50.0 < high < 60.0
    assert rec.details["trusted_band_noise_estimated"] is True
    assert "trusted_band_hz" in rec.summary()["details"]
