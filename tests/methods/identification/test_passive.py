"""The car identified from measurements: against simulated data with known parameters."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.errors import InputError
from equiroad.io.model_file import load_model
from equiroad.methods.identification.passive import IdentificationFailed, identify
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 1000.0
WHEEL_BODY = ("accel_unsprung", "accel_sprung")


def _run(car, noise_pct=0.0, seconds=120.0, names=WHEEL_BODY, seed=5):
    """Class C at 20 m/s from rest; each response with white noise of a share of its RMS."""
    t, h = road_excitation(20.0, seconds, FS, gd_of_class("C"), seed=1)
    h = fade_ends(t, h)
    r = equiroad.simulate(h, FS, car, excitation_rate=np.gradient(h, 1 / FS))
    rng = np.random.default_rng(seed)
    measured = {}
    for name in names:
        y = getattr(r, name)
        measured[name] = y + noise_pct / 100 * np.std(y) * rng.standard_normal(y.size)
    return t, h, measured


@pytest.mark.slow
def test_known_excitation_noise_free_every_car(vehicle):
    """Issue 14: every normalised parameter within 1 %; measured 0.000 % (the fit in the
    time domain after the frequency responses: those alone were off by 0.3-2 %)."""
    _, h, measured = _run(vehicle)
    result = identify(measured, FS, excitation=h)
    truth = vehicle.normalised()
    for key, value in truth.items():
        assert result.parameters[key] == pytest.approx(value, rel=0.01), key
    assert result.fitted == ["k1", "k2", "c", "u", "ct"] and result.assumed == []


@pytest.mark.slow
def test_known_excitation_with_noise_and_honest_errors(vehicle):
    """2 % noise: within 5 % (measured 0.05 % at most) and each error within 3 of its
    reported standard errors (measured |z| up to 1.84)."""
    _, h, measured = _run(vehicle, noise_pct=2.0)
    result = identify(measured, FS, excitation=h)
    for key, value in vehicle.normalised().items():
        assert result.parameters[key] == pytest.approx(value, rel=0.05), key
        assert abs(result.parameters[key] - value) < 3 * result.std_errors[key], key
    assert set(result.correlations) >= {"k1/k2", "c/ct"}


def test_wheel_and_body_only_give_the_suspension(vehicle):
    """No road: the body's transmissibility gives k2 and c (within 3 % with 2 % noise;
    measured 0.2 % at most, |z| below 1); the rest is the prior's, and said so."""
    _, _, measured = _run(vehicle, noise_pct=2.0)
    result = identify(measured, FS)
    truth = vehicle.normalised()
    assert result.fitted == ["k2", "c"] and result.assumed == ["k1", "u", "ct"]
    for key in ("k2", "c"):
        assert result.parameters[key] == pytest.approx(truth[key], rel=0.03), key
        assert abs(result.parameters[key] - truth[key]) < 3 * result.std_errors[key], key
    assert result.parameters["k1"] == 653.0  # the Golden Car's, the default prior


def test_the_golden_car_without_tyre_damping():
    """ct = 0 (the IRI's car) is found at its floor, and that is no failure."""
    car = equiroad.QuarterCar.golden_car()
    _, h, measured = _run(car, seconds=40.0)
    result = identify(measured, FS, excitation=h)
    assert result.parameters["ct"] == 0.0
    for key in ("k1", "k2", "c", "u"):
        assert result.parameters[key] == pytest.approx(car.normalised()[key], rel=1e-3), key


def test_a_force_gives_the_mass():
    car = equiroad.QuarterCar.paper()
    _, h, measured = _run(car, seconds=40.0, names=(*WHEEL_BODY, "tyre_force"))
    result = identify(measured, FS, excitation=h)
    assert result.parameters["sprung_mass"] == pytest.approx(400.0, rel=1e-3)
    assert result.model.tyre_stiffness == pytest.approx(car.tyre_stiffness, rel=1e-3)


