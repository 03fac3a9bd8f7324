"""The half and full car identified from a simulated four-poster run: every parameter
back within its standard errors, the model file's round trip, and the refusals."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.errors import InputError
from equiroad.io.csv import write_csv
from equiroad.io.model_file import load_vehicle, vehicle_model_text
from equiroad.methods.identification.vehicle import identify_vehicle
from equiroad.methods.rpc.iterative import random_drive
from equiroad.models.vehicle import Corner
from equiroad.models.vehicle_simulate import simulate_vehicle
from tests.models.test_vehicle import _full, _half

FS = 500.0


def _rig_run(car, seconds=60.0, noise=0.01, seed=0):
    """Uncorrelated random drives at every corner; wheels, body points and travels
    measured with white noise of ``noise`` times each one's RMS."""
    n = round(seconds * FS)
    streams = np.random.default_rng(seed).spawn(len(car.corner_names))
    roads = {c: random_drive(n, FS, 0.003, rng) for c, rng in zip(car.corner_names, streams,
                                                                   strict=True)}  # fmt: skip
    responses = simulate_vehicle(roads, FS, car)
    names = [f"accel_unsprung_{c}" for c in car.corner_names]
    names += [a.name for a in car.accelerometers]
    names += [f"suspension_deflection_{c}" for c in car.corner_names]
    rng = np.random.default_rng(seed + 1)
    measured = {m: responses[m] + noise * np.std(responses[m]) * rng.normal(size=n)
                for m in names}  # fmt: skip
    return roads, measured


def _off(car):
    """The prior: every corner 15 % stiffer and heavier, the inertias and bars off."""
    corners = {c: Corner(**{k: v * 1.15 for k, v in vars(p).items()})
               for c, p in car.corners.items()}  # fmt: skip
    body = {"pitch_inertia": car.pitch_inertia * 1.2}
    if hasattr(car, "roll_inertia"):
        body |= {"roll_inertia": car.roll_inertia * 0.8, "antiroll_front": car.antiroll_front * 1.3,
                 "antiroll_rear": car.antiroll_rear * 0.7}  # fmt: skip
    return dataclasses.replace(car, corners=corners, **body)


def _true_value(car, name):
    if "." not in name:
        return getattr(car, name)
    axle, key = name.split(".")
    corner = next(c for c in car.corner_names if c.startswith(axle))
    return getattr(car.corners[corner], key)


@pytest.mark.parametrize("make", [lambda: _full(bars=(8000.0, 3000.0)), _half],
                         ids=["full", "half"])  # fmt: skip
def test_every_parameter_comes_back_within_its_standard_errors(make):
    """1 % noise, 60 s at 500 Hz: each fitted parameter within 0.5 % of the truth and
    within five of its standard errors (measured on the full car: the corners and
    inertias within 0.04 %, at most 2.2 standard errors; the bars, which only the
    roll of a warp sees, 0.11 and 0.29 %, 1.4 and 1.6), and the residual is the noise
    (0.01)."""
    car = make()
    roads, measured = _rig_run(car)
    result = identify_vehicle(measured, roads, FS, _off(car))
    assert result.residual == pytest.approx(0.01, rel=0.05)
    for name, value in result.parameters.items():
        true = _true_value(car, name)
        assert abs(value - true) < 5e-3 * true, name
        assert abs(value - true) < 5 * result.std_errors[name] + 1e-12, name
    assert "sprung_mass" in result.assumed and "wheelbase" in result.assumed


def test_the_model_file_round_trip_is_exact():
    car = _full(bars=(8000.0, 3000.0))
    text = vehicle_model_text(car, ["a comment"])
    assert text.startswith("# a comment\n[full_car]\n")
    path = __import__("pathlib").Path(__import__("tempfile").mkdtemp()) / "car.toml"
    path.write_text(text)
    assert load_vehicle(path) == car
    half = _half()
    path.write_text(vehicle_model_text(half))
    assert load_vehicle(path) == half


def test_too_short_or_incoherent_is_refused():
    car = _half()
    roads, measured = _rig_run(car, seconds=20.0)
    with pytest.raises(InputError, match="too short"):
        identify_vehicle(measured, roads, FS, car)
    roads, measured = _rig_run(car, seconds=40.0)
    measured["accel_unsprung_F"] = np.random.default_rng(9).normal(size=roads["F"].size)
    with pytest.raises(InputError, match=r"accel_unsprung_F: coherent with the roads .* nowhere"):
        identify_vehicle(measured, roads, FS, car)


