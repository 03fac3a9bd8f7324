"""RIVA's own in-silico example (asmusskar/RIVA, Apache-2.0; vendored in tests/data):
the Golden Car's body acceleration at 10 m/s over 50 m of synthetic road events, and the
enveloped profile under it. Reconstructed from that body acceleration alone."""

from __future__ import annotations

import numpy as np
import pytest

import equiroad
from equiroad.methods.conditioning.steps import Conditioning
from tests.conftest import VENDORED_DATA

DATA = VENDORED_DATA / "riva-golden-car-synthetic" / "pid_control.csv"


@pytest.fixture(scope="module")
def riva():
    d = np.genfromtxt(DATA, delimiter=",", names=True)
    t = d["time_s"]
    profile = d["inpfilt_filtered_profile_m"] - d["inpfilt_filtered_profile_m"][0]
    return 1.0 / (t[1] - t[0]), profile, d["acceleration_sprung_m_per_s2"]


def test_the_golden_car_reproduces_riva_s_body_acceleration(riva):
    """SOURCE.md: correlation 0.99998 and RMS 3.290 against 3.291 m/s^2 (RIVA integrates
    with its own central differences)."""
    fs, profile, accel = riva
    sim = equiroad.simulate(profile, fs, equiroad.QuarterCar.golden_car()).accel_sprung
    assert np.corrcoef(sim, accel)[0, 1] > 0.9999
    assert np.std(sim) == pytest.approx(np.std(accel), rel=0.01)


def test_the_profile_from_the_body_acceleration_alone(riva):
    """kalman, target accel_sprung, the Golden Car, the record from rest, noise estimated.
    Measured: correlation 0.99998, RMS error 0.099 mm and largest 0.78 mm against a
    profile of 10.5 mm RMS and 149 mm peak to peak."""
    fs, profile, accel = riva
    rec = equiroad.reconstruct(accel, fs, equiroad.QuarterCar.golden_car(), target="accel_sprung",
                               conditioning=Conditioning(record="from-rest"))  # fmt: skip
    assert rec.method == "kalman"
    error = rec.excitation - profile
    assert np.corrcoef(rec.excitation, profile)[0, 1] > 0.9999
    assert np.sqrt(np.mean(error**2)) < 0.2e-3
    assert np.max(np.abs(error)) < 1.5e-3
