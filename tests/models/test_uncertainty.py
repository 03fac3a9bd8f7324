"""A model's uncertainty in its file: identify writes the fitted parameters' covariance
and the assumed ones' ranges; a covariance that is not one is refused in one line; draws
follow the covariance they were given."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.cli.app import main
from equiroad.errors import ConfigError
from equiroad.io.csv import write_csv
from equiroad.io.model_file import load_model, load_model_uncertainty
from equiroad.models.uncertainty import ASSUMED_RANGES, ModelUncertainty
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 500.0
GOLDEN = "[golden_car]\nk1 = 400.0\nk2 = 55.0\nc = 5.0\nu = 0.12\nct = 0.3\n"


def test_identify_writes_what_it_knows_and_what_it_assumed(tmp_path, capsys):
    car = equiroad.QuarterCar.from_normalised(400.0, 55.0, 5.0, 0.12, ct=0.3)
    t, h = road_excitation(15.0, 60.0, FS, gd_of_class("C"), seed=1)
    sim = equiroad.simulate(h, FS, car, excitation_rate=np.gradient(h, 1 / FS))
    rng = np.random.default_rng(0)
    wheel = sim.accel_unsprung + 0.01 * np.std(sim.accel_unsprung) * rng.standard_normal(t.size)
    body = sim.accel_sprung + 0.01 * np.std(sim.accel_sprung) * rng.standard_normal(t.size)
    known = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": wheel,
                                           "accel_sprung": body})  # fmt: skip
    road = write_csv(tmp_path / "road.csv", {"time": t, "excitation": h})
    with_road = tmp_path / "with_road.toml"
    assert main(["identify", str(known), "-o", str(with_road), "--excitation", str(road)]) == 0
    fitted = load_model_uncertainty(with_road)
    assert set(fitted.fitted) == {"k1", "k2", "c", "u", "ct"} and fitted.assumed == {}
    std = np.sqrt(np.diag(fitted.log_covariance))
    assert np.all(std > 0) and np.all(std < 0.2)
    without = tmp_path / "without_road.toml"
    assert main(["identify", str(known), "-o", str(without)]) == 0
    partial = load_model_uncertainty(without)
    assert set(partial.fitted) == {"k2", "c"}
    assert partial.assumed == {k: ASSUMED_RANGES[k] for k in ("k1", "u", "ct")}
    assert load_model(without).normalised()["k2"] == pytest.approx(55.0, rel=0.05)
    capsys.readouterr()


def _file(tmp_path, table: str):
    path = tmp_path / "car.toml"
    path.write_text(GOLDEN + "[uncertainty]\n" + table)
    return path


@pytest.mark.parametrize(
    ("table", "says"),
    [
        ('parameters = ["k2", "c"]\nlog_covariance = [[0.01, 0.0]]\n', "must be a 2 x 2"),
        (
            'parameters = ["k2", "c"]\nlog_covariance = [[0.01, 0.02], [0.02, 0.01]]\n',
            "not positive semi-definite",
        ),
        (
            'parameters = ["k2", "c"]\nlog_covariance = [[0.01, 0.002], [0.0, 0.01]]\n',
            "not symmetric (row",
        ),
        ('parameters = ["k9"]\nlog_covariance = [[0.01]]\n', "'k9'"),
        (
            'parameters = ["k2"]\nlog_covariance = [[0.01]]\n[uncertainty.assumed]\nk2 = [1, 2]\n',
            "'k2' is also fitted",
        ),
        (
            "parameters = []\nlog_covariance = []\n[uncertainty.assumed]\nk1 = [800, 300]\n",
            "is no range",
        ),
        ('parameters = ["k2"]\nlog_covariance = [["x"]]\n', "must be a 1 x 1"),
    ],
)
def test_a_covariance_that_is_not_one_is_one_line_exit_2(tmp_path, capsys, table, says):
    path = _file(tmp_path, table)
    with pytest.raises(ConfigError, match=r"\[uncertainty\]"):
        load_model(path)
    measured = write_csv(tmp_path / "m.csv", {"time": np.arange(3000) / 1000.0,
                                              "accel_unsprung": np.zeros(3000)})  # fmt: skip
    code = main(["reconstruct", str(measured), "-o", str(tmp_path / "h.csv"), "--model",
                 str(path)])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and says in err[0], err


def test_draws_follow_the_covariance_and_the_ranges():
    covariance = np.array([[0.04, 0.012], [0.012, 0.01]])
    spread = ModelUncertainty(("k2", "c"), covariance, {"u": (0.08, 0.12)})
    car = equiroad.QuarterCar.from_normalised(400.0, 55.0, 5.0, 0.12, ct=0.3, sprung_mass=350.0)
    draws = spread.draws(car, 4000, seed=1)
    logs = np.log([[d.normalised()["k2"] / 55.0, d.normalised()["c"] / 5.0] for d in draws])
    assert_allclose(np.cov(logs.T), covariance, rtol=0.1, atol=5e-4)
    u = np.array([d.normalised()["u"] for d in draws])
    assert 0.08 <= u.min() and u.max() <= 0.12 and abs(u.mean() - 0.1) < 0.002
    assert all(d.sprung_mass == 350.0 for d in draws)
    again = ModelUncertainty.from_mapping(spread.as_mapping(), "round trip")
    assert_allclose(again.log_covariance, covariance)
    assert again.fitted == spread.fitted and again.assumed == spread.assumed