def test_identify_a_full_car_from_the_command_line(capsys, tmp_path):
    car = _full(bars=(8000.0, 3000.0))
    roads, measured = _rig_run(car)
    t = np.arange(roads["FL"].size) / FS
    write_csv(tmp_path / "responses.csv", {"time": t} | measured)
    write_csv(tmp_path / "roads.csv", {"time": t} | {f"excitation_{c}": h
                                                     for c, h in roads.items()})  # fmt: skip
    prior = tmp_path / "prior.toml"
    prior.write_text(vehicle_model_text(_off(car)))
    out = tmp_path / "identified.toml"
    code = main(["identify", str(tmp_path / "responses.csv"), "-o", str(out), "--excitation",
                 str(tmp_path / "roads.csv"), "--prior", str(prior), "--report",
                 str(tmp_path / "report"), "--json"])  # fmt: skip
    stdout, err = capsys.readouterr()
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["model"] == "FullCar" and summary["output"] == str(out)
    page = (tmp_path / "report" / "index.html").read_text()
    assert "Identified parameters (SI)" in page and "R.suspension_stiffness" in page
    assert (tmp_path / "report" / "frf.png").is_file()
    identified = load_vehicle(out)
    assert identified.corners["RL"].suspension_stiffness == pytest.approx(26_000.0, rel=2e-3)
    assert identified.antiroll_front == pytest.approx(8000.0, rel=5e-3)
    code = main(["identify", str(tmp_path / "responses.csv"), "-o", str(tmp_path / "x.toml"),
                 "--prior", str(prior), "--column", "FL=a"])  # fmt: skip
    _, err = capsys.readouterr()
    assert code == 2 and "--column: a whole car's channels" in err
    assert not (tmp_path / "x.toml").exists()


def test_without_the_roads_the_body_gives_the_suspension_inertias_and_bars(capsys, tmp_path):
    """From the wheels' and two body points' accelerations alone (1 % noise each, 60 s):
    the body's response to the wheels fixes the suspension, the inertias and the bars
    per unit mass; the tyres and wheel masses stay the prior's. Measured: suspension and
    inertias within 0.54 % (at most 3.6 standard errors; 2.8 when the residual's
    correlation was taken over the channels interleaved), the bars within 3.3 %. The
    noise on the wheels, the fit's inputs, biases it (the travels, whose double
    integrals carry that noise, are left out here: with them the suspension is 0.55 %
    off at 34 standard errors)."""
    car = _full(bars=(8000.0, 3000.0))
    roads, measured = _rig_run(car)
    accelerations = {k: v for k, v in measured.items() if not k.startswith("suspension")}
    result = identify_vehicle(accelerations, None, FS, _off(car))
    for name, value in result.parameters.items():
        true = _true_value(car, name)
        tolerance = 0.05 if name.startswith("antiroll") else 0.01
        assert abs(value - true) < tolerance * true, name
        assert abs(value - true) < 4 * result.std_errors[name], name
    assert "F.tyre_stiffness" in result.assumed and "F.unsprung_mass" in result.assumed
    t = np.arange(roads["FL"].size) / FS
    write_csv(tmp_path / "accels.csv", {"time": t} | accelerations)
    prior = tmp_path / "prior.toml"
    prior.write_text(vehicle_model_text(_off(car)))
    out = tmp_path / "car.toml"
    code = main(["identify", str(tmp_path / "accels.csv"), "-o", str(out), "--prior",
                 str(prior)])  # fmt: skip
    stdout, err = capsys.readouterr()
    assert code == 0, err
    assert "F.suspension_stiffness" in stdout and "(fitted)" in stdout
    identified = load_vehicle(out)
    assert identified.corners["FL"].tyre_stiffness == _off(car).corners["FL"].tyre_stiffness
    assert identified.roll_inertia == pytest.approx(550.0, rel=0.01)


def test_without_the_roads_every_wheel_and_a_body_response_are_needed():
    car = _half()
    _, measured = _rig_run(car, seconds=40.0)
    with pytest.raises(InputError, match="no accel_unsprung_R"):
        identify_vehicle({"accel_unsprung_F": measured["accel_unsprung_F"],
                          "dash": measured["dash"]}, None, FS, car)  # fmt: skip
    with pytest.raises(InputError, match="no body acceleration or travel"):
        identify_vehicle({k: v for k, v in measured.items() if k.startswith("accel_unsprung")},
                         None, FS, car)  # fmt: skip


def test_a_logger_form_rig_run_gives_the_whole_car():
    """Every acceleration with 1 g of gravity and an offset of 0 or +-0.005 g, every
    travel 10 mm off its static zero, the roads 12 mm up: before the conditioning the
    residual read 25 (2500 %) and a parameter 41 % off, with exit 0; conditioned as a
    corner is, the clean run's figures (each within 0.31 %, measured)."""
    car = _full(bars=(8000.0, 3000.0))
    roads, measured = _rig_run(car)
    g = 9.80665
    offsets = {k: (g * (1.0 + 0.005 * (i % 3 - 1)) if not k.startswith("suspension") else 0.01)
               for i, k in enumerate(measured)}  # fmt: skip
    logged = {k: v + offsets[k] for k, v in measured.items()}
    result = identify_vehicle(logged, {c: v + 0.012 for c, v in roads.items()}, FS, _off(car))
    assert result.residual == pytest.approx(0.01, rel=0.05)
    for name, value in result.parameters.items():
        assert abs(value / _true_value(car, name) - 1) < 0.02, name
    assert result.conditioning["accel_unsprung_FL"]["gravity"] is True
    assert "gravity" in result.conditioning_text()
    assert result.conditioning["excitation_FL"]["removed"] == pytest.approx(0.012, abs=1e-3)
