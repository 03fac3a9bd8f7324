"""Evidence that can fail: the model's resonance in the road calls a grossly wrong model
suspect and a right one not; held-out channels judge the model; nothing that checks it
makes the verdict unchecked, said in words; the re-simulated error never decides."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.methods.verdict import (
    UNCHECKED_ADVICE,
    Check,
    Evidence,
    evidence_of,
    headline,
    held_out_checks,
)
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import CARS, gaussian_road, model_check_study, rates

FS = 1000.0
#: The issue's grossly wrong car for the passenger car (masses 30/250 kg for 42/395.5,
#: tyre 150 kN/m undamped for 240 kN/m and 150 N s/m, suspension 15 kN/m, 1000 N s/m).
WRONG = QuarterCar(30.0, 250.0, 150e3, 0.0, 15e3, 1000.0)


def _wheel(car, iso="C", speed=20.0, noise_pct=0.5, seed=3, duration=60.0):
    h = gaussian_road(speed, duration, FS, gd_of_class(iso), 2.0, seed)
    accel = simulate(h, FS, car, excitation_rate=np.gradient(h, 1 / FS)).accel_unsprung
    rng = np.random.default_rng(seed + 100)
    return h, accel + noise_pct / 100 * float(np.std(accel)) * rng.standard_normal(accel.size)


def test_the_issues_wrong_car_is_suspect_and_the_right_one_is_checked():
    car = CARS["passenger"]
    _, measured = _wheel(car)
    right = equiroad.reconstruct(measured, FS, model=car)
    wrong = equiroad.reconstruct(measured, FS, model=WRONG)
    assert right.evidence().verdict == "checked"
    assert abs(right.details["model_check"]["t"]) < 4
    assert wrong.evidence().verdict == "suspect"
    assert wrong.details["model_check"]["beta"] < -0.3
    assert wrong.details["model_check"]["t"] < -6
    # the re-simulated error cannot tell them apart: it is no evidence
    assert right.summary()["evidence"]["verdict"] == "checked"


@pytest.mark.slow
def test_no_false_alarm_on_right_models_and_gross_errors_caught():
    """A small matrix of the study (docs/guide gives the whole one)."""
    cases = model_check_study(classes="BD", speeds_m_s=(10.0, 30.0), noise_pcts=(0.5, 5.0),
                              wavinesses=(2.0,), duration_s=40.0, wrong=True)  # fmt: skip
    found = rates(cases)
    assert found["right"]["ran"] >= 20 and found["right"]["suspect_pct"] == 0.0
    ran = [c for c in cases if c.model == "suspension_damping x0.5"]
    assert sum(1 for c in ran if c.suspect) >= 0.9 * len(ran)
    ran = [c for c in cases if c.model == "unsprung_mass x2"]
    assert sum(1 for c in ran if c.suspect) >= 0.8 * len(ran)


def test_too_short_a_record_is_unchecked_in_words():
    _, measured = _wheel(CARS["paper"], duration=6.0)
    rec = equiroad.reconstruct(measured, FS)
    evidence = rec.evidence()
    assert evidence.verdict == "unchecked"
    assert "too short" in evidence.not_run[0]
    assert headline(evidence.as_dict()) == f"evidence: unchecked: {UNCHECKED_ADVICE}"
    assert rec.summary()["evidence"]["advice"] == UNCHECKED_ADVICE


def test_a_user_model_without_a_frequency_response_is_not_checked():
    from equiroad.methods.verdict import resonance_check

    figures, reason = resonance_check(np.zeros(100_000), np.zeros(100_000), FS, object())
    assert figures is None and "frequency response" in reason


def test_held_out_checks_hold_each_figure_to_its_limit():
    good = {"accel_sprung": {"in_band_error_pct": 4.0, "correlation": 0.99, "damage_ratio": 1.1}}
    bad = {"accel_sprung": {"in_band_error_pct": 45.9, "correlation": 0.91, "damage_ratio": 0.14}}
    assert all(c.passed for c in held_out_checks(good))
    failed = [c.name for c in held_out_checks(bad) if not c.passed]
    assert failed == ["held-out accel_sprung in-band error", "held-out accel_sprung damage ratio"]
    assert evidence_of({}, good).verdict == "checked"
    assert evidence_of({}, bad).verdict == "suspect"
    assert "in-band error 45.9 %" in headline(evidence_of({}, bad).as_dict())


def test_the_resimulated_error_never_decides():
    numerical = Check("re-simulated error", 0.1, "none", True, "numerics", "%", tests_model=False)
    assert Evidence((numerical,)).verdict == "unchecked"
    assert evidence_of({}, None, 0.144).verdict == "unchecked"
    failing = Check("beta", -0.4, "|beta| <= 0.12", False, "resonance")
    assert Evidence((numerical, failing)).verdict == "suspect"


def test_a_mass_scale_is_no_model_error_from_the_wheel():
    """Every parameter times two (the normalised car unchanged): the wheel's response is
    the same, and so is the check's figure. What the wheel cannot see, it cannot check."""
    car = CARS["passenger"]
    _, measured = _wheel(car)
    scaled = replace(car, **{p: 2 * getattr(car, p) for p in
                             ("unsprung_mass", "sprung_mass", "tyre_stiffness", "tyre_damping",
                              "suspension_stiffness", "suspension_damping")})  # fmt: skip
    one = equiroad.reconstruct(measured, FS, model=car).details["model_check"]["beta"]
    two = equiroad.reconstruct(measured, FS, model=scaled).details["model_check"]["beta"]
    assert_allclose(two, one, atol=1e-9)
