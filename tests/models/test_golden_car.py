"""The Golden-Car form: parameters per unit sprung mass, and model files that use it."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.errors import ConfigError
from equiroad.io.model_file import load_model, load_models
from equiroad.models.quarter_car import GOLDEN_CAR, QuarterCar


def test_the_golden_car_is_the_iri_reference():
    car = QuarterCar.golden_car()
    assert car.sprung_mass == 1.0
    assert car.normalised() == pytest.approx(GOLDEN_CAR)
    # its wheel-hop and body natural frequencies (undamped, decoupled):
    # sqrt(k1 / u) / 2 pi = 10.5 Hz, sqrt(k2) / 2 pi = 1.27 Hz (Sayers et al. 1986)
    assert np.sqrt(car.tyre_stiffness / car.unsprung_mass) / (2 * np.pi) == pytest.approx(
        10.5, abs=0.05
    )
    assert np.sqrt(car.suspension_stiffness / car.sprung_mass) / (2 * np.pi) == pytest.approx(
        1.27, abs=0.01
    )


def test_the_sprung_mass_scales_but_changes_no_kinematic_response():
    unit = QuarterCar.from_normalised(653.0, 63.3, 6.0, 0.15, ct=0.5)
    heavy = QuarterCar.from_normalised(653.0, 63.3, 6.0, 0.15, ct=0.5, sprung_mass=350.0)
    assert heavy.unsprung_mass == pytest.approx(52.5) and heavy.tyre_damping == pytest.approx(175)
    f = np.linspace(0.5, 30.0, 50)
    a, b = unit.frequency_response(f), heavy.frequency_response(f)
    for name in ("accel_unsprung", "accel_sprung", "suspension_deflection"):
        assert_allclose(a[name], b[name], rtol=1e-12)
    assert_allclose(b["tyre_force"], 350.0 * a["tyre_force"], rtol=1e-12)
    assert heavy.normalised() == pytest.approx(unit.normalised())


def test_the_paper_car_round_trips():
    paper = QuarterCar.paper()
    again = QuarterCar.from_normalised(**paper.normalised(), sprung_mass=paper.sprung_mass)
    assert again.to_dict() == pytest.approx(paper.to_dict())


def test_a_golden_car_model_file(tmp_path):
    path = tmp_path / "car.toml"
    path.write_text("[golden_car]\nk1 = 653.0\nk2 = 63.3\nc = 6.0\nu = 0.15\n")
    assert load_model(path) == QuarterCar.golden_car()
    path.write_text(
        "[golden_car]\nk1 = 653.0\nk2 = 63.3\nc = 6.0\nu = 0.15\nct = 0.2\nsprung_mass = 400\n"
        "[golden_car.RL]\nk2 = 70.0\n"
    )
    models = load_models(path)
    assert models["default"].sprung_mass == 400.0
    assert models["default"].tyre_damping == pytest.approx(80.0)
    assert models["RL"].suspension_stiffness == pytest.approx(28000.0)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[golden_car]\nk1 = 653.0\nk2 = 63.3\nc = 6.0\n", "missing key 'u'"),
        ("[golden_car]\nk1 = 653\nk2 = 63.3\nc = 6\nu = 0.15\nmass = 1\n", "unknown key 'mass'"),
        ("[golden_car]\nk1 = -1\nk2 = 63.3\nc = 6\nu = 0.15\n", "key 'k1' must be positive"),
        ("[golden_car]\nk1 = 653\nk2 = 63.3\nc = 6\nu = 0.15\n[quarter_car]\n", "give one of"),
    ],
)
def test_bad_golden_car_files_are_named(tmp_path, text, message):
    path = tmp_path / "car.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message) as err:
        load_model(path)
    assert str(path) in str(err.value)


def test_the_cli_takes_a_golden_car(tmp_path, capsys):
    from equiroad.cli.app import main
    from equiroad.io.csv import write_csv

    model = tmp_path / "car.toml"
    model.write_text("[golden_car]\nk1 = 653.0\nk2 = 63.3\nc = 6.0\nu = 0.15\n")
    fs = 1000.0
    t = np.arange(3000) / fs
    h = 0.003 * np.sin(2 * np.pi * 3 * t)
    road = write_csv(tmp_path / "road.csv", {"time": t, "excitation": h})
    out = tmp_path / "resp.csv"
    assert main(["simulate", str(road), "-o", str(out), "--model", str(model)]) == 0
    golden = equiroad.simulate(h, fs, QuarterCar.golden_car())
    from equiroad.io.csv import read_csv

    assert_allclose(read_csv(out).column("accel_sprung"), golden.accel_sprung, rtol=1e-9,
                    atol=1e-9)  # fmt: skip