def test_what_cannot_be_identified_is_refused():
    car = equiroad.QuarterCar.paper()
    _, h, measured = _run(car, seconds=40.0)
    with pytest.raises(InputError, match="too short"):
        identify({k: v[:10000] for k, v in measured.items()}, FS, excitation=h[:10000])
    with pytest.raises(InputError, match="unknown response 'body'"):
        identify({"body": measured["accel_sprung"]}, FS, excitation=h)
    noise = np.random.default_rng(0).standard_normal(h.size)
    with pytest.raises(InputError, match=r"excitation \(gamma\^2 >= 0.5, smoothed\) nowhere"):
        identify({"accel_unsprung": noise}, FS, excitation=h)
    stiff = equiroad.QuarterCar(**(car.to_dict() | {"tyre_stiffness": 4.0e6}))  # k1 = 10^4
    _, h, measured = _run(stiff, seconds=40.0)
    with pytest.raises(IdentificationFailed, match=r"the fit of k1.* ended on its bound"):
        identify(measured, FS, excitation=h)


def test_the_cli(tmp_path, capsys):
    from equiroad.cli.app import main
    from equiroad.io.csv import write_csv

    car = equiroad.QuarterCar.from_normalised(400.0, 55.0, 5.0, 0.12, ct=0.3)
    t, h, measured = _run(car, seconds=40.0)
    src = write_csv(tmp_path / "m.csv", {"time": t, "wheel": measured["accel_unsprung"],
                                         "accel_sprung": measured["accel_sprung"]})  # fmt: skip
    road = write_csv(tmp_path / "road.csv", {"time": t, "excitation": h})
    out = tmp_path / "car.toml"
    args = ["identify", str(src), "-o", str(out), "--excitation", str(road), "--target",
            "accel_unsprung", "--target", "accel_sprung", "--column", "accel_unsprung=wheel",
            "--sprung-mass", "350", "--json"]  # fmt: skip
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert set(summary) >= {"parameters", "std_errors", "fitted", "assumed", "output"}
    assert summary["parameters"]["k1"] == pytest.approx(400.0, rel=1e-3)
    written = load_model(out)
    assert written.sprung_mass == 350.0
    assert written.normalised() == pytest.approx(car.normalised(), rel=1e-3)
    report = tmp_path / "report"
    assert main(["identify", str(src), "-o", str(tmp_path / "car2.toml"), "--excitation",
                 str(road), "--column", "accel_unsprung=wheel", "--target", "accel_unsprung",
                 "--target", "accel_sprung", "--report", str(report)]) == 0  # fmt: skip
    page = (report / "index.html").read_text()
    assert "Identified parameters" in page and "standard error" in page
    assert (report / "frf.png").stat().st_size > 10_000
    capsys.readouterr()
    short = write_csv(tmp_path / "s.csv", {"time": t[:5000], "accel_unsprung": h[:5000]})
    short_road = write_csv(tmp_path / "sr.csv", {"time": t[:5000], "excitation": h[:5000]})
    assert main(["identify", str(short), "-o", str(tmp_path / "x.toml"), "--excitation",
                 str(short_road)]) == 2  # fmt: skip
    assert "too short" in capsys.readouterr().err


@pytest.mark.slow
def test_end_to_end_with_no_parameter_given():
    """Issue 14's end-to-end case: identify the car from a simulated rig run (known road,
    wheel and body, 2 % noise), reconstruct a drive on another road from its wheel
    acceleration with the identified model, and validate against the body: the held-out
    error at most 1.5 times what the true model gives (measured: 1.922 % and 1.922 % in
    band: a ratio of 1.000)."""
    from equiroad.methods.evidence.validation import validate
    from equiroad.studies.measured import OTHER_CAR as car

    _, rig_road, rig = _run(car, noise_pct=2.0, seconds=60.0)
    model = identify(rig, FS, excitation=rig_road).model
    t, h = road_excitation(15.0, 60.0, FS, gd_of_class("D"), seed=9)
    drive = equiroad.simulate(fade_ends(t, h), FS, car)
    rng = np.random.default_rng(11)
    wheel, body = (y + 0.02 * np.std(y) * rng.standard_normal(t.size)
                   for y in (drive.accel_unsprung, drive.accel_sprung))  # fmt: skip
    errors = {}
    for label, used in (("identified", model), ("true", car)):
        rec = equiroad.reconstruct(wheel, FS, used)
        checked = validate(rec, {"accel_sprung": body})["accel_sprung"]
        errors[label] = checked["in_band_error_pct"]
    assert errors["identified"] <= 1.5 * errors["true"], errors
